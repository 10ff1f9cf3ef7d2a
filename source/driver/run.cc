#include <plydem/driver/advisor.h>
#include <plydem/driver/balance_watch.h>
#include <plydem/driver/model_size.h>
#include <plydem/driver/run.h>
#include <plydem/fracture/crack_insertion.h>
#include <plydem/io/atomic_file.h>
#include <plydem/io/checkpoint.h>
#include <plydem/io/output.h>
#include <plydem/scene/parameters.h>
#include <plydem/scene/symmetry.h>
#include <plydem/solver/distribution.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>
#include <plydem/solver/ties.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <new>
#include <ostream>
#include <sstream>
#include <unistd.h>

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

namespace
{
/// Whether the time function @p f is nonzero somewhere in [0, @p end]: sampled as the
/// reader samples it for finite values.
bool
ever_nonzero(const TimeFunction &f, const double end)
{
  constexpr unsigned int n_samples = 256;
  for (unsigned int i = 0; i <= n_samples; ++i)
    if (f(end * i / n_samples) != 0)
      return true;
  return false;
}
} // namespace

std::string
nothing_loads(const Model &model)
{
  const Scene &scene = model.scene;
  const double end = scene.time.end_time;
  for (const NodalLoad &l : model.loads)
    if (std::any_of(l.values.begin(), l.values.end(), [](double v) { return v != 0; }) &&
        ever_nonzero(model.time_functions[l.time_function], end))
      return "";
  for (const Constraint &c : model.constraints)
    if (is_driven(c) && ever_nonzero(model.time_functions[c.time_function], end))
      return "";
  if (std::any_of(model.initial_velocity.begin(), model.initial_velocity.end(),
                  [](double v) { return v != 0; }))
    return "";
  const ImpactorSpec &im = scene.impactor;
  if (im.on() && im.velocity > 0 && im.gap < im.velocity * end)
    return "";
  std::string why = "nothing loads the model: no load, prescribed motion or initial velocity "
                    "is nonzero during the run";
  if (im.on())
    why +=
        ", and the impactor (Gap " + format_number(im.gap) + " m at " + format_number(im.velocity) +
        " m/s) does not reach the laminate before 'Time / End time' = " + format_number(end) + " s";
  return why + "; every displacement and energy will stay 0";
}

void
check_output_directory(const Scene &scene)
{
  namespace fs = std::filesystem;
  const std::string &dir = scene.output.directory;
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  // The nearest existing ancestor must be a writable directory (and the directory
  // itself, if it exists, a directory).
  while (!p.empty() && !fs::exists(p, ec) && p != p.parent_path())
    p = p.parent_path();
  const bool ok = !ec && fs::is_directory(p, ec) && ::access(p.c_str(), W_OK | X_OK) == 0;
  if (!ok)
    throw InputError("bad input in " + scene.file + ": entry 'Output / Directory' = '" + dir +
                     "' cannot be created or written (" +
                     (fs::exists(p, ec) && !fs::is_directory(p, ec)
                          ? "'" + p.string() + "' is a file"
                          : "'" + p.string() + "' is not writable") +
                     "); allowed: a directory this user may create or write");
}

std::string
checkpoint_path(const std::string &directory)
{
  return directory + "/checkpoint.h5";
}

