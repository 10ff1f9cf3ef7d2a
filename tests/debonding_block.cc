// Two plies bonded by a debonding interface and pulled apart by their outer faces, in
// mode I (opening) and mode II (sliding): the whole interface softens uniformly, so the
// released energy per unit area is G_Ic or G_IIc, the peak traction the strength, and the
// energy balance (with fracture energy) closes. Data: the AS4/PEEK interface of DCB-B.
#include "test_tools.h"

using namespace plydem;
using namespace plydem::test;

namespace
{
void
pull(const std::string &law,
     bool mode_two,
     double stiffness = 1e15,
     double strength_normal = 80e6,
     double speed = 1.0,
     const std::string &crack = "")
{
  const std::string interface =
      "subsection Interfaces\n set Law = " + law +
      "\n set Normal strength = " + std::to_string(strength_normal) + "\n set Shear strength = " +
      std::to_string(strength_normal == 80e6 ? 100e6 : strength_normal) +
      "\n set Mode I fracture energy = 969\n set Mode II fracture energy = 1719\n"
      " set BK exponent = 2.284\n set Normal stiffness = " +
      std::to_string(stiffness) + "\n set Tangential stiffness = " + std::to_string(stiffness) +
      "\n set Initial crack = " + crack + "\nend\n";
  // Mode I: normal motion only, symmetry planes x = 0 and y = 0, so that the plies are
  // in uniform uniaxial stress and every interface point opens alike. Mode II: the
  // outer faces held and moved rigidly.
  const std::string motion =
      mode_two
          ? "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
            "subsection Boundary condition 2\n set Type = velocity\n set Region = z > 2e-3 - 1e-9\n"
            " set Value = " +
                std::to_string(speed) + ", 0, 0\nend\n"
          : "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\n set "
            "Components = z\n"
            "end\nsubsection Boundary condition 2\n set Type = velocity\n set Region = z > 2e-3 - "
            "1e-9\n"
            " set Components = z\n set Value = 0, 0, " +
                std::to_string(speed) +
                "\nend\n"
                "subsection Boundary condition 3\n set Type = symmetry\n set Region = x < 1e-9\n"
                " set Components = x\nend\nsubsection Boundary condition 4\n set Type = symmetry\n"
                " set Region = y < 1e-9\n set Components = y\nend\n";
  const std::string text =
      "subsection Laminate\n set Length x = 2e-3\n set Length y = 2e-3\n set Layup = 0/0\n"
      " set Ply thickness = 1e-3\n set Material = AS4/PEEK\nend\n"
      "subsection Mesh\n set Cells in x = 2\n set Cells in y = 2\nend\n" +
      interface + motion;
  const Scene scene = read_scene_from_string(text, "debonding block");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  // A pre-crack x < 1e-3 holds the nodal points of the edge x = 0: a quarter of the area.
  const double area = crack.empty() ? 4e-6 : 3e-6, G = mode_two ? 1719 : 969;
  const double strength =
      mode_two ? (strength_normal == 80e6 ? 100e6 : strength_normal) : strength_normal;
  double peak = 0, max_balance = 0;
  // 1 m/s: the interface needs about 40 um of opening (softening plus the plies' own
  // stretch), reached in 40 us, a hundred times the plies' wave transit time.
  // Run until the interface has opened 1.5 times its final gap plus the plies' stretch.
  const double final_gap = 2 * (mode_two ? 1719 : 969) / strength,
               stretch = 2 * strength / 10.1e9 * 1e-3;
  const double t_end = std::max(6e-5, 1.5 * (final_gap + stretch) / speed);
  while (state.time < t_end)
  {
    solver.step(state);
    // Mean traction over the interface, from the points (the reaction would also
    // carry the plies' inertia once the interface lets go).
    const auto &mi = model.interfaces[0];
    double mean = 0;
    for (unsigned int q = 0; q < mi.paired.points.n_points; ++q)
    {
      const auto st = interface_point_state(interface_points(model, state, 0), mi.cohesive,
                                            state.interfaces[0].points[q], q, state.u.data());
      mean += mi.paired.points.weight[q] *
              std::hypot(st.traction[0], std::hypot(st.traction[1], st.traction[2]));
    }
    peak = std::max(peak, mean / area);
    max_balance = std::max(max_balance, std::abs(state.energies.balance()));
  }
  // In mode I the normal traction is gone at the final normal gap; full debonding also
  // waits for the shear mode when its ratio of final to onset gap is larger (doc/theory.md).
  unsigned int debonded = 0;
  for (const auto &s : state.interfaces[0].points)
    debonded += mode_two ? s.debonded : damage_of(model.interfaces[0].cohesive, s) >= 1;
  const std::string what =
      law + (mode_two ? ", mode II" : ", mode I") + " block" +
      (crack.empty() ? std::string() : ", pre-crack " + crack) +
      (stiffness != 1e15 ? fmt(", penalty %.0e N/m^3", stiffness) : std::string());
  std::printf("%s: %lu steps of %.3g s\n", what.c_str(), state.n_steps, state.dt);
  check(debonded == model.interfaces[0].paired.points.n_points,
        what + ": every interface point lost its " + (mode_two ? "bond" : "normal stiffness") +
            " (" + std::to_string(debonded) + ")");
  // 1 %: the release is recorded at the end gap of each step (first order in the step)
  // and the plies' stress waves add a little dynamic opening.
  check_relative(what + ": released fracture energy per area (J/m^2)",
                 state.energies.fracture / area, G, 0.01);
  // (With a pre-crack the stress over the rest is not uniform: no peak check.)
  if (crack.empty() && !mode_two)
    // Uniform uniaxial stress, every point at its peak together; sampled at the steps,
    // so within the softening over one step (up to 0.3 % for the softest penalty).
    check_relative(what + ": peak mean interface traction (Pa)", peak, strength, 5e-3);
  else if (crack.empty())
    // Shear through a block with free ends is not uniform (shear lag): the mean
    // traction at the peak stays below the strength.
    check(peak <= strength * 1.02 && peak > 0.9 * strength,
          what + fmt(": peak mean shear traction %.4g Pa between 0.9 and 1.02 times the strength",
                     peak));
  check_below(what + ": energy balance error over the run (fraction)",
              max_balance / state.energies.largest, 0.01);
}
} // namespace

int
main()
{
  for (const std::string law : {"mi-crisfield", "benzeggagh-kenane"})
  {
    pull(law, false);
    pull(law, true);
  }
  // Penalty stiffness from 1e12 to 1e16 N/m^3 with the automatic step: no instability,
  // the same released energy and a closed balance. The strength is lowered to 10 MPa so
  // (shear too) that even 1e12 keeps the onset gap (10 um) below the final one (194 um).
  for (const double k : {1e12, 1e13, 1e14, 1e15, 1e16})
    pull("mi-crisfield", false, k, 10e6, 1.0);
  // A pre-cracked quarter starts debonded and releases nothing.
  pull("benzeggagh-kenane", false, 1e15, 80e6, 1.0, "x < 1e-3");
  return finish();
}
