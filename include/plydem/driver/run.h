#pragma once
/**
 * @file
 * A run from a scene: model, time step, time loop with output, history, progress and
 * summary, and the report of `plydem --check`.
 */
#include <plydem/scene/scene.h>

#include <iosfwd>

namespace plydem
{
class Model;

struct RunOptions
{
  unsigned int threads = 0; ///< 0: the scene's Time / Threads
  bool quiet = false;
};

/// Exit codes of the command line.
enum ExitCode : int
{
  exit_success = 0,
  exit_bad_input = 2,
  exit_numerical_failure = 3
};

/// The time step a run uses: the automatic one or the scene's fixed step, checked
/// against the stable step (InputError if it exceeds it).
double
choose_time_step(const Model &model);

/// Runs the scene; writes its output; returns an ExitCode. InputError propagates.
int
run_scene(const Scene &scene, const RunOptions &options, std::ostream &log);

/// Prints the model size, stable step, what limits it and the memory estimate.
void
check_scene(const Scene &scene, std::ostream &out);
} // namespace plydem
