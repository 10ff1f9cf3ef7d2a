// Boundary conditions and loads: a prescribed displacement is followed exactly, a
// symmetry plane holds only its normal component, load vectors add up to the force or
// pressure they stand for, and at quasi-static equilibrium the reactions balance the
// applied load.
#include "test_tools.h"

using namespace plydem;
using namespace plydem::test;

int
main()
{
  const std::string base = "subsection Laminate\n set Length x = 0.02\n set Length y = 0.004\n set "
                           "Layup = 0/90\n set Ply thickness = 1e-3\nend\n"
                           "subsection Mesh\n set Cells in x = 10\n set Cells in y = 2\n set "
                           "Polynomial degree = 2\nend\n";
  {
    // Cantilever: clamped at x = 0, symmetry y = 0, tip point load, critically damped.
    const std::string text =
        base +
        "subsection Boundary condition 1\n set Type = fixed\n set Region = x < 1e-9\nend\n"
        "subsection Boundary condition 2\n set Type = symmetry\n set Region = y < 1e-9\n set "
        "Components = y\nend\n"
        "subsection Load 1\n set Type = point\n set Point = 0.02, 0, 2e-3\n set Force = 0, 0, -2\n"
        " set Time function = ramp(2e-4)\nend\n"
        "subsection Load 2\n set Type = pressure\n set Region = z > 2e-3 - 1e-9\n set Pressure = "
        "1000\n"
        " set Time function = ramp(2e-4)\nend\n"
        "subsection Load 3\n set Type = patch\n set Region = x > 0.02 - 1e-9\n set Force = 0.5, 0, "
        "0\n"
        " set Time function = ramp(2e-4)\nend\n"
        "subsection Time\n set Damping = 20000\nend\n";
    const Scene scene = read_scene_from_string(text, "cantilever");
    const Model model(scene);
    check_relative("point load: sum of nodal forces (N)", model.loads[0].total[2], -2, 1e-12);
    check_relative("pressure 1 kPa on the top: total force (N)", model.loads[1].total[2],
                   -1000 * 0.02 * 0.004, 1e-10);
    check_below("pressure on the top: in-plane components (N)",
                std::abs(model.loads[1].total[0]) + std::abs(model.loads[1].total[1]), 1e-14);
    check_relative("patch load on the end face: total force (N)", model.loads[2].total[0], 0.5,
                   1e-10);
    ExplicitSolver solver(model, 1);
    State state = initial_state(model, 0.9 * model.stable_step.combined);
    while (state.time < 1.5e-3)
      solver.step(state);
    const double applied = -2 - 0.08;
    check_relative("quasi-static cantilever: applied z force (N)", state.applied_force[2], applied,
                   1e-12);
    // Equilibrium within 0.1 %: the remaining motion of the damped relaxation.
    check_relative("quasi-static cantilever: reaction z = -applied (N)", state.reaction_force[2],
                   -applied, 1e-3);
    check_relative("quasi-static cantilever: reaction x = -patch load (N)", state.reaction_force[0],
                   -0.5, 1e-3);
    bool symmetry_ok = true;
    for (const auto &c : model.constraints)
      if (c.kind == Constraint::Kind::zero && model.X[3 * (c.dof / 3)] > 1e-9)
        symmetry_ok = symmetry_ok && c.dof % 3 == 1 && std::abs(state.u[c.dof]) == 0;
    check(symmetry_ok, "symmetry plane y = 0: only u_y is held, and it stays zero");
    std::printf("energy balance error %.3g\n", state.energies.balance_fraction());
    check_below("quasi-static cantilever: energy balance error (fraction)",
                state.energies.balance_fraction(), 0.01);
  }
  {
    // Prescribed displacement d(t) = 1e-5 m * ramp(1e-4) along x on the end face.
    const std::string text =
        base +
        "subsection Boundary condition 1\n set Type = fixed\n set Region = x < 1e-9\nend\n"
        "subsection Boundary condition 2\n set Type = displacement\n set Region = x > 0.02 - 1e-9\n"
        " set Components = x\n set Value = 1e-5, 0, 0\n set Time function = ramp(1e-4)\nend\n";
    const Scene scene = read_scene_from_string(text, "displacement");
    const Model model(scene);
    ExplicitSolver solver(model, 1);
    State state = initial_state(model, 0.9 * model.stable_step.combined);
    double err = 0;
    while (state.time < 1.5e-4)
    {
      solver.step(state);
      for (const auto &c : model.constraints)
        if (c.kind == Constraint::Kind::displacement)
          err = std::max(err, std::abs(state.u[c.dof] - 1e-5 * std::min(1.0, state.time / 1e-4)));
    }
    check_below("prescribed displacement: largest deviation from d(t) (m)", err, 1e-18);
    check_below("prescribed displacement: energy balance error (fraction)",
                state.energies.balance_fraction(), 0.01);
  }
  {
    // A support (unilateral): a [0/90] strip falls at 2 m/s onto a support under its
    // bottom face, is stopped there, and lifts off again as its compression wave comes
    // back; the bottom never goes below the support, the support only pushes, and the
    // energy balance holds (the stopping is an inelastic impact booked as reaction work).
    const std::string text =
        "subsection Laminate\n set Length x = 0.02\n set Length y = 0.004\n set Layup = 0/90\n"
        " set Ply thickness = 1e-3\nend\n"
        "subsection Mesh\n set Cells in x = 10\n set Cells in y = 2\n set Cells per ply thickness "
        "= 2\nend\n"
        "subsection Boundary condition 1\n set Type = support\n set Region = z < 1e-9\n"
        " set Components = z\nend\n"
        "subsection Initial velocity 1\n set Region = 1\n set Velocity z = -2\nend\n";
    const Scene scene = read_scene_from_string(text, "support");
    const Model model(scene);
    ExplicitSolver solver(model, 1);
    State state = initial_state(model, 0.9 * model.stable_step.combined);
    double lowest = 0, least_reaction = 0, top_velocity = -2;
    const double c3 = std::sqrt(model.plies[0]->material.E3 / model.plies[0]->material.density);
    // Three crossings of the 2 mm thickness by the through-thickness wave.
    while (state.time < 3 * 2e-3 / c3)
    {
      solver.step(state);
      for (const auto &c : model.constraints)
        lowest = std::min(lowest, state.u[c.dof]);
      least_reaction = std::min(least_reaction, state.reaction_force[2]);
    }
    double vz = 0, m = 0;
    for (unsigned int n = 0; n < model.n_nodes; ++n)
    {
      vz += model.mass[n] * state.v[3 * n + 2];
      m += model.mass[n];
    }
    top_velocity = vz / m;
    check_below("support: the bottom never below it (m)", -lowest, 1e-18);
    check_below("support: it only pushes (smallest z reaction, N)", -least_reaction, 1e-12);
    check(top_velocity > 0, "support: the strip lifts off again (mean z velocity " +
                                std::to_string(top_velocity) + " m/s)");
    check_below("support: energy balance error (fraction)", state.energies.balance_fraction(),
                1e-4);
  }
  return finish();
}
