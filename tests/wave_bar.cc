// 1D wave in a bar (uniaxial strain: lateral displacements held), velocity v0 imposed
// at x = 0: the front reaches x after x / c with c = sqrt(C11 / rho), and the stress
// behind it is rho c v0 (doc/benchmarks.md, explicit dynamics).
#include "test_tools.h"

#include <vector>

using namespace plydem;
using namespace plydem::test;

namespace
{
std::string base_text; // prm/verification/wave_bar.prm

void
wave(const std::string &cell, unsigned int degree, unsigned int cells, const bool reduced = false)
{
  const double L = 0.1, v0 = 1.0;
  const std::string text = base_text + "subsection Mesh\n set Cell type = " + cell +
                           "\n set Polynomial degree = " + std::to_string(degree) +
                           "\n set Cells in x = " + std::to_string(cells) +
                           (reduced ? "\n set Integration = reduced" : "") + "\nend\n";
  const Scene scene = read_scene_from_string(text, "wave");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const double rho = model.plies[0]->material.density, C11 = model.plies[0]->block.C[0];
  const double c = std::sqrt(C11 / rho), sigma = rho * c * v0;
  const double area = 1e-3 * 1e-3;

  // Node at x = L/2 (any of the section's nodes).
  unsigned int probe = 0;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
    if (std::abs(model.X[3 * n] - L / 2) < 1e-9)
      probe = n;
  // Behind the front the probe moves at v0: u = v0 (t - x/c). A line fitted to u(t)
  // once u exceeds half the rise over one cell crossing gives the arrival time as its
  // zero; the reaction at x = 0 gives the stress until the reflection returns at 2L/c.
  std::vector<double> ts, us;
  double reaction_sum = 0;
  unsigned int reaction_n = 0;
  const double t_cross = L / cells / c;
  while (state.time < 1.5 * L / c)
  {
    solver.step(state);
    const double t = state.energy_time;
    const double u = state.u[3 * probe] - state.dt * state.v[3 * probe];
    if (u > 5 * v0 * t_cross)
    {
      ts.push_back(t);
      us.push_back(u);
    }
    if (t > 0.2 * L / c && t < 1.8 * L / c)
    {
      // The support pushes the bar along +x: compressive stress rho c v0.
      reaction_sum += state.reaction_force[0];
      ++reaction_n;
    }
  }
  double st = 0, su = 0, stt = 0, stu = 0;
  const double n = ts.size();
  for (std::size_t i = 0; i < ts.size(); ++i)
  {
    st += ts[i];
    su += us[i];
    stt += ts[i] * ts[i];
    stu += ts[i] * us[i];
  }
  const double slope = (n * stu - st * su) / (n * stt - st * st);
  const double arrival = (st * slope - su) / (n * slope); // the fit's zero
  const std::string what = "wave in a bar, " + cell + " degree " + std::to_string(degree) +
                           (reduced ? " one-point" : "") + ", " +
                           std::to_string(cells) + " cells";
  // 2 %: the front is smeared over a few cells by the discrete dispersion; the fitted
  // line is insensitive to the ringing behind it.
  check_relative(what + ": arrival time at L/2 (s)", arrival, L / 2 / c, 0.02);
  check_relative(what + ": particle velocity behind the front (m/s)", slope, v0, 0.02);
  // 3 %: the mean over the plateau filters the Gibbs ringing of central differences.
  check_relative(what + ": stress behind the front (Pa)", reaction_sum / reaction_n / area, sigma,
                 0.03);
  // A plane wave strains every cell uniformly but for the front's few cells: the
  // hourglass control holds almost nothing (below the 5 % that flags a one-point model).
  if (reduced)
    check_below(what + ": largest hourglass / strain energy", state.energies.max_hourglass_ratio,
                0.05);
}
} // namespace

int
main(int argc, char **argv)
{
  if (argc < 2)
  {
    std::printf("usage: test_wave_bar prm/verification/wave_bar.prm\n");
    return 1;
  }
  base_text = read_text(argv[1]);
  wave("hexahedron", 1, 100);
  wave("hexahedron", 2, 50);
  wave("hexahedron", 1, 100, true);
  wave("wedge", 1, 100);
  return finish();
}
