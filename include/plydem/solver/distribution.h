#pragma once
/**
 * @file
 * A run on several MPI ranks (doc/theory.md §14): the partition of the work
 * (solver/partition.h), the ghost exchange of displacements and velocities every step
 * (deal.II's Utilities::MPI::NoncontiguousPartitioner on the degree-of-freedom
 * numbers of the model), the sums of a step's totals over ranks, the interface points
 * re-paired on one rank made known to all, and the state gathered on rank 0 for
 * output, history and checkpoints. Every rank holds the whole model and a State of
 * full size, whose owned entries (and ghosts) are current.
 */
#include <plydem/solver/partition.h>

#include <mpi.h>

#include <memory>
#include <string>
#include <vector>

namespace dealii::Utilities::MPI
{
class NoncontiguousPartitioner;
class MPI_InitFinalize;
} // namespace dealii::Utilities::MPI

namespace plydem
{
struct CrackedFacet;

/// True when this process was started by an MPI launcher (mpirun, mpiexec, srun).
bool
launched_by_mpi();

/// MPI for the life of the returned object when launched_by_mpi(), else null (a
/// process started without a launcher never initialises MPI).
std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize>
initialise_mpi(int &argc, char **&argv);

class Distribution
{
public:
  /// The ranks of @p communicator (MPI must be initialised).
  explicit Distribution(MPI_Comm communicator);
  ~Distribution();

  MPI_Comm communicator;
  unsigned int rank = 0, n_ranks = 1;
  bool
  root() const
  {
    return rank == 0;
  }

  Ownership ownership;
  RankWork work;

  /// How many ranks share this rank's machine (shared memory).
  unsigned int
  ranks_on_this_machine() const
  {
    return local_ranks;
  }

  /// Partitions @p model (collective): the ownership, this rank's work for the
  /// pairings of @p state, and the ghost exchange. Every rank takes rank 0's
  /// state.dt (computed alike; sent so that no difference in the last digit could make
  /// the ranks count their steps apart).
  void
  prepare(const Model &model, State &state);

  /// Sends the owned displacements and velocities that other ranks read and receives
  /// this rank's ghosts (collective).
  void
  exchange_ghosts(State &state);

  /// Sums @p values over ranks, in place (collective).
  void
  sum(std::vector<double> &values) const;
  /// Largest of @p value over ranks (collective).
  double
  max(double value) const;

  /// The largest of each of @p values over ranks, in place (collective).
  void
  max(std::vector<double> &values) const;

  /// Rank 0's copy of the debonded flags of every interface point made current from
  /// their owners (collective): each rank sends the points it owns that debonded since
  /// it last sent (a point never heals), so that a history row's projected
  /// delamination area is the one-process area without gathering the state.
  void
  gather_debonded(const Model &model, State &state);

  /// The points of debonding interfaces this rank owns that it re-paired in this step
  /// (interface, point), sent with their history and pairing to every rank; then the
  /// work and the ghosts follow the new pairings (collective). Returns how many points
  /// were re-paired over all ranks.
  unsigned long
  share_repaired(const Model &model,
                 State &state,
                 const std::vector<std::pair<unsigned int, unsigned int>> &repaired);

  /// Makes the state on rank 0 whole: the owned displacements, velocities, plastic
  /// and interface histories, pairings and constraint reactions of every rank
  /// (collective; the other ranks' states are unchanged).
  void
  gather_state(const Model &model, State &state) const;

  /// Makes the state whole on every rank (collective): what a crack check, a crack
  /// insertion and the count of fragments read.
  void
  replicate_state(const Model &model, State &state) const;

  /// Every rank's @p found facets on every rank (in rank order; the caller sorts) and
  /// the largest @p largest (collective).
  void
  join_facets(std::vector<CrackedFacet> &found, double &largest) const;

  /// The message of the lowest rank whose @p has is true, on every rank (collective);
  /// empty if none.
  std::string
  first_message(bool has, const std::string &message) const;

private:
  unsigned int local_ranks = 1;
  std::unique_ptr<dealii::Utilities::MPI::NoncontiguousPartitioner> exchange;
  std::vector<double> exchange_buffer;
  std::vector<MPI_Request> requests;
  /// Per interface, per point: gather_debonded() has sent it (reset by prepare()).
  std::vector<std::vector<char>> debonded_sent;

  void
  set_up_exchange(const Model &model);
};
} // namespace plydem
