// A cube cell of T300/976 under cyclic simple shear (homogeneous displacement
// u = gamma y e_x, lateral motion held): the Hoffman model gives an elastic-plastic
// loop; every point stays on or inside the yield surface; and over the cycles the work
// done on the cell equals the change of its elastic energy plus the plastic
// dissipation, the sum of sigma : d eps_p. Since the Hoffman flow under shear has
// normal components (the linear terms of the criterion) and simple shear holds the
// lateral strains, transverse compression builds up and the shear stress rises above
// S12 along the surface: the loop is not the flat-topped one of pure shear (that is
// tested at a point in hoffman_point). Optional argument: a CSV file of the loop.
#include "test_tools.h"

#include <fstream>

using namespace plydem;
using namespace plydem::test;

int
main(int argc, char **argv)
{
  const std::string text =
      "subsection Laminate\n set Length x = 1e-3\n set Length y = 1e-3\n set Layup = 0\n"
      " set Ply thickness = 1e-3\nend\n"
      "subsection Mesh\n set Cells in x = 1\n set Cells in y = 1\nend\n"
      "subsection Plasticity\n set Model = hoffman\nend\n";
  const Scene scene = read_scene_from_string(text, "cyclic shear");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 1e-9);
  check(model.plies[0]->hoffman != nullptr, "the T300/976 ply has Hoffman plasticity");

  const double gamma_y = 100e6 / 5.58e9; // S12 / G12
  const double amplitude = 2.5 * gamma_y;
  const unsigned int n = 500; // increments per quarter cycle
  std::vector<double> path;   // gamma: 0 -> +a -> -a -> +a -> 0
  for (unsigned int i = 1; i <= n; ++i)
    path.push_back(amplitude * i / n);
  for (unsigned int cycle = 0; cycle < 2; ++cycle)
  {
    for (unsigned int i = 1; i <= 2 * n; ++i)
      path.push_back(amplitude * (1 - 2.0 * i / (2 * n)));
    for (unsigned int i = 1; i <= 2 * n; ++i)
      path.push_back(amplitude * (-1 + 2.0 * i / (2 * n)));
  }
  for (unsigned int i = 1; i <= n; ++i)
    path.push_back(amplitude * (1 - double(i) / n));

  std::ofstream csv;
  if (argc > 1)
  {
    csv.open(argv[1]);
    csv << "gamma,sigma_12,sigma_22,sigma_33\n";
  }
  std::vector<double> f(state.u.size()), f_prev(state.u.size(), 0.0),
      u_prev(state.u.size(), 0.0);
  double work = 0, dissipation = 0, se = 0, ie = 0, tau_max = 0, tau_min = 0, worst_index = 0;
  const double volume = 1e-9;
  for (const double gamma : path)
  {
    for (unsigned int k = 0; k < model.n_nodes; ++k)
    {
      state.u[3 * k] = gamma * model.X[3 * k + 1];
      state.u[3 * k + 1] = state.u[3 * k + 2] = 0;
    }
    const ForceTotals ft = solver.compute_forces(state, f);
    se = ft.strain;
    ie = ft.interface;
    (void)ie;
    dissipation += ft.plastic;
    // Work of the nodal forces that impose the motion (the internal forces), trapezoid.
    for (std::size_t i = 0; i < f.size(); ++i)
      work += 0.5 * (f[i] + f_prev[i]) * (state.u[i] - u_prev[i]);
    f_prev = f;
    u_prev = state.u;
    std::array<double, 6> e, s;
    const auto &b = model.plies[0]->block;
    for (unsigned int q = 0; q < b.n_qp; ++q)
    {
      point_strain_stress(b, state.plastic_of(0), 0, q, state.u.data(), e, s);
      worst_index = std::max(worst_index, hoffman_index(*b.hoffman, s.data()));
    }
    cell_average_strain_stress(b, state.plastic_of(0), 0, state.u.data(), e, s);
    tau_max = std::max(tau_max, s[5]);
    tau_min = std::min(tau_min, s[5]);
    if (csv)
      csv << gamma << ',' << s[5] << ',' << s[1] << ',' << s[2] << '\n';
  }
  std::printf(
      "cyclic shear to +-%.4g: work %.6g J, dissipation %.6g J, final elastic energy %.6g J\n",
      amplitude, work, dissipation, se);
  check_below("largest Hoffman index of the points over the cycles (1: on the surface)",
              worst_index, 1 + 1e-9);
  // Back at gamma = 0 the plastic strain leaves residual stresses: elastic energy.
  check(se > 0.1 * dissipation,
        fmt("residual elastic energy at gamma = 0 after the cycles: %.4g J", se));
  std::printf("shear stress range over the cycles: %.4g to %.4g Pa\n", tau_min, tau_max);
  check(dissipation > 0.01 * se, fmt("plastic dissipation %.4g J over the cycles", dissipation));
  (void)volume;
  // Work = elastic energy change + dissipation. The trapezoid of the work and the
  // backward Euler sigma_n+1 . d eps_p of the dissipation differ by O(increment): 0.5 %.
  check_relative("work done = elastic energy + plastic dissipation (J)", se + dissipation, work,
                 5e-3);
  return finish();
}
