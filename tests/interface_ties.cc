// Kinematic ties of intact interface points (`Interfaces / Intact points = tie`).
// 1. Pure ties in free flight, matching and non-matching, hexahedra and wedges, degree 1
//    and 2: momentum is that of the start to round-off, the tie does no work (the energy
//    balance stays at the central difference's own level for an elastic vibration), the
//    plies do not separate, and the stable step is the elements' own.
// 2. Release at onset: two plies pulled apart in mode I, mode II and a mixed mode. Every
//    point is released at its strength and then dissipates exactly G_c per area (the
//    law's record minus the energy its springs started with), the energy balance closes,
//    and the release law, opened from onset along straight paths of any mode ratio, does
//    the work G_c at that ratio.
#include "test_tools.h"

#include <plydem/solver/ties.h>

using namespace plydem;
using namespace plydem::test;

namespace
{
/// A [0/90] block 4 x 3 x 2 mm flying off with a rigid velocity and a deformation mode.
void
free_flight(const std::string &mesh, const std::string &label)
{
  const std::string text =
      "subsection Laminate\n set Length x = 4e-3\n set Length y = 3e-3\n set Layup = 0/90\n"
      " set Ply thickness = 1e-3\n set Material = AS4/PEEK\nend\n" +
      mesh +
      "subsection Interfaces\n set Law = tied\n set Intact points = tie\nend\n"
      "subsection Initial velocity 1\n set Region = 1\n set Velocity x = 3 + 400 * z\n"
      " set Velocity y = -1 + 200 * x\n set Velocity z = 2 + 500 * x * (4e-3 - x) / 4e-3\nend\n";
  const Scene scene = read_scene_from_string(text, label);
  const Model model(scene);
  check(has_ties(model) && model.interfaces[0].pure_tie,
        label + ": every point of the interface is tied");
  // No springs: the stable step is the elements'.
  check_relative(label + ": stable step against the elements' step", model.stable_step.combined,
                 model.stable_step.element, 1e-12);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const auto momentum = [&]
  {
    std::array<double, 3> p{};
    for (unsigned int n = 0; n < model.n_nodes; ++n)
      for (unsigned int d = 0; d < 3; ++d)
        p[d] += model.mass[n] * state.v[3 * n + d];
    return p;
  };
  const std::array<double, 3> p0 = momentum();
  double worst_momentum = 0, worst_balance = 0;
  while (state.n_steps < 3000)
  {
    solver.step(state);
    const std::array<double, 3> p = momentum();
    for (unsigned int d = 0; d < 3; ++d)
      worst_momentum = std::max(worst_momentum, std::abs(p[d] - p0[d]) / std::abs(p0[0]));
    worst_balance = std::max(worst_balance, state.energies.balance_fraction());
  }
  std::printf("%s: %lu steps, %u points, strain energy %.3g J\n", label.c_str(), state.n_steps,
              model.n_interface_points(), state.energies.strain);
  // Round-off of sums over some 10^3 nodes and 3000 steps.
  check_below(label + ": largest momentum change / initial momentum", worst_momentum, 1e-12);
  // The tie does no work: what is left is the central difference's own error in the
  // balance of an elastic vibration, far below the 1e-4 the tests allow a run.
  check_below(label + ": largest energy balance error / largest energy", worst_balance, 1e-6);
  // The slaves move with their partner points: the plies do not separate.
  double gap = 0;
  const InterfacePoints &ip = model.interfaces[0].paired.points;
  for (unsigned int p = 0; p < ip.n_points; ++p)
    for (unsigned int d = 0; d < 3; ++d)
    {
      double x = -state.u[3 * ip.slave_nodes[p] + d];
      for (unsigned int b = 0; b < ip.master_per_point; ++b)
        x += ip.master_values[p * ip.master_per_point + b] *
             state.u[3 * ip.master_nodes[p * ip.master_per_point + b] + d];
      gap = std::max(gap, std::abs(x));
    }
  double travel = 0;
  for (const double u : state.u)
    travel = std::max(travel, std::abs(u));
  check_below(label + ": largest jump across the tie / largest displacement", gap / travel, 1e-12);
}

struct Pull
{
  double fracture = 0, release = 0, largest_balance = 0, area = 0;
  unsigned int points = 0, debonded = 0, tied = 0;
};

/// Two 1 mm AS4/PEEK plies of 2 x 2 mm joined by @p law (the interface data of
/// debonding_block.cc) with @p intact points, on @p cells.
std::string
block_text(const std::string &law, const std::string &intact, const std::string &cells)
{
  return "subsection Laminate\n set Length x = 2e-3\n set Length y = 2e-3\n set Layup = 0/0\n"
         " set Ply thickness = 1e-3\n set Material = AS4/PEEK\nend\n"
         "subsection Mesh\n" +
         cells +
         "end\n"
         "subsection Interfaces\n set Law = " +
         law +
         "\n set Normal strength = 80e6\n set Shear strength = 100e6\n"
         " set Mode I fracture energy = 969\n set Mode II fracture energy = 1719\n"
         " set BK exponent = 2.284\n set Intact points = " +
         intact + "\nend\n";
}

const std::string block_cells = " set Cells in x = 2\n set Cells in y = 2\n";

/// The two plies of debonding_block.cc pulled apart at 1 m/s along @p direction (x: mode
/// II, z: mode I) until separated, with @p intact points.
Pull
pull(const std::string &law,
     const std::string &direction,
     const std::string &intact,
     const std::string &cells = block_cells)
{
  const bool shear = direction.find('x') != std::string::npos,
             normal = direction.find('z') != std::string::npos;
  const std::string text =
      block_text(law, intact, cells) +
      "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
      "subsection Boundary condition 2\n set Type = velocity\n set Region = z > 2e-3 - 1e-9\n"
      " set Value = " +
      std::string(shear ? "1" : "0") + ", 0, " + (normal ? "1" : "0") + "\nend\n";
  const Scene scene = read_scene_from_string(text, "pulled block");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  Pull r;
  r.area = 4e-6;
  for (const auto &s : state.interfaces[0].points)
    r.tied += s.tied;
  while (state.time < 8e-5)
  {
    solver.step(state);
    r.largest_balance = std::max(r.largest_balance, state.energies.balance_fraction());
  }
  r.fracture = state.energies.fracture;
  r.release = state.energies.tie_release + state.energies.tie_release_pending;
  r.points = model.interfaces[0].paired.points.n_points;
  for (const auto &s : state.interfaces[0].points)
    r.debonded += s.debonded;
  std::printf("%s, %s, pulled along %s: %lu steps of %.3g s, fracture %.5g J, springs at the "
              "start %.5g J\n",
              law.c_str(), intact.c_str(), direction.c_str(), state.n_steps, state.dt, r.fracture,
              r.release);
  return r;
}

/**
 * The release law of @p law (that of the pulled block) opened from onset along straight
 * paths of mode ratio g_T / g_N = beta: the work done on the point from its start to full
 * debonding is the law's mixed-mode G_c at that ratio for every beta (the claim of
 * CohesiveParameters::starts_at_onset): the law records the trapezoid of each step, so
 * the two agree to round-off.
 */
void
proportional_openings(const std::string &law)
{
  const Scene scene = read_scene_from_string(block_text(law, "tie", block_cells), "release law");
  const Model model(scene);
  const CohesiveParameters &c = model.interfaces[0].cohesive;
  const double K = model.interfaces[0].release_stiffness;
  for (const double beta : {0.0, 0.3, 1.0, 3.0, 1e6})
  {
    const double norm = std::hypot(1.0, beta), e[2] = {1 / norm, beta / norm};
    // The start: the traction on the onset surface along the path (equal stiffnesses).
    const double s = 1 / std::hypot(e[0] / c.strength_normal, e[1] / c.strength_shear);
    double g[3] = {s * e[0] / K, s * e[1] / K, 0};
    CohesiveState st;
    for (int i = 0; i < 3; ++i)
      st.last_gap[i] = g[i];
    st.last_shear_traction[0] = s * e[1];
    double t_old[2] = {s * e[0], s * e[1]}, work = 0;
    const double length = 1.5 * 2 * std::max(c.G_Ic, c.G_IIc) / std::min(s, c.strength_normal);
    const unsigned int n = 20000;
    for (unsigned int k = 0; k < n && !st.debonded; ++k)
    {
      const double dl = length / n;
      g[0] += dl * e[0];
      g[1] += dl * e[1];
      const CohesiveResponse r = cohesive_traction(c, g, st);
      work +=
          0.5 * ((t_old[0] + r.traction[0]) * dl * e[0] + (t_old[1] + r.traction[1]) * dl * e[1]);
      t_old[0] = r.traction[0];
      t_old[1] = r.traction[1];
    }
    const double expected = proportional_fracture_energy(c, beta);
    check(st.debonded, law + fmt(", released law opened at g_T / g_N = %g: debonded", beta));
    check_relative(law + fmt(", released law opened at g_T / g_N = %g: work from the start "
                             "to debonding against G_c at that ratio (J/m^2)",
                             beta),
                   work, expected, 1e-6);
  }
}

void
release_at_onset(const std::string &law)
{
  for (const std::string direction : {"z", "x"})
  {
    const Pull r = pull(law, direction, "tie");
    const std::string what = law + ", released at onset, pulled along " + direction;
    check(r.tied == r.points, what + ": every point starts tied");
    check(r.debonded == r.points, what + ": every point debonded (" + std::to_string(r.debonded) +
                                      " of " + std::to_string(r.points) + ")");
    // 1 %, as for the penalty form (debonding_block.cc): the release is recorded at the
    // end gap of each step and the plies' waves add a little dynamic opening.
    check_relative(what + ": fracture energy the body gave per area (J/m^2)",
                   (r.fracture - r.release) / r.area, direction == "z" ? 969 : 1719, 0.01);
    check_below(what + ": energy balance error / largest energy", r.largest_balance, 0.01);
  }
  // Non-matching faces (3 x 3 cells on 2 x 2): a release also loses the kinetic energy
  // its lumped tie gave the masters (tie_release books it); without that the balance of a
  // quick start on 20 / 15 cells was off by 0.5 %. The shear through the unevenly meshed
  // block is not uniform: the penalty form on the same faces is the reference.
  const std::string uneven = " set Ply cells in x = 3, 2\n set Ply cells in y = 3, 2\n";
  for (const std::string direction : {"z", "x"})
  {
    const Pull r = pull(law, direction, "tie", uneven), p = pull(law, direction, "penalty", uneven);
    const std::string what =
        law + ", released at onset on non-matching faces, pulled along " + direction;
    check(r.debonded == r.points, what + ": every point debonded");
    // 2 %: the goal against the penalty form; the shear's path through the uneven block
    // differs between the forms (each lies within 2 % of G_IIc here).
    check_relative(what + ": fracture energy per area against the penalty form on the same faces",
                   (r.fracture - r.release) / r.area, p.fracture / p.area, 0.02);
    // 2e-4: the matching block's balance is 4e-5; the kinetic loss is booked from the
    // velocities at the half step, first order in the step.
    check_below(what + ": energy balance error / largest energy", r.largest_balance, 2e-4);
  }
  // Mixed mode, dynamic (equal opening and sliding rates): the plies' compliance in
  // shear and tension makes the path not proportional, and the energy depends on it in
  // either form; shown, with the balance checked.
  const Pull tie = pull(law, "x and z", "tie"), penalty = pull(law, "x and z", "penalty");
  const std::string what = law + ", mixed mode";
  std::printf("%s: fracture energy per area %.5g J/m^2 released at onset, %.5g J/m^2 with "
              "penalty springs\n",
              what.c_str(), (tie.fracture - tie.release) / tie.area,
              penalty.fracture / penalty.area);
  check(tie.debonded == tie.points, what + ", released at onset: every point debonded");
  check_below(what + ", released at onset: energy balance error", tie.largest_balance, 0.01);
  proportional_openings(law);
}
} // namespace

