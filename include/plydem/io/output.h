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
struct OutputSchedule;
struct Ownership;
struct State;

/**
 * Which part of the model this process writes and sums. One process writes the whole
 * model; on several MPI ranks each rank writes the cells it owns (ownership->cell_rank)
 * and the interface faces whose first point it owns, as pieces NAME_TAG.RANK.vtu of one
 * PVTU record per frame (the ranks' pieces together are the one-process frame), and
 * adds the points and nodes it owns to a history row's sums.
 */
struct OutputShare
{
  const Ownership *ownership = nullptr; ///< null: the whole model
  unsigned int rank = 0;

  bool
  whole() const;
  /// This process writes cell @p cell of ply @p ply.
  bool
  owns_cell(unsigned int ply, unsigned int cell) const;
  /// This process counts node @p node in its sums.
  bool
  owns_node(unsigned int node) const;
  /// This process counts point @p p of interface @p k in its sums.
  bool
  owns_point(unsigned int k, unsigned int p) const;
  /// The rank that writes face @p face of interface @p k.
  unsigned int
  face_rank(const Model &model, unsigned int k, std::size_t face) const;
};

class OutputWriter
{
public:
  /// Creates @p directory if needed (OutputError when it cannot); @p clean: removes the
  /// temporary files of a killed run first (one process per directory does).
  explicit OutputWriter(const std::string &directory, bool clean = true);

  /// Writes @p state as frame @p tag (default: the next frame number) and rewrites the
  /// PVD records; a numbered frame counts in state.output. One process: write_pieces()
  /// and write_records() for the whole model.
  void
  write_frame(const Model &model, State &state, const std::string &tag = "");

  /// The tag of the frame @p tag names ("": the next frame number, 00000, 00001, ...).
  static std::string
  frame_tag(const State &state, const std::string &tag);
  /// This process's share of frame @p tag: the plies' pieces, the interfaces' and the
  /// cracks' (on several ranks: each rank its own, before rank 0 writes the records).
  void
  write_pieces(const Model &model,
               const State &state,
               const std::string &tag,
               const OutputShare &share) const;
  /// The records of frame @p tag of every piece of @p share's ranks (PVTU, PVD) and the
  /// impactor (one process or rank 0, once every rank has written its pieces).
  void
  write_records(const Model &model,
                State &state,
                const std::string &tag,
                const OutputShare &share) const;

private:
  void
  write_plies(const Model &model,
              const State &state,
              const std::string &tag,
              const OutputShare &share) const;
  /// The faces of the ply interfaces, or (@p cracks) of the cracks inside plies.
  void
  write_interfaces(const Model &model,
                   const State &state,
                   const std::string &name,
                   bool cracks,
                   const OutputShare &share) const;

  std::string directory;
};

/**
 * The parts of a history row that are sums over interface points and nodes (and the
 * largest values over them): each process adds the points and nodes its OutputShare
 * owns, so that the sums over ranks make the row (in one process, the whole sums).
 */
struct RowTotals
{
  /// Per debonding ply interface: debonded area, fracture energy, friction work; per
  /// ply: crack release, area-weighted crack opening, crack face area; the added mass's
  /// kinetic energy; per probe: u_x, u_y, u_z.
  std::vector<double> sums;
  /// Per ply: the largest interpenetration of its crack faces.
  std::vector<double> largest;
};

/// This process's part of the row of @p state.
RowTotals
row_totals(const Model &model, const State &state, const OutputShare &share);

/// Throws InputError naming @p file when a restart cannot continue it: shorter than the
/// rows the checkpoint covers (@p o's history_bytes), or those rows changed since (their
/// digest).
void
check_history_continues(const std::string &file, const OutputSchedule &o);

/**
 * history.csv: one row per call, written whole with one system call so that a kill
 * never leaves a ragged row, and cut back to its whole rows when a write fails (a full
 * disk). A restart truncates the file to the rows of its checkpoint
 * (state.output.history_bytes, checked by check_history_continues()) and appends.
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
  /// The row of @p state with the totals over every rank.
  void
  write_row(const Model &model, State &state, const RowTotals &totals);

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
interface_totals(const Model &model,
                 const State &state,
                 unsigned int k,
                 const OutputShare &share = OutputShare());

/// The largest in-plane cell (m) at the points of debonding interface @p k whose damage
/// has started in @p state (some fracture energy released): the shorter side of the
/// in-plane extent of the face through each such point; 0 where none has. The same on
/// every rank once the state is gathered.
double
largest_damaged_cell(const Model &model, const State &state, unsigned int k);

/// The model has a debonding ply interface (crack faces inside plies aside).
bool
has_delamination(const Model &model);

/// Per ply: the fracture energy its crack faces have released (their law's record), J.
std::vector<double>
crack_release_per_ply(const Model &model,
                      const State &state,
                      const OutputShare &share = OutputShare());

/// How far the crack faces of one ply are open: the area-weighted mean normal opening
/// and the largest interpenetration (0 where none), m.
struct CrackOpening
{
  double mean = 0, closure = 0;
  /// Crack-face points that slid past every face of their partner side (a fragment
  /// carried beyond the crack's end): nothing holds them in contact any more.
  unsigned long without_partner = 0;
  double area_without_partner = 0;
};

/// Per ply: the opening of its crack faces now, and the points without a partner face.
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
  /// The balance watch's report when the error passed its report level (empty: never).
  std::string balance_growth;
  bool balance_growth_exponential = false;
};

void
write_summary(const std::string &file,
              const Model &model,
              const State &state,
              unsigned int threads,
              const RunFacts &facts);
} // namespace plydem