namespace
{
/// For a restart's log: where it writes, when the scene's 'Output / Directory' names
/// another directory (a run moved or copied); else empty.
std::string
elsewhere_than_named(const Scene &scene)
{
  namespace fs = std::filesystem;
  const auto named = std::find_if(scene.entries.begin(), scene.entries.end(),
                                  [](const auto &e) { return e.first == "Output / Directory"; });
  std::error_code ec;
  if (named == scene.entries.end() || named->second == scene.output.directory ||
      fs::equivalent(named->second, scene.output.directory, ec))
    return "";
  return "; writing into " + scene.output.directory + "/, not into 'Output / Directory' = '" +
         named->second + "'";
}

volatile std::sig_atomic_t received_signal = 0;
/// Signals received so far (capped): a repeated one is counted, not obeyed at once.
volatile std::sig_atomic_t signal_count = 0;

extern "C" void
on_signal(const int signal)
{
  // The first signal decides the exit code; the others only add to the count.
  if (received_signal == 0)
    received_signal = signal;
  if (signal_count < 1000)
    signal_count = signal_count + 1;
}

/// SIGINT and SIGTERM end the run at the next step boundary (with a checkpoint) while
/// it lives; the previous handlers come back after.
class SignalGuard
{
public:
  SignalGuard()
  {
    received_signal = 0;
    signal_count = 0;
    struct sigaction sa = {};
    sa.sa_handler = on_signal;
    // The handler stays for repeated signals: an impatient second Ctrl-C must not kill
    // the process while it writes the checkpoint and the summary. SA_RESTART: a write
    // the signal interrupts goes on.
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~SignalGuard()
  {
    if (received_signal != 0)
    {
      // The run is ending on a signal: a later one must not kill the process between
      // here and its exit (a loaded machine delays that exit by tenths of a second).
      std::signal(SIGINT, SIG_IGN);
      std::signal(SIGTERM, SIG_IGN);
      return;
    }
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }

private:
  struct sigaction old_int = {}, old_term = {};
};

using Clock = std::chrono::steady_clock;

/// Steps between the questions all ranks ask together of what one rank alone may know
/// (a signal received, rank 0's wall clock for checkpoints): a few microseconds each.
constexpr unsigned long rank_poll_interval = 16;

double
seconds_since(const Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// One run of a scene, new or continued from a checkpoint.
class Run
{
public:
  Run(const Scene &scene, const RunOptions &options, std::ostream &log)
      : scene(scene), options(options), log(log), out(scene.output), start(Clock::now()),
        distribution(options.distribution), root(!distribution || distribution->root())
  {
  }
  int
  execute();

private:
  const Scene &scene;
  const RunOptions &options;
  std::ostream &log;
  const OutputSpec &out;
  const Clock::time_point start;
  /// The ranks of a distributed run (null: one process); rank 0 writes every file
  /// and the log, from the state gathered on it.
  Distribution *distribution;
  const bool root;
  Clock::time_point last_progress, last_checkpoint;
  std::unique_ptr<Model> model;
  State state;
  std::unique_ptr<ExplicitSolver> solver;
  std::unique_ptr<OutputWriter> writer;
  std::unique_ptr<HistoryWriter> history;
  /// Crack insertion (null where no ply may crack).
  std::unique_ptr<CrackInsertion> cracks;
  /// What the failure report writes of the last state known to be good. A state's
  /// energies are checked only by the step after it (the strain energy of u^n in step
  /// n): the copy taken last is a candidate, and becomes the good one at the next copy.
  struct Good
  {
    std::vector<double> u, v;
    Energies energies;
    double time = 0, max_balance_abs = 0;
    unsigned long n_steps = 0;
    bool valid = false;
  } good, candidate;
  static void
  copy_state(const State &s, Good &g)
  {
    g.u = s.u; // copy assignment: the storage is reused
    g.v = s.v;
    g.energies = s.energies;
    g.time = s.time;
    g.max_balance_abs = s.max_balance_abs;
    g.n_steps = s.n_steps;
    g.valid = true;
  }
  /// The energy balance error's growth, and where the contact kinks are largest.
  BalanceWatch watch;
  std::string balance_growth; ///< the watch's report (empty: none)
  /// The step this process started from (0, or a checkpoint's).
  unsigned long first_step = 0;
  bool resumed = false;

  void
  set_up();
  /// The model and the state, new or from the checkpoint (no exchange between ranks).
  void
  build();
  /// The solver, writers and first frame for the model and state.
  void
  prepare_run();
  /// Runs @p f on this rank; on several ranks an exception E on any rank is thrown on
  /// every rank with the lowest failing rank's message (collective), so that no rank
  /// waits for one that has stopped.
  template <typename E, typename F>
  void
  agreed(const F &f);
  /// Rank 0 writes (@p write) from the state gathered on it; an output failure there
  /// stops every rank with it (collective on several ranks).
  template <typename F>
  void
  root_writes(const F &write, bool gather = true);
  /// Writes frame @p tag ("": the next number): one process the whole frame; on several
  /// ranks each rank its pieces, then rank 0 the records (collective).
  void
  write_frame(const std::string &tag = "");
  /// Writes a row of history.csv: on several ranks from the sums of every rank's part
  /// (the state is not gathered; collective).
  void
  write_history_row();
  /// What this process writes and sums of the model.
  OutputShare
  share() const
  {
    return distribution ? OutputShare{&distribution->ownership, distribution->rank} : OutputShare();
  }
  /// The signal received on any rank (0: none), checked every few steps on several
  /// ranks so that all stop at the same step.
  int
  signal_received() const;
  void
  insert_cracks();
  bool
  done() const
  {
    return state.time >= scene.time.end_time - 1e-9 * state.dt;
  }
  void
  write_due_output();
  void
  maybe_checkpoint();
  /// Keeps the state as the candidate at the steps it is due (the previous candidate,
  /// checked since, becomes the good one).
  void
  keep_good();
  /// The state as the good one, no candidate (where an older one no longer fits the
  /// model).
  void
  remember_good();
  /// The last state whose energies a step has checked before the one that failed.
  const Good &
  last_good() const
  {
    return candidate.valid && candidate.n_steps < state.n_steps ? candidate : good;
  }
  void
  watch_balance();
  std::string
  kink_place(const ContactKinkMark &mark) const;
  void
  progress();
  int
  numerical_failure(const NumericalFailure &f);
  int
  finish(int code, const std::string &status, const std::string &message);
  /// The log's word on crack faces that have lost their partner faces (rank 0, after
  /// the summary gathered the state).
  void
  warn_crack_faces_without_partner();
};

void
Run::set_up()
{
  // Every rank finds the same bad input from the same files, but a check of the
  // machine (the memory left) may differ between ranks: they agree before the first
  // exchange.
  agreed<InputError>([this] { build(); });
  if (distribution)
    distribution->prepare(*model, state);
}

void
Run::build()
{
  check_output_directory(scene);
  // Before the model is built: one that cannot fit is refused, not allocated.
  check_model_size(scene, scene.time.requested_threads(options.threads),
                   distribution ? distribution->ranks_on_this_machine() : 1);
  resumed = !options.restart_directory.empty();
  if (resumed)
  {
    const std::string path = checkpoint_path(options.restart_directory);
    const std::shared_ptr<Checkpoint> held =
        options.checkpoint ? options.checkpoint
                           : std::make_shared<Checkpoint>(read_checkpoint(path));
    Checkpoint &c = *held;
    check_scene_unchanged(scene, c);
    model = std::make_unique<Model>(scene, c.topology);
    check_state_fits(*model, c.state, path);
    if (scene.time.end_time < c.state.time)
      throw InputError("bad input in " + scene.file + ": entry 'Time / End time' = " +
                       format_number(scene.time.end_time) + " s is before the checkpoint's time " +
                       format_number(c.state.time) + " s; allowed: an end time at or after it");
    check_step_count(*model, c.state.dt);
    check_damping(*model, c.state.dt);
    state = std::move(c.state);
    // Before anything is written: the rows the checkpoint covers must be the file's.
    if (root)
      check_history_continues(out.directory + "/history.csv", state.output);
    // An interval changed on restart: the next output is the first one due after now
    // (not a frame every step until the old schedule has caught up).
    const auto changed = [&](const std::string &key, const double now)
    {
      for (const auto &[k, v] : c.entries)
        if (k == key)
          return v != format_number(now) && std::stod(v) != now;
      return true;
    };
    OutputSchedule &o = state.output;
    if (out.vtu_interval > 0 && changed("Output / VTU interval", out.vtu_interval))
      while (o.next_vtu <= state.time)
        o.next_vtu += out.vtu_interval;
    if (out.checkpoint_interval > 0 &&
        changed("Output / Checkpoint interval", out.checkpoint_interval))
      while (o.next_checkpoint <= state.time)
        o.next_checkpoint += out.checkpoint_interval;
  }
  else
  {
    model = std::make_unique<Model>(scene);
    const double dt = choose_time_step(*model);
    check_step_count(*model, dt);
    check_damping(*model, dt);
    state = initial_state(*model, dt);
    if (scene.time.automatic_step)
      state.dt_stable = dt;
    state.output.next_vtu = out.vtu_interval;
    state.output.next_checkpoint = out.checkpoint_interval;
  }
}

void
Run::prepare_run()
{
  solver = std::make_unique<ExplicitSolver>(*model, options.threads, distribution);
  if (scene.fracture.any())
  {
    cracks = std::make_unique<CrackInsertion>(*model);
    if (!resumed)
    {
      state.fragments = count_fragments(*model, state);
      state.crack_check.debonded = count_debonded(*model, state);
    }
  }
  try
  {
    // Rank 0 makes the directory (and clears a killed run's temporary files), then
    // the others open it: on several ranks every rank writes its share of a frame.
    agreed<OutputError>(
        [this]
        {
          if (root)
            writer = std::make_unique<OutputWriter>(out.directory);
        });
    agreed<OutputError>(
        [this]
        {
          if (!root)
            writer = std::make_unique<OutputWriter>(out.directory, false);
        });
  }
  catch (OutputError &e)
  {
    throw InputError("bad input in " + scene.file + ": entry 'Output / Directory' = '" +
                     out.directory + "': " + e.what());
  }
  root_writes(
      [&]
      {
        history =
            std::make_unique<HistoryWriter>(*model, out.directory + "/history.csv", state, resumed);
      },
      false);
  const double steps =
      state.n_steps + std::ceil((scene.time.end_time - state.time) / state.dt - 1e-9);
  if (!options.quiet)
  {
    log << "plydem: " << scene.file << ": " << scene.plies.size() << " plies"
        << (model->continuum() ? " and a continuum" : "") << ", " << model->n_cells() << " cells, "
        << model->n_nodes << " nodes, " << model->n_interface_points()
        << " interface points; dt = " << format_number(state.dt) << " s (limited by "
        << model->stable_step.limited_by << "), " << steps << " steps, " << solver->n_threads()
        << " thread(s)"
        << (distribution ? " on each of " + std::to_string(distribution->n_ranks) + " MPI ranks"
                         : "")
        << std::endl;
    const MassScaling &ms = model->mass_scaling;
    if (ms.added > 0)
      log << "plydem: mass scaling adds " << format_number(ms.added) << " kg, "
          << format_number(100 * ms.added / ms.model_mass) << " % of the mass, on " << ms.cells
          << " cells and " << ms.nodes << " nodes"
          << (ms.added > mass_scaling_warning * ms.model_mass
                  ? std::string(" (WARNING: more than ") +
                        format_number(100 * mass_scaling_warning) +
                        " %: watch added_mass_kinetic in history.csv)"
                  : std::string())
          << std::endl;
    for (const std::string &m : false_symmetries(scene))
      log << "plydem: WARNING: " << m << std::endl;
    if (const std::string w = tie_caveat(*model); !w.empty())
      log << "plydem: WARNING: " << w << std::endl;
    for (const auto &ply : model->plies)
      if (scene.fracture.on(ply->index))
        if (const std::string w =
              uncrackable_ply(*ply, CrackInsertion::facet_counts(*model, *ply),
                              one_cell_directions(scene.plies[ply->index]));
            !w.empty())
          log << "plydem: WARNING: " << w << std::endl;
    if (const std::string why = nothing_loads(*model); !why.empty())
      log << "plydem: WARNING: " << why << std::endl;
    if (resumed)
      log << "plydem: continuing from " << checkpoint_path(options.restart_directory) << " at step "
          << state.n_steps << ", t = " << format_number(state.time) << " s"
          << elsewhere_than_named(scene) << std::endl;
  }
  if (!resumed && out.write_vtu)
    write_frame();
  remember_good();
  first_step = state.n_steps;
  last_progress = last_checkpoint = Clock::now();
}

template <typename E, typename F>
void
Run::agreed(const F &f)
{
  std::string failure;
  try
  {
    f();
  }
  catch (E &e)
  {
    if (!distribution)
      throw;
    failure = e.what();
  }
  if (distribution)
  {
    failure = distribution->first_message(!failure.empty(), failure);
    if (!failure.empty())
      throw E(failure);
  }
}

template <typename F>
void
Run::root_writes(const F &write, const bool gather)
{
  if (distribution && gather)
    distribution->gather_state(*model, state);
  agreed<OutputError>(
      [&]
      {
        if (root)
          write();
      });
}

void
Run::write_frame(const std::string &tag)
{
  if (!distribution)
  {
    writer->write_frame(*model, state, tag);
    return;
  }
  const std::string t = OutputWriter::frame_tag(state, tag);
  agreed<OutputError>([&] { writer->write_pieces(*model, state, t, share()); });
  agreed<OutputError>(
      [&]
      {
        if (root)
          writer->write_records(*model, state, t, share());
      });
  if (tag.empty())
    ++state.output.frames;
}

void
Run::write_history_row()
{
  RowTotals totals = row_totals(*model, state, share());
  if (distribution)
  {
    distribution->sum(totals.sums);
    distribution->max(totals.largest);
    if (has_delamination(*model))
      distribution->gather_debonded(*model, state);
  }
  agreed<OutputError>(
      [&]
      {
        if (root)
          history->write_row(*model, state, totals);
      });
}

int
Run::signal_received() const
{
  if (!distribution)
    return received_signal;
  // Every rank asks at the same steps: all stop at the first such step after a signal.
  if (state.n_steps % rank_poll_interval != 0)
    return 0;
  return static_cast<int>(distribution->max(received_signal));
}

/// Checks for cracks and inserts them: the model is rebuilt and the solver prepared
/// for it; the last good state is the one after the insertion (the old one no longer
/// fits the model).
void
Run::insert_cracks()
{
  if (!cracks || !cracks->due(state))
    return;
  solver->release_open_offsets(state);
  // On several ranks: the state whole on every rank, each rank checks the facets of its
  // cells, and every rank inserts all that were found (the same model on every rank).
  CrackInsertion::Scope scope;
  if (distribution)
  {
    distribution->replicate_state(*model, state);
    scope.mine = [this](const unsigned int ply, const unsigned int cell)
    { return distribution->ownership.cell_rank[ply][cell] == distribution->rank; };
    scope.join = [this](std::vector<CrackedFacet> &f, double &largest)
    { distribution->join_facets(f, largest); };
  }
  const std::vector<CrackedFacet> found =
      cracks->check(*model, state, distribution ? &scope : nullptr);
  if (!found.empty())
  {
    // The step rule of the run's start (choose_time_step); a fixed step the crack faces
    // have made unstable ends the run as a numerical failure, not as bad input.
    const auto time_step = [this](const Model &m)
    {
      try
      {
        return std::min(state.dt_stable > 0 ? state.dt_stable : state.dt, choose_time_step(m));
      }
      catch (InputError &e)
      {
        throw NumericalFailure(
            "the crack faces inserted at t = " + format_number(state.time) +
            " s lower the stable time step to " + format_number(m.stable_step.combined) +
            " s (limited by " + m.stable_step.limited_by +
            "), below 'Time / Time step' = " + format_number(scene.time.fixed_step) +
            " s; use the automatic step (0) or lower 'Fracture / Penalty factor'");
      }
    };
    std::unique_ptr<Model> rebuilt = cracks->insert(*model, state, found, time_step);
    if (!rebuilt)
      return; // nothing new (every facet found was cracked already)
    if (distribution)
      distribution->prepare(*rebuilt, state);
    solver->prepare(*rebuilt);
    model = std::move(rebuilt);
    // The step the new model allows at rest, less what stretched cells still need.
    if (state.dt_stable > 0)
    {
      state.dt_stable = state.dt;
      state.dt = stretched_step(state.dt_stable, solver->last_totals().stretch_strain);
    }
    remember_good();
    if (!options.quiet)
      log << "plydem: step " << state.n_steps << ", t = " << format_number(state.time)
          << " s: " << found.size() << " facet(s) cracked; " << model->n_cells() << " cells, "
          << model->n_nodes << " nodes, dt = " << format_number(state.dt) << " s" << std::endl;
  }
  // Pieces come apart only when the model or a point's debonding changes (counting them
  // visits every node; counting debonded points only the interface points).
  const unsigned long debonded = count_debonded(*model, state);
  if (!found.empty() || debonded != state.crack_check.debonded)
    state.fragments = count_fragments(*model, state);
  state.crack_check.debonded = debonded;
}

void
Run::write_due_output()
{
  OutputSchedule &o = state.output;
  const double dt = state.dt_previous;
  if (state.energy_time >= o.next_history - 1e-12 * dt || done())
  {
    write_history_row();
    o.next_history = out.history_interval > 0 ? o.next_history + out.history_interval : 0;
    while (out.history_interval > 0 && o.next_history <= state.energy_time)
      o.next_history += out.history_interval;
  }
  if (out.write_vtu && out.vtu_interval > 0 && state.time >= o.next_vtu - 1e-9 * dt && !done())
  {
    write_frame();
    o.next_vtu += out.vtu_interval;
  }
}

void
Run::maybe_checkpoint()
{
  OutputSchedule &o = state.output;
  const bool by_time =
      out.checkpoint_interval > 0 && state.time >= o.next_checkpoint - 1e-9 * state.dt_previous;
  bool by_wall = out.checkpoint_wall_seconds > 0 &&
                 seconds_since(last_checkpoint) >= out.checkpoint_wall_seconds;
  // On several ranks, rank 0's clock decides, at steps every rank asks alike.
  if (distribution && out.checkpoint_wall_seconds > 0)
    by_wall = state.n_steps % rank_poll_interval == 0 &&
              distribution->max(root && by_wall ? 1.0 : 0.0) > 0;
  if (done() || !(by_time || by_wall))
    return;
  if (by_time)
    while (o.next_checkpoint <= state.time + 1e-9 * state.dt_previous)
      o.next_checkpoint += out.checkpoint_interval;
  root_writes([&] { write_checkpoint(checkpoint_path(out.directory), *model, state); });
  last_checkpoint = Clock::now();
}

void
Run::keep_good()
{
  // Every step at first (a blow-up in the first steps reports the state just before
  // it), then every 16 steps: a copy of u and v costs a few per cent of a step.
  if (state.n_steps > 256 && state.n_steps % 16 != 0)
    return;
  if (candidate.valid)
    std::swap(good, candidate);
  copy_state(state, candidate);
}

void
Run::remember_good()
{
  copy_state(state, good);
  candidate.valid = false;
}

void
Run::watch_balance()
{
  if (!watch.observe(state.time, state.energies.balance(), state.energies.largest,
                     solver->last_totals()))
    return;
  std::string place = kink_place(watch.worst());
  if (distribution)
  {
    // Every rank takes part in both collectives (the watch fires on every rank alike).
    const double largest = distribution->max(watch.worst().error);
    place = distribution->first_message(!place.empty() && watch.worst().error == largest, place);
  }
  balance_growth = watch.report(place);
  if (!options.quiet)
    log << "plydem: " << (watch.exponential() ? "WARNING: " : "note: ") << balance_growth
        << std::endl;
}

std::string
Run::kink_place(const ContactKinkMark &mark) const
{
  if (mark.error <= 0 || mark.interface >= model->interfaces.size())
    return "";
  const InterfacePoints &ip = interface_points(*model, state, mark.interface);
  if (mark.point >= ip.n_points)
    return "";
  double x[3] = {0, 0, 0};
  const unsigned int ns = ip.slave_per_point;
  for (unsigned int a = 0; a < ns; ++a)
    for (unsigned int d = 0; d < 3; ++d)
      x[d] += ip.slave_values[mark.point * ns + a] *
              model->X[3 * ip.slave_nodes[mark.point * ns + a] + d];
  return model->interface_name(mark.interface) + ", the point at (" + format_number(x[0]) + ", " +
         format_number(x[1]) + ", " + format_number(x[2]) + ") m (" + format_number(mark.error) +
         " J)";
}

void
Run::progress()
{
  if (options.quiet || seconds_since(last_progress) < out.progress_seconds)
    return;
  last_progress = Clock::now();
  const double wall = seconds_since(start);
  const double left_steps = std::ceil((scene.time.end_time - state.time) / state.dt);
  const double remain = wall / std::max(1.0, double(state.n_steps - first_step)) * left_steps;
  const auto &e = state.energies;
  log << std::setprecision(4) << "step " << state.n_steps << "/"
      << state.n_steps + static_cast<unsigned long>(left_steps) << "  t = " << state.time
      << " s  dt = " << state.dt << " s  kinetic " << e.kinetic << " J  strain " << e.strain
      << " J  interface " << e.interface << " J  balance " << 100 * e.balance_fraction()
      << " %  about " << std::setprecision(3) << remain << " s left" << std::endl;
}

int
Run::numerical_failure(const NumericalFailure &f)
{
  const Good &good = last_good();
  log << "plydem: numerical failure: " << f.what() << "; writing the last good state (step "
      << good.n_steps << ", t = " << format_number(good.time) << " s) as frame 'last_good'"
      << std::endl;
  // Each rank's copy holds its owned values of the good step; its ghosts are sent
  // again (a re-pairing since the copy may have made new ones).
  state.u = good.u;
  state.v = good.v;
  if (distribution)
    distribution->exchange_ghosts(state);
  state.time = good.time;
  state.n_steps = good.n_steps;
  state.energies = good.energies;
  state.max_balance_abs = good.max_balance_abs;
  if (out.write_vtu)
    write_frame("last_good");
  return finish(exit_numerical_failure, "numerical_failure", f.what());
}

int
Run::finish(const int code, const std::string &status, const std::string &message)
{
  if (code == exit_success && out.write_vtu)
    write_frame();
  RunFacts facts;
  facts.status = status;
  facts.message = message;
  facts.wall_seconds = seconds_since(start);
  facts.ranks = distribution ? distribution->n_ranks : 1;
  // The largest imbalance of the run against the largest energy of the run.
  facts.max_balance_fraction =
      state.energies.largest > 0 ? state.max_balance_abs / state.energies.largest : 0.0;
  // More than 1 % of the largest energy unaccounted for: not to be trusted unseen.
  facts.balance_warning = facts.max_balance_fraction > balance_warning_limit;
  facts.balance_growth = balance_growth;
  facts.balance_growth_exponential = watch.reported() && watch.exponential();
  root_writes(
      [&] {
        write_summary(out.directory + "/summary.json", *model, state, solver->n_threads(), facts);
      });
  if (!options.quiet)
    log << "plydem: " << status << ": " << state.n_steps << " steps in "
        << format_number(facts.wall_seconds) << " s; energy balance error "
        << format_number(100 * state.energies.balance_fraction()) << " % (max "
        << format_number(100 * facts.max_balance_fraction) << " %); output in " << out.directory
        << "/" << std::endl;
  // A driven test (displacement or velocity constraints) meant as quasi-static whose
  // fracture was not: its loads carry inertia (doc/theory.md §13).
  const bool driven = std::any_of(model->constraints.begin(), model->constraints.end(), is_driven);
  if (driven && state.energies.max_kinetic_ratio_damage > quasi_static_kinetic_ratio)
    log << "plydem: WARNING: not quasi-static while damage grew: kinetic energy reached "
        << format_number(100 * state.energies.max_kinetic_ratio_damage)
        << " % of the stored energy (limit " << format_number(100 * quasi_static_kinetic_ratio)
        << " %); a slower loading, or a finer cohesive zone (cracks that jump ahead ring), lowers "
           "it"
        << std::endl;
  if (root && model->scene.fracture.any())
    warn_crack_faces_without_partner();
  if (root)
    for (unsigned int k = 0; k < model->interfaces.size(); ++k)
      if (model->interfaces[k].debonding && !model->interfaces[k].is_crack())
        if (const std::string w = damage_resolution_warning(
              model->scene, *model, k, largest_damaged_cell(*model, state, k));
            !w.empty())
          log << "plydem: WARNING: " << w << std::endl;
  if (state.n_collapsed > 0)
    log << "plydem: note: interface points were released " << state.n_collapsed
        << " time(s) where the faces that make their frame were crushed flat or turned over "
           "(doc/theory.md §4b; summary.json: interface_points_released_collapsed)"
        << std::endl;
  if (facts.balance_warning)
    log << "plydem: WARNING: energy balance error "
        << format_number(100 * facts.max_balance_fraction) << " % exceeds "
        << format_number(100 * balance_warning_limit) << " % of the largest energy of the run"
        << std::endl;
  return code;
}

void
Run::warn_crack_faces_without_partner()
{
  // Crack faces re-pair only with the faces of their own crack: past its end they have
  // no contact, and a fragment may pass through the material beyond (doc/theory.md §8d).
  const std::vector<CrackOpening> opening = crack_opening_per_ply(*model, state);
  for (unsigned int p = 0; p < opening.size(); ++p)
    if (opening[p].without_partner > 0)
      log << "plydem: WARNING: " << opening[p].without_partner << " crack-face point(s) of ply "
          << p + 1 << " (" << format_number(opening[p].area_without_partner)
          << " m^2) slid past every face of their crack's other side: they have no contact "
             "there, and a fragment so carried may pass through the material beyond "
             "(summary.json: cracks / faces_without_partner)"
          << std::endl;
  // A tenth of the ply's thickness is far beyond what the contact allows (none by
  // impulses; stress / K_N = stress h / (alpha E), a small fraction of h, by penalty):
  // faces re-paired already inside the other side, which contact holds where it found
  // them.
  for (unsigned int p = 0; p < opening.size(); ++p)
    if (const double h = model->plies[p]->z1 - model->plies[p]->z0; opening[p].closure > 0.1 * h)
      log << "plydem: WARNING: crack faces of ply " << p + 1 << " overlap by up to "
          << format_number(opening[p].closure) << " m, " << format_number(opening[p].closure / h)
          << " of the ply's thickness: fragments that slid and re-paired already inside the "
             "other side (summary.json: cracks / largest_closure)"
          << std::endl;
}

int
Run::execute()
{
  // Installed before the build: a signal during it ends the run before anything is
  // written, with a word, rather than silently.
  SignalGuard signals;
  set_up();
  const int build_signal =
      distribution ? static_cast<int>(distribution->max(received_signal)) : received_signal;
  if (build_signal != 0)
  {
    log << "plydem: interrupted by signal " << build_signal
        << " while the model was being built; nothing written" << std::endl;
    return build_signal == SIGINT ? exit_interrupted_int : exit_interrupted_term;
  }
  prepare_run();
  try
  {
    while (!done())
    {
      solver->step(state);
      watch_balance();
      insert_cracks();
      write_due_output();
      keep_good();
      maybe_checkpoint();
      progress();
      if (const int signal = signal_received(); signal != 0)
      {
        root_writes([&] { write_checkpoint(checkpoint_path(out.directory), *model, state); });
        log << "plydem: interrupted by signal " << signal << " at step " << state.n_steps
            << ", t = " << format_number(state.time) << " s; checkpoint written to "
            << checkpoint_path(out.directory) << " (continue with plydem --restart "
            << out.directory << ")";
        if (signal_count > 1)
          log << "; " << signal_count << " signals received, the checkpoint completed first";
        log << std::endl;
        return finish(signal == SIGINT ? exit_interrupted_int : exit_interrupted_term,
                      "interrupted", "interrupted by signal " + std::to_string(signal));
      }
    }
  }
  catch (NumericalFailure &f)
  {
    return numerical_failure(f);
  }
  return finish(exit_success, "completed", "");
}
} // namespace

int
execute_scene(std::string scene_file, const bool check, const RunOptions &options_in)
{
  try
  {
    RunOptions options = options_in;
    // Started by mpirun on several ranks: every rank runs the scene, each its part.
    int mpi_on = 0;
    MPI_Initialized(&mpi_on);
    std::unique_ptr<Distribution> distribution;
    if (mpi_on != 0)
    {
      distribution = std::make_unique<Distribution>(MPI_COMM_WORLD);
      if (distribution->n_ranks == 1)
        distribution.reset();
    }
    options.distribution = distribution.get();
    // A restart reads its checkpoint once: for the scene file it was run from, and the
    // state.
    if (!options.restart_directory.empty())
    {
      options.checkpoint =
          std::make_shared<Checkpoint>(read_checkpoint(checkpoint_path(options.restart_directory)));
      if (scene_file.empty())
        scene_file = options.checkpoint->scene_file;
    }
    Scene scene = read_scene(scene_file, options.include_dirs);
    // A restart writes where it was pointed, whatever 'Output / Directory' says: a run
    // moved or copied continues in its new place, never in the one it came from.
    if (!options.restart_directory.empty())
      scene.output.directory = options.restart_directory;
    if (check)
    {
      check_scene(scene, std::cout, distribution ? distribution->n_ranks : 1);
      return exit_success;
    }
    return run_scene(scene, options, std::cout);
  }
  catch (InputError &e)
  {
    std::cerr << "plydem: " << e.what() << std::endl;
    return exit_bad_input;
  }
  catch (std::bad_alloc &)
  {
    // The estimate (driver/model_size.h) passed, but the model did not fit after all:
    // said as such, with what the process may use.
    std::cerr << "plydem: out of memory while building or running the model: it needs more "
                 "than this process may use (the machine's memory, its address-space limit, "
                 "ulimit -v, or its control group's); allowed: a smaller model (fewer cells or "
                 "plies), fewer threads, or a higher limit"
              << std::endl;
    int mpi_on = 0;
    MPI_Initialized(&mpi_on);
    if (mpi_on != 0 && dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      MPI_Abort(MPI_COMM_WORLD, exit_bad_input);
    return exit_bad_input;
  }
  catch (std::exception &e)
  {
    // On one rank only, perhaps: said here (other ranks' output is silenced) and every
    // rank stopped, rather than left waiting.
    std::fprintf(stderr, "plydem: internal error: %s\n", e.what());
    int mpi_on = 0;
    MPI_Initialized(&mpi_on);
    if (mpi_on != 0 && dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

int
run_scene(const Scene &scene, const RunOptions &options, std::ostream &log)
{
  try
  {
    Run run(scene, options, log);
    return run.execute();
  }
  catch (OutputError &e)
  {
    log << std::flush;
    std::cerr << "plydem: output failure: " << e.what() << std::endl;
    return exit_output_failure;
  }
}
} // namespace plydem
