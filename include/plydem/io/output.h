#pragma once
/**
 * @file
 * What a run writes: VTU per ply and frame grouped by a PVTU record and a PVD time
 * series (plies.pvd), the interface surfaces (interfaces.pvd), the crack faces inside
 * plies (cracks.pvd), history.csv and
 * summary.json. Every file is written whole (atomically renamed into place); the
 * records of what has been written are kept in the State, so that a restart continues
 * the series. Throws OutputError (io/atomic_file.h) when a file cannot be written.
 */
#include <plydem/io/impact_measures.h>

#include <array>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace plydem
{
class Model;
struct State;

class OutputWriter
{
public:
  /// Creates @p directory if needed (OutputError when it cannot).
  explicit OutputWriter(const std::string &directory);

  /// Writes @p state as frame @p tag (default: the next frame number) and rewrites the
  /// PVD records; a numbered frame counts in state.output.
  void
  write_frame(const Model &model, State &state, const std::string &tag = "");

private:
  void
  write_plies(const Model &model, const State &state, const std::string &tag) const;
  /// The faces of the ply interfaces, or (@p cracks) of the cracks inside plies.
  void
  write_interfaces(const Model &model, const State &state, const std::string &name,
                   bool cracks) const;

  std::string directory;
};

/**
 * history.csv: one row per call, written whole with one system call so that a kill
 * never leaves a ragged row. A restart truncates the file to the rows of its
 * checkpoint (state.output.history_bytes) and appends.
 */
class HistoryWriter
{
public:
  /// @p resume: continue the file of a restarted run, else start it with its header.
  HistoryWriter(const Model &model, const std::string &file, State &state, bool resume);
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter &) = delete;
  HistoryWriter &
  operator=(const HistoryWriter &) = delete;
  void
  write_row(const Model &model, State &state);

private:
  void
  write_text(const std::string &text, State &state);
  std::string file;
  int fd = -1;
  /// The projected delamination area, kept up row by row.
  DelaminationMap delamination;
};

/// Debonded area (m^2), released fracture energy and frictional work (J) of debonding
/// interface @p k, summed over its points.
std::array<double, 3>
interface_totals(const Model &model, const State &state, unsigned int k);

/// The model has a debonding ply interface (crack faces inside plies aside).
bool
has_delamination(const Model &model);

/// Per ply: the fracture energy its crack faces have released (their law's record), J.
std::vector<double>
crack_release_per_ply(const Model &model, const State &state);

/// How far the crack faces of one ply are open: the area-weighted mean normal opening
/// and the largest interpenetration (0 where none), m.
struct CrackOpening
{
  double mean = 0, closure = 0;
};

/// Per ply: the opening of its crack faces now.
std::vector<CrackOpening>
crack_opening_per_ply(const Model &model, const State &state);

/// Largest balance error (fraction of the largest energy) a run passes without a warning.
constexpr double balance_warning_limit = 0.01;

/// Facts of a finished (or failed) run for summary.json.
struct RunFacts
{
  std::string status; ///< "completed", "numerical_failure" or "interrupted"
  std::string message;
  double wall_seconds = 0;
  double max_balance_fraction = 0;
  /// The largest energy balance error of the run exceeded balance_warning_limit.
  bool balance_warning = false;
  /// MPI ranks of the run (threads are per rank).
  unsigned int ranks = 1;
};

void
write_summary(const std::string &file,
              const Model &model,
              const State &state,
              unsigned int threads,
              const RunFacts &facts);
} // namespace plydem
