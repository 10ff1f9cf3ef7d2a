#pragma once
/**
 * @file
 * What a run writes: VTU per ply and frame grouped by a PVTU record and a PVD time
 * series (plies.pvd), the interface surfaces (interfaces.pvd), history.csv and
 * summary.json. Reads the model and the solver; changes neither.
 */
#include <array>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace plydem
{
class Model;
class ExplicitSolver;

class OutputWriter
{
public:
  OutputWriter(const Model &model, const std::string &directory);

  /// Writes the current state as frame @p tag (default: the frame number).
  void
  write_frame(const ExplicitSolver &solver, const std::string &tag = "");

  unsigned int
  n_frames() const
  {
    return frames;
  }

private:
  void
  write_interfaces(const ExplicitSolver &solver, const std::string &name) const;

  const Model &model;
  std::string directory;
  unsigned int frames = 0;
  std::vector<std::pair<double, std::string>> ply_records, interface_records;
};

/// history.csv: one row per call.
class HistoryWriter
{
public:
  HistoryWriter(const Model &model, const std::string &file);
  ~HistoryWriter();
  void
  write_row(const ExplicitSolver &solver);

private:
  const Model &model;
  std::ostream *out;
};

/// Debonded area (m^2), released fracture energy and frictional work (J) of debonding
/// interface @p k, summed over its points.
std::array<double, 3>
interface_totals(const Model &model, const ExplicitSolver &solver, unsigned int k);

/// Facts of a finished (or failed) run for summary.json.
struct RunFacts
{
  std::string status; ///< "completed" or "numerical_failure"
  std::string message;
  double wall_seconds = 0;
  double max_balance_fraction = 0;
};

void
write_summary(const std::string &file,
              const Model &model,
              const ExplicitSolver &solver,
              const RunFacts &facts);
} // namespace plydem
