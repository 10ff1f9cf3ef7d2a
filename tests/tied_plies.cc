// Tied plies: a two-ply [0/0] beam whose plies are bonded by the penalty interface
// deflects as the same beam meshed as one body, with matching and with non-matching
// in-plane meshes. Quasi-static: a ramped pressure, critically damped first mode.
#include "test_tools.h"

using namespace plydem;
using namespace plydem::test;

namespace
{
/// Midspan deflection of the simply supported beam of ss_beam_vibration.prm (half
/// span modelled) under a uniform pressure on its top, once the motion has died out.
double
deflection(const std::string &layup_and_mesh, const std::string &label, double &kinetic_fraction)
{
  const std::string text = "subsection Laminate\n set Length x = 0.025\n set Length y = 0.002\n" +
                           layup_and_mesh +
                           "subsection Boundary condition 1\n set Type = fixed\n set Region = x < "
                           "1e-9\n set Components = z\nend\n"
                           "subsection Boundary condition 2\n set Type = symmetry\n set Region = x "
                           "> 0.025 - 1e-9\n set Components = x\nend\n"
                           "subsection Boundary condition 3\n set Type = symmetry\n set Region = y "
                           "< 1e-9\n set Components = y\nend\n"
                           "subsection Load 1\n set Type = pressure\n set Region = z > 2e-3 - "
                           "1e-9\n set Pressure = 1e4\n"
                           " set Time function = ramp(3e-4)\nend\n"
                           // Critical damping of the first mode (f1 = 3382 Hz): c = 2 w1.
                           "subsection Time\n set Damping = 42500\nend\n"
                           "subsection Output\n set Probes = midspan: 0.025, 0, 1e-3\nend\n";
  const Scene scene = read_scene_from_string(text, label);
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const unsigned int probe = model.probes[0].node;
  while (state.time < 1.2e-3)
    solver.step(state);
  kinetic_fraction = state.energies.kinetic / state.energies.strain;
  std::printf("%s: %lu steps, %u interface points\n", label.c_str(), state.n_steps,
              model.n_interface_points());
  return -(state.u[3 * probe + 2] - state.dt * state.v[3 * probe + 2]);
}
} // namespace

int
main()
{
  double ke;
  const double one = deflection(
      "set Layup = 0\n set Ply thickness = 2e-3\nend\n"
      "subsection Mesh\n set Polynomial degree = 2\n set Cells in x = 10\n set Cells in y = 1\n"
      " set Cells per ply thickness = 2\nend\n",
      "one body", ke);
  check_below("one body: kinetic / strain energy at the end (quasi-static)", ke, 1e-3);
  // Euler-Bernoulli estimate for scale: w = 5 q L^4 / (384 E I).
  const double q = 1e4 * 0.002, L = 0.05, EI = 139.3e9 * 0.002 * 8e-9 / 12;
  std::printf("one body: midspan deflection %.6g m (Euler-Bernoulli %.6g m)\n", one,
              5 * q * L * L * L * L / (384 * EI));

  const double matching =
      deflection("set Layup = 0/0\n set Ply thickness = 1e-3\nend\n"
                 "subsection Mesh\n set Polynomial degree = 2\n set Cells in x = 10\n"
                 " set Cells in y = 1\nend\n",
                 "two tied plies, matching", ke);
  check_below("two tied plies, matching: kinetic / strain energy at the end", ke, 1e-3);
  // 1 %: the penalty (alpha = 50) adds a compliance of about t / (50 h) of the
  // interlaminar shear, far below 1 % of the bending deflection.
  check_relative("two tied plies, matching meshes: midspan deflection (m)", matching, one, 0.01);

  const double nonmatching =
      deflection("set Layup = 0/0\n set Ply thickness = 1e-3\nend\n"
                 "subsection Mesh\n set Polynomial degree = 2\n set Ply cells in x = 10, 7\n"
                 " set Cells in y = 1\nend\n",
                 "two tied plies, non-matching", ke);
  check_relative("two tied plies, non-matching meshes (10 / 7 cells): midspan deflection (m)",
                 nonmatching, one, 0.01);

  // Kinematic ties on matching meshes merge the two plies' interface nodes: the same
  // discrete system as the one body (its nodes, masses and stiffness), so the same
  // deflection to round-off (the order of the sums differs).
  const double ties =
      deflection("set Layup = 0/0\n set Ply thickness = 1e-3\nend\n"
                 "subsection Mesh\n set Polynomial degree = 2\n set Cells in x = 10\n"
                 " set Cells in y = 1\nend\nsubsection Interfaces\n set Intact points = tie\nend\n",
                 "two plies held by kinematic ties, matching", ke);
  check_relative("two plies held by kinematic ties, matching meshes: midspan deflection (m)", ties,
                 one, 1e-9);
  const double ties_nonmatching =
      deflection("set Layup = 0/0\n set Ply thickness = 1e-3\nend\n"
                 "subsection Mesh\n set Ply cells in x = 20, 14\n set Cells in y = 1\nend\n"
                 "subsection Interfaces\n set Intact points = tie\nend\n",
                 "two plies held by kinematic ties, non-matching, degree 1", ke);
  const double one_linear = deflection(
      "set Layup = 0\n set Ply thickness = 2e-3\nend\n"
      "subsection Mesh\n set Cells in x = 20\n set Cells in y = 1\n"
      " set Cells per ply thickness = 2\nend\n",
      "one body, degree 1", ke);
  // 2 %: the coarser ply's cells (14 against 20 along the span) bend less well
  // (degree-1 cells lock in bending); the tie itself adds no compliance.
  check_relative("two plies held by kinematic ties, non-matching meshes (20 / 14 cells, degree 1): "
                 "midspan deflection against one body of 20 cells (m)",
                 ties_nonmatching, one_linear, 0.02);

  const double gauss =
      deflection("set Layup = 0/0\n set Ply thickness = 1e-3\nend\n"
                 "subsection Mesh\n set Polynomial degree = 2\n set Ply cells in x = 10, 7\n"
                 " set Cells in y = 1\nend\nsubsection Interfaces\n set Quadrature = gauss\nend\n",
                 "two tied plies, non-matching, Gauss points", ke);
  check_relative(
      "two tied plies, non-matching meshes, Gauss interface points: midspan deflection (m)", gauss,
      one, 0.01);
  return finish();
}
