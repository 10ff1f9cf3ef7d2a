// Free vibration of a simply supported beam (prm/verification/ss_beam_vibration.prm):
// the first frequency against Timoshenko beam theory, and the energy balance of an
// undamped run of 10^4 steps.
#include "test_tools.h"

#include <plydem/solver/lowest_mode.h>

#include <vector>

using namespace plydem;
using namespace plydem::test;

namespace
{
std::string base_text;

/// First bending frequency of a simply supported Timoshenko beam (rad/s): the lower
/// root of det[[kGA k^2 - rho A w^2, -kGA k], [-kGA k, EI k^2 + kGA - rho I w^2]] = 0.
double
timoshenko_omega(double E, double G, double rho, double L, double b, double h)
{
  const double kappa = 5.0 / 6, A = b * h, I = b * h * h * h / 12, k = M_PI / L;
  const double a2 = rho * rho * A * I;
  const double a1 =
      -(rho * A * E * I * k * k + rho * A * kappa * G * A + rho * I * kappa * G * A * k * k);
  const double a0 = kappa * G * A * E * I * k * k * k * k;
  return std::sqrt((-a1 - std::sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2));
}

struct Result
{
  double omega, max_balance, max_hourglass_ratio;
  unsigned int steps;
  LowestMode lanczos; ///< the same model's lowest frequency, before the run
};

/// Runs @p steps steps (0: 2.2 periods of @p omega_guess) and measures the period
/// from the upward zero crossings of the midspan velocity... of its displacement.
Result
run(const std::string &overrides, double omega_guess, unsigned int steps)
{
  const Scene scene = read_scene_from_string(base_text + overrides, "ss_beam_vibration.prm");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const unsigned int probe = model.probes[0].node;
  const unsigned int n =
      steps > 0 ? steps : static_cast<unsigned int>(2.2 * 2 * M_PI / omega_guess / state.dt);
  std::vector<double> crossings;
  double prev = 0, max_abs_balance = 0;
  for (unsigned int s = 0; s < n; ++s)
  {
    solver.step(state);
    max_abs_balance = std::max(max_abs_balance, std::abs(state.energies.balance()));
    const double w = state.u[3 * probe + 2] - state.dt * state.v[3 * probe + 2];
    // Downward zero crossings of the displacement (it starts upwards), interpolated.
    if (s > 0 && prev > 0 && w <= 0)
      crossings.push_back(state.energy_time - state.dt * w / (w - prev));
    prev = w;
  }
  Result r;
  r.steps = n;
  r.omega = crossings.size() >= 2
                ? 2 * M_PI * (crossings.size() - 1) / (crossings.back() - crossings.front())
                : 0;
  r.max_balance = max_abs_balance / state.energies.largest;
  r.max_hourglass_ratio = state.energies.max_hourglass_ratio;
  r.lanczos = lowest_mode(model, 6000, 1);
  return r;
}
} // namespace

