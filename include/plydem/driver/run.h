#pragma once
/**
 * @file
 * A run from a scene: model, time step, time loop with output, history, progress,
 * checkpoints and summary; a restart from a checkpoint; and the report of
 * `plydem --check`.
 */
#include <plydem/scene/scene.h>

#include <iosfwd>
#include <memory>
#include <string>

namespace plydem
{
class Model;
struct Checkpoint;
class Distribution;

struct RunOptions
{
  unsigned int threads = 0; ///< 0: the scene's Time / Threads
  bool quiet = false;
  /// Directories below which the scene may INCLUDE files besides its own (--include-dir).
  std::vector<std::string> include_dirs;
  /// Continue from the checkpoint in this directory (empty: a new run).
  std::string restart_directory;
  /// That checkpoint, if it has been read already (else the run reads it).
  std::shared_ptr<Checkpoint> checkpoint;
  /// The MPI ranks of a distributed run (null: one process; solver/distribution.h).
  Distribution *distribution = nullptr;
};

/// Exit codes of the command line.
enum ExitCode : int
{
  exit_success = 0,
  exit_bad_input = 2,
  exit_numerical_failure = 3,
  /// An output file could not be written (the message names it).
  exit_output_failure = 4,
  exit_interrupted_int = 130,
  exit_interrupted_term = 143
};

/// The time step a run uses: the automatic one or the scene's fixed step, checked
/// against the stable step (InputError if it exceeds it).
double
choose_time_step(const Model &model);

/// Most steps a run accepts, and the count above which `--check` warns.
constexpr double max_steps = 1e9;
constexpr double many_steps = 1e8;
/// Mass scaling that adds more than this fraction of the mass is warned about
/// (`--check` and the run's log).
constexpr double mass_scaling_warning = 0.05;

/// The number of steps of @p dt to the scene's end time, counted as the run counts
/// them. Throws InputError when @p dt is not a positive finite number, or the count
/// is zero or above max_steps; the message names the step, the count and what makes
/// the step small (the fixed step; the material's density and wave speed, the
/// grading, the cells; the interface stiffness). source/driver/time_step.cc.
unsigned long
check_step_count(const Model &model, double dt);

/// Empty when something loads @p model during the run (a load, a prescribed motion, an
/// initial velocity, an impactor that reaches the laminate); else what is missing, for
/// the warning of `--check` and the run's log.
std::string
nothing_loads(const Model &model);

/// Throws InputError when 'Time / Damping' times @p dt exceeds 2, where the step
/// would reverse velocities rather than damp them. source/driver/time_step.cc.
void
check_damping(const Model &model, double dt);

/// Runs the scene (or continues it from options.restart_directory); writes its output;
/// returns an ExitCode. InputError propagates.
int
run_scene(const Scene &scene, const RunOptions &options, std::ostream &log);

/**
 * What the command line does with a scene file: reads it (for a restart without one,
 * the scene the checkpoint's run started from), then checks it (@p check) or runs it;
 * prints bad input and internal errors on std::cerr; returns the exit code.
 */
int
execute_scene(std::string scene_file, bool check, const RunOptions &options);

/// The checkpoint file of an output directory.
std::string
checkpoint_path(const std::string &directory);

/// Throws InputError naming 'Output / Directory' when the scene's output directory
/// cannot be created or written (checked without creating anything).
void
check_output_directory(const Scene &scene);

/// Prints the model size, stable step, what limits it and the memory estimate; on
/// @p n_ranks > 1 MPI ranks, the partition of the work among them.
void
check_scene(const Scene &scene, std::ostream &out, unsigned int n_ranks = 1);

} // namespace plydem