int
main()
{
  const std::string grid = "subsection Mesh\n set Cells in x = 4\n set Cells in y = 3\n";
  free_flight(grid + "end\n", "hexahedra, matching");
  free_flight("subsection Mesh\n set Ply cells in x = 4, 3\n set Ply cells in y = 3, 2\nend\n",
              "hexahedra, non-matching (4 x 3 on 3 x 2 cells)");
  free_flight(grid + " set Polynomial degree = 2\nend\n", "degree-2 hexahedra, matching");
  free_flight(grid + " set Cell type = wedge\nend\n", "wedges, matching");
  free_flight("subsection Mesh\n set Ply cells in x = 4, 3\n set Ply cells in y = 3, 2\n"
              " set Cell type = wedge\nend\n",
              "wedges, non-matching");
  {
    // Quadratic master faces have negative shape values at some slave nodes: those
    // points are not tied (they would take mass from a node), so this tied interface
    // keeps its springs.
    const Scene scene = read_scene_from_string(
        "subsection Laminate\n set Length x = 4e-3\n set Length y = 3e-3\n set Layup = 0/90\n"
        " set Ply thickness = 1e-3\nend\nsubsection Mesh\n set Ply cells in x = 4, 3\n"
        " set Ply cells in y = 3, 2\n set Polynomial degree = 2\nend\n"
        "subsection Interfaces\n set Law = tied\n set Intact points = tie\nend\n",
        "quadratic, non-matching");
    const Model model(scene);
    unsigned int eligible = 0;
    for (const unsigned char e : model.interfaces[0].tie_eligible)
      eligible += e;
    std::printf("degree-2 hexahedra, non-matching: %u of %u points can be tied\n", eligible,
                model.interfaces[0].paired.points.n_points);
    check(!model.interfaces[0].pure_tie && eligible < model.interfaces[0].paired.points.n_points,
          "degree-2 hexahedra, non-matching: points with a negative master shape value keep "
          "their springs");
  }
  for (const std::string law : {"mi-crisfield", "benzeggagh-kenane"})
    release_at_onset(law);
  return finish();
}
