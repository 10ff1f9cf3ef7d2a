#include <plydem/driver/model_size.h>
#include <plydem/driver/run.h>
#include <plydem/io/output.h>
#include <plydem/scene/parameters.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <thread>

namespace plydem
{
double
choose_time_step(const Model &model)
{
  const auto &t = model.scene.time;
  const double stable = model.stable_step.combined;
  if (t.automatic_step)
    return t.safety_factor * stable;
  if (t.fixed_step > stable)
  {
    std::ostringstream s;
    s << "bad input in " << model.scene.file << ": entry 'Time / Time step' = " << t.fixed_step
      << " s exceeds the stable time step " << stable << " s (limited by "
      << model.stable_step.limited_by << "); allowed: 0 (automatic) or a step <= " << stable
      << " s";
    throw InputError(s.str());
  }
  return t.fixed_step;
}

int
run_scene(const Scene &scene, const RunOptions &options, std::ostream &log)
{
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  check_model_size(scene, options.threads > 0 ? options.threads
                          : scene.time.threads > 0
                              ? scene.time.threads
                              : std::max(1u, std::thread::hardware_concurrency()));
  const Model model(scene);
  const double dt = choose_time_step(model);
  const unsigned long n_total = check_step_count(model, dt);
  ExplicitSolver solver(model, dt, options.threads);
  const auto &out_spec = scene.output;

  if (!options.quiet)
    log << "plydem: " << scene.file << ": " << model.plies.size() << " plies, " << model.n_cells()
        << " cells, " << model.n_nodes << " nodes, " << model.n_interface_points()
        << " interface points; dt = " << dt << " s (limited by " << model.stable_step.limited_by
        << "), " << n_total << " steps, " << solver.n_threads() << " thread(s)" << std::endl;

  OutputWriter writer(model, out_spec.directory);
  HistoryWriter history(model, out_spec.directory + "/history.csv");
  if (out_spec.write_vtu)
    writer.write_frame(solver);

  // The last state known to be good, kept every few steps for a failure report.
  std::vector<double> good_u = solver.u, good_v = solver.v;
  Energies good_energies = solver.energies;
  double good_time = 0, max_balance_abs = 0;
  double next_vtu = out_spec.vtu_interval, next_history = 0;
  auto last_progress = clock::now();
  RunFacts facts;
  facts.status = "completed";
  int code = exit_success;
  try
  {
    while (solver.n_steps < n_total)
    {
      solver.step();
      max_balance_abs = std::max(max_balance_abs, std::abs(solver.energies.balance()));
      if (solver.energy_time >= next_history - 1e-12 * dt || solver.n_steps == n_total)
      {
        history.write_row(solver);
        next_history = out_spec.history_interval > 0 ? next_history + out_spec.history_interval : 0;
        while (out_spec.history_interval > 0 && next_history <= solver.energy_time)
          next_history += out_spec.history_interval;
      }
      if (solver.n_steps % 64 == 0)
      {
        good_u = solver.u;
        good_v = solver.v;
        good_time = solver.time;
        good_energies = solver.energies;
      }
      if (out_spec.write_vtu && out_spec.vtu_interval > 0 && solver.time >= next_vtu - 1e-9 * dt &&
          solver.n_steps < n_total)
      {
        writer.write_frame(solver);
        next_vtu += out_spec.vtu_interval;
      }
      const auto now = clock::now();
      if (!options.quiet &&
          std::chrono::duration<double>(now - last_progress).count() >= out_spec.progress_seconds)
      {
        last_progress = now;
        const double wall = std::chrono::duration<double>(now - start).count();
        const double remain = wall / solver.n_steps * (n_total - solver.n_steps);
        const auto &e = solver.energies;
        log << std::setprecision(4) << "step " << solver.n_steps << "/" << n_total
            << "  t = " << solver.time << " s  dt = " << dt << " s  kinetic " << e.kinetic
            << " J  strain " << e.strain << " J  interface " << e.interface << " J  balance "
            << 100 * e.balance_fraction() << " %  about " << std::setprecision(3) << remain
            << " s left" << std::endl;
      }
    }
  }
  catch (NumericalFailure &f)
  {
    code = exit_numerical_failure;
    facts.status = "numerical_failure";
    facts.message = f.what();
    log << "plydem: numerical failure: " << f.what()
        << "; writing the last good state (t = " << good_time << " s) as frame 'last_good'"
        << std::endl;
    solver.u = good_u;
    solver.v = good_v;
    solver.time = good_time;
    solver.energies = good_energies;
    if (out_spec.write_vtu)
      writer.write_frame(solver, "last_good");
  }
  if (code == exit_success && out_spec.write_vtu)
    writer.write_frame(solver);
  facts.wall_seconds = std::chrono::duration<double>(clock::now() - start).count();
  // The largest imbalance of the run against the largest energy of the run.
  const double max_balance =
      solver.energies.largest > 0 ? max_balance_abs / solver.energies.largest : 0.0;
  facts.max_balance_fraction = max_balance;
  write_summary(out_spec.directory + "/summary.json", model, solver, facts);
  if (!options.quiet)
    log << "plydem: " << facts.status << ": " << solver.n_steps << " steps in "
        << facts.wall_seconds << " s; energy balance error "
        << 100 * solver.energies.balance_fraction() << " % (max " << 100 * max_balance
        << " %); output in " << out_spec.directory << "/" << std::endl;
  return code;
}
} // namespace plydem