int
main(int argc, char **argv)
{
  if (argc < 2)
  {
    std::printf("usage: test_vibration prm/verification/ss_beam_vibration.prm\n");
    return 1;
  }
  base_text = read_text(argv[1]);

  // T300/976 preset: E1 = 139.3 GPa, G13 = 5.58 GPa, rho = 1540 kg/m^3.
  const double omega = timoshenko_omega(139.3e9, 5.58e9, 1540, 0.05, 0.002, 0.002);
  std::printf("Timoshenko beam: f1 = %.2f Hz\n", omega / (2 * M_PI));

  // Degree 2: 2 % (Timoshenko theory's shear coefficient and the beam's Poisson
  // coupling differ from 3D elasticity by well under 1 % at L/h = 25).
  for (const char *mesh : {"10, 2", "20, 2"})
  {
    const std::string cx = std::string(mesh).substr(0, 2), cz = std::string(mesh).substr(4);
    const Result r = run("subsection Mesh\n set Cells in x = " + cx +
                             "\n set Cells per ply thickness = " + cz + "\nend\n",
                         omega, 0);
    check_relative("degree 2, " + cx + " x " + cz + " cells: first frequency (Hz)",
                   r.omega / (2 * M_PI), omega / (2 * M_PI), 0.02);
    // The advisor's estimate before the run (solver/lowest_mode.h) is the discrete
    // model's own lowest frequency: the run's period, to the 1 % it claims.
    check(r.lanczos.converged, "degree 2, " + cx + " cells: Lanczos converged in " +
                                   std::to_string(r.lanczos.iterations) + " iterations");
    check_relative("degree 2, " + cx + " cells: Lanczos lowest frequency / the run's (Hz)",
                   r.lanczos.frequency, r.omega / (2 * M_PI), 0.01);
  }
  // Degree 1 with full integration locks in bending: its frequency lies above the
  // analytic one and falls towards it as the mesh is refined.
  double previous = 1e300;
  for (const char *cx : {"10", "20", "40"})
  {
    const Result r =
        run(std::string("subsection Mesh\n set Polynomial degree = 1\n set Cells in x = ") + cx +
                "\n set Cells per ply thickness = 4\nend\n",
            omega, 0);
    const double error = r.omega / omega - 1;
    std::printf("degree 1, %s x 4 cells: f1 = %.2f Hz, %+.1f %% (shear locking)\n", cx,
                r.omega / (2 * M_PI), 100 * error);
    check(error > 0 && r.omega < previous,
          std::string("degree 1, ") + cx + " cells: stiffer than the beam, converging from above");
    check_relative(std::string("degree 1, ") + cx + " cells: Lanczos lowest frequency / the run's (Hz)",
                   r.lanczos.frequency, r.omega / (2 * M_PI), 0.01);
    previous = r.omega;
  }

  // One-point hexahedra with hourglass control (doc/theory.md §2c) do not lock: at the
  // 10 x 4 cells where full integration is far too stiff they give the converged
  // degree-2 frequency within 1 %. Their hourglass energy is the part of the bending
  // energy that varies linearly across a cell: of n cells through the thickness each
  // holds (h/n)^2 / 12 of the curvature's energy density, 1/n^2 of the bending energy
  // (6.25 % at n = 4), plus a little shear: between 0.9 and 1.2 times 1/n^2.
  const Result fine = run("subsection Mesh\n set Cells in x = 20\n set Cells per ply thickness = 2\nend\n",
                          omega, 0);
  for (const char *cz : {"4", "2"})
  {
    const Result r = run(std::string("subsection Mesh\n set Polynomial degree = 1\n set Integration = "
                                     "reduced\n set Cells in x = 10\n set Cells per ply thickness = ") +
                             cz + "\nend\n",
                         omega, 0);
    const std::string what = std::string("one-point, 10 x ") + cz + " cells: ";
    std::printf("%sf1 = %.2f Hz (%+.2f %% from the 20 x 2 degree-2 beam, %+.2f %% from Timoshenko)\n",
                what.c_str(), r.omega / (2 * M_PI), 100 * (r.omega / fine.omega - 1),
                100 * (r.omega / omega - 1));
    if (std::string(cz) == "4")
      check_relative(what + "first frequency / the converged degree-2 beam's", r.omega / fine.omega,
                     1.0, 0.01);
    check_relative(what + "Lanczos lowest frequency / the run's (Hz)", r.lanczos.frequency,
                   r.omega / (2 * M_PI), 0.01);
    const double n = std::stod(cz);
    check(r.max_hourglass_ratio > 0.9 / (n * n) && r.max_hourglass_ratio < 1.2 / (n * n),
          what + fmt("largest hourglass / strain energy %.4f, about 1/n^2 of the bending", r.max_hourglass_ratio));
    check_below(what + "max |energy balance| / largest energy", r.max_balance, 1e-6);
  }

  // Energy balance of the undamped run over 10^4 steps: 0.1 %.
  const Result e = run("", omega, 10000);
  check_below("undamped vibration, 10^4 steps: max |energy balance| / largest energy",
              e.max_balance, 1e-3);
  return finish();
}
