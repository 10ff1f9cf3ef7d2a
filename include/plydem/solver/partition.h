#pragma once
/**
 * @file
 * How a run's work is split among MPI ranks (doc/theory.md §14). One in-plane
 * partition serves every ply: recursive coordinate bisection of the cells' centres in
 * x and y, weighted by their cost, so that a column of cells through the laminate,
 * and with it most interface pairs, lies on one rank. Every rank holds the whole model
 * (as deal.II's parallel::shared triangulations do); a rank owns the nodes whose first
 * cell (in model order) is its own, integrates only them, and evaluates every cell and
 * interface point that touches one of them: its own and a halo of its neighbours'.
 * Each owned node's force is then summed from the same contributions in the same
 * order as in a one-rank run, so the motion does not depend on the rank count (bit
 * for bit); only the sums of energies and reactions over ranks are rounded in another
 * order. Pure functions of the model: no MPI here (solver/distribution.h exchanges).
 */
#include <cstddef>
#include <utility>
#include <vector>

namespace plydem
{
class Model;
struct State;

/// Cells [begin, end) of ply @p index, or points of interface @p index.
struct WorkRange
{
  bool interface = false;
  unsigned int index = 0, begin = 0, end = 0;
  /// The rank owns these cells or points: their energies and dissipation count in its
  /// sums (a halo range is evaluated only for the forces on owned nodes).
  bool owned = true;
};

/// The work of a one-rank run, in the order the step evaluates it: ply 1, ply 2,
/// interface 1/2, ply 3, interface 2/3, ... (an interface follows the two plies it joins
/// while their displacements are in cache; a crack tie follows its ply).
std::vector<WorkRange>
serial_work(const Model &model);

/// Which rank owns each cell, node and interface point (the same on every rank).
struct Ownership
{
  unsigned int n_ranks = 1;
  std::vector<std::vector<unsigned int>> cell_rank;  ///< [ply][cell]
  std::vector<unsigned int> node_rank;               ///< [node]
  std::vector<std::vector<unsigned int>> point_rank; ///< [interface][point]: its first slave node's
};

/// The in-plane partition of @p model into @p n_ranks parts. Ownership is static: an
/// interface point keeps its slave nodes when it is re-paired.
Ownership
partition_model(const Model &model, unsigned int n_ranks);

/// The rank that writes face @p face of interface @p k in a frame (io/output.h): the
/// owner of the face's first point, or of its first corner where it has none. Its
/// work evaluates every point of the face (solver/partition.cc, rank_work).
unsigned int
face_rank(const Model &model, const Ownership &ownership, unsigned int k, std::size_t face);

/// What one rank evaluates, integrates and exchanges.
struct RankWork
{
  unsigned int rank = 0;
  /// Owned and halo ranges in the order of serial_work().
  std::vector<WorkRange> ranges;
  /// Owned degrees of freedom as ranges [first, second) of 3 node + component.
  std::vector<std::pair<std::size_t, std::size_t>> owned_dofs;
  /// Constraints (indices into Model::constraints) on owned degrees of freedom.
  std::vector<unsigned int> owned_constraints;
  /// Per load, the positions (into NodalLoad::dofs) of its owned degrees of freedom.
  std::vector<std::vector<unsigned int>> owned_load_entries;
  /// Nodes the rank reads but does not own (sorted): their owners send them every step.
  std::vector<unsigned int> ghost_nodes;
  /// Per candidate node of the impactor (ImpactorContact::nodes): 1 where another rank
  /// owns it (empty without an impactor).
  std::vector<unsigned char> impactor_skip;
  unsigned long owned_nodes = 0, owned_cells = 0, halo_cells = 0;
  unsigned long owned_points = 0, halo_points = 0;
};

/// The work of @p rank under @p ownership, for the pairings of @p state.
RankWork
rank_work(const Model &model, const State &state, const Ownership &ownership, unsigned int rank);
} // namespace plydem
