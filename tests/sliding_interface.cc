// Debonded plies pressed together (1 MPa on the top face) and slid past each other by
// three cell lengths with Coulomb friction: the interface points re-pair as they slide
// away from their partner points (and those left behind past the edge let go), the run
// stays stable, the normal force passes through the contact, the friction force is mu
// times it, and the energy balance with the frictional work closes.
// Matching and non-matching meshes, degree 1 and 2.
// A point that comes back over the other ply inside it starts without contact energy,
// and touches again at its faces' own zero opening once it has been open.
#include <plydem/interface/interface_builder.h>

#include "test_tools.h"

using namespace plydem;
using namespace plydem::test;

namespace
{
void
slide(const unsigned int degree, const bool matching)
{
  const double mu = 0.3, t_end = 1e-3, slide = 3e-3;
  const std::string text =
      // (debonded_plies: friction coefficient mu)
      debonded_plies(" set Polynomial degree = " + std::to_string(degree) +
                     "\n set Cells in x = 10\n set Cells in y = 2\n" +
                     (matching ? std::string() : " set Ply cells in x = 10, 7\n")) +
      "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
      // The top face slides by 3 mm at constant speed after a smooth start (0.1 ms).
      "subsection Boundary condition 2\n set Type = displacement\n set Region = z > 2e-3 - 1e-9\n"
      " set Components = x\n set Value = " +
      std::to_string(slide) +
      ", 0, 0\n"
      " set Time function = expr(t < 1e-4 ? t * t / 2e-4 / " +
      std::to_string(t_end - 5e-5) + " : (t - 5e-5) / " + std::to_string(t_end - 5e-5) +
      ")\nend\n"
      "subsection Load 1\n set Type = pressure\n set Region = z > 2e-3 - 1e-9\n"
      " set Pressure = 1e6\n set Time function = expr(t < 1e-4 ? t / 1e-4 : 1)\nend\n"
      "subsection Boundary condition 4\n set Type = fixed\n set Region = 1\n set Components = "
      "y\nend\n"
      // Mass damping: undamped, the 10 nm contact penetration (p / alpha_N) is far below
      // the plies' vibration amplitude, and the top ply chatters on a few points.
      "subsection Time\n set Damping = 1e5\nend\n";
  const Scene scene = read_scene_from_string(text, "sliding plies");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  double max_balance = 0, normal_sum = 0, friction_sum = 0;
  unsigned long n_sum = 0;
  const auto &law = model.interfaces[0].cohesive;
  while (state.time < t_end)
  {
    solver.step(state);
    max_balance = std::max(max_balance, std::abs(state.energies.balance()));
    // Steady sliding (after the start, 0.3 ms), every 20 steps: the normal and the
    // x friction force through the points in contact.
    if (state.time < 0.3e-3 || state.n_steps % 20 != 0)
      continue;
    const auto &ip = interface_points(model, state, 0);
    for (unsigned int p = 0; p < ip.n_points; ++p)
    {
      const auto st =
          interface_point_state(ip, law, state.interfaces[0].points[p], p, state.u.data());
      if (st.traction[0] < 0)
      {
        normal_sum += -st.traction[0] * ip.weight[p];
        friction_sum +=
            (st.traction[1] * st.tangent1[0] + st.traction[2] * st.tangent2[0]) * ip.weight[p];
      }
    }
    ++n_sum;
  }
  const double normal = 1e6 * 0.01 * 2e-3; // pressure x area
  const std::string what = std::string("degree ") + std::to_string(degree) + ", " +
                           (matching ? "matching" : "non-matching") + " meshes";
  std::printf("%s: %lu steps, %lu re-pairings\n", what.c_str(), state.n_steps, state.n_repaired);
  // Every point slides three faces: at a tenth of a face per re-pairing, tens each.
  check(state.n_repaired > 10 * model.interfaces[0].paired.points.n_points,
        what + ": points re-paired as they slide (" + std::to_string(state.n_repaired) + ")");
  // 2 %: the mean over the slide of a ringing contact (the top ply's vertical
  // vibration is damped, not gone).
  check_relative(what + ": mean normal force through the contact / applied",
                 normal_sum / n_sum / normal, 1.0, 0.02);
  // 3 %: Coulomb at every sliding point; where the vibration makes a point stick or
  // slide back for a step, the mean falls short.
  check_relative(what + ": mean friction force / (mu x mean normal force)",
                 friction_sum / normal_sum / mu, 1.0, 0.03);
  check_below(what + ": energy balance error over the run (fraction)",
              max_balance / state.energies.largest, 0.01);
  check(state.energies.friction > 0,
        what + fmt(": frictional work %.4g J", state.energies.friction));
  const InterfacePoints &ip = interface_points(model, state, 0);
  const unsigned int width =
      PointRow(ip.slave_per_point, ip.master_per_point, ip.slave_face_per_point).width;
  const unsigned int own = ip.rows.size() / width - ip.shared_rows;
  check(rows_match(ip), what + ": every point's kernel row holds its pairing");
  // A re-paired point overwrites its own row: at most one a point, however many times.
  check(own <= ip.n_points,
        what +
            fmt(": %u rows of their own after the re-pairings, for %u points", own, ip.n_points));
}

/// Debonded points re-paired "fresh" (coming back from past the other ply's edge) with
/// the top ply pressed @p depth into the bottom one: they start at zero normal gap (no
/// contact energy out of nothing); opened, their offset is released, and pressed again
/// they touch at the faces' own zero opening. One coming back open keeps its gap.
void
come_back(const double depth)
{
  const std::string text =
      "subsection Laminate\n set Length x = 4e-3\n set Length y = 2e-3\n set Layup = 0/0\n"
      " set Ply thickness = 1e-3\n set Material = AS4/PEEK\nend\n"
      "subsection Mesh\n set Cells in x = 4\n set Cells in y = 2\nend\n"
      "subsection Interfaces\n set Law = mi-crisfield\n set Normal strength = 80e6\n"
      " set Shear strength = 100e6\n set Mode I fracture energy = 969\n"
      " set Mode II fracture energy = 1719\n set Initial crack = 1\nend\n";
  const Scene scene = read_scene_from_string(text, "plies coming back");
  const Model model(scene);
  const ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const auto lift = [&](const double dz)
  {
    for (unsigned int n = 0; n < model.n_nodes; ++n)
      state.u[3 * n + 2] = model.ply_of_node(n) == 1 ? dz : 0.0;
  };
  auto &ip = state.interfaces[0].pairing;
  const auto &law = model.interfaces[0].cohesive;
  const auto normal = [&](const unsigned int p, const bool traction)
  {
    const auto st = interface_point_state(ip, law, state.interfaces[0].points[p], p, state.u.data());
    return traction ? st.traction[0] : st.gap[0];
  };
  double worst_gap = 0, worst_traction = 0, open_gap = 1, released = 0, pressed = 1;
  for (unsigned int p = 0; p < ip.n_points; ++p)
  {
    lift(-depth);
    repair_point(model.interfaces[0].paired, ip, p, model.X.data(), state.u.data(), true);
    worst_gap = std::max(worst_gap, std::abs(normal(p, false)));
    worst_traction = std::max(worst_traction, std::abs(normal(p, true)));
  }
  lift(depth);
  solver.release_open_offsets(state);
  for (unsigned int p = 0; p < ip.n_points; ++p)
  {
    released = std::max(released, std::abs(ip.offset[3 * p]));
    open_gap = std::min(open_gap, normal(p, false) / depth);
  }
  lift(-0.5 * depth);
  for (unsigned int p = 0; p < ip.n_points; ++p)
    pressed = std::min(pressed, -normal(p, true) / (0.5 * depth * law.released_normal));
  const std::string what = fmt("pressed %.0e m in: ", depth);
  check_below(what + "normal gap at the fresh re-pairing / depth", worst_gap / depth, 1e-9);
  check_below(what + "normal traction then (Pa)", worst_traction, 1e-9 * law.contact_normal * depth);
  check_below(what + "normal offset once open again (m)", released, 0);
  check_relative(what + "open gap after the release / lift", open_gap, 1.0, 1e-9);
  check_relative(what + "contact traction pressed in again / (f alpha_N depth)", pressed, 1.0, 1e-9);
}
} // namespace

int
main()
{
  for (const unsigned int degree : {1u, 2u})
    for (const bool matching : {true, false})
      slide(degree, matching);
  for (const double depth : {1e-8, 1e-5})
    come_back(depth);
  return finish();
}
