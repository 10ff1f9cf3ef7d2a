#include <plydem/fracture/crack_insertion.h>
#include <plydem/solver/distribution.h>
#include <plydem/solver/model.h>
#include <plydem/solver/state.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi_noncontiguous_partitioner.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <thread>

namespace plydem
{
bool
launched_by_mpi()
{
  // Open MPI, MPICH/Hydra and Slurm's PMI/PMIx set these in every process they start.
  for (const char *name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(name) != nullptr)
      return true;
  return false;
}

std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize>
initialise_mpi(int &argc, char **&argv)
{
  if (!launched_by_mpi())
    return nullptr;
  // deal.II's own task threads as in a process without MPI (not shared out among the
  // ranks): some of its setup computations (the cells' lumped masses, through
  // FEValues) round with the number of tasks, and a run must not change with the rank
  // count. plydem's step does not use them (`--threads` sets its own).
  return std::make_unique<dealii::Utilities::MPI::MPI_InitFinalize>(
      argc, argv, std::max(1u, std::thread::hardware_concurrency()));
}

namespace
{
/// Calls @p f(pointer, bytes) on the displacement and velocity of every node that rank
/// @p r owns.
template <typename F>
void
visit_owned_nodes(const Ownership &own, const unsigned int r, std::vector<double> &u,
                  std::vector<double> &v, const F &f)
{
  for (std::size_t n = 0; n < own.node_rank.size(); ++n)
    if (own.node_rank[n] == r)
    {
      f(&u[3 * n], 3 * sizeof(double));
      f(&v[3 * n], 3 * sizeof(double));
    }
}

/**
 * Calls @p f(pointer, bytes) on every entry of @p s that rank @p r owns, in a fixed
 * order: displacement and velocity of its nodes, the plastic state of its cells, the
 * history and pairing of its interface points, the last reaction of its constraints.
 */
template <typename F>
void
visit_owned(const Model &model, State &s, const Ownership &own, const unsigned int r, const F &f)
{
  visit_owned_nodes(own, r, s.u, s.v, f);
  for (unsigned int p = 0; p < model.plies.size(); ++p)
  {
    PlasticState *ps = s.plastic_of(p);
    if (ps == nullptr)
      continue;
    const std::size_t nq = model.plies[p]->block.n_qp;
    for (unsigned int c = 0; c < own.cell_rank[p].size(); ++c)
      if (own.cell_rank[p][c] == r)
      {
        f(&ps->plastic_strain[6 * nq * c], 6 * nq * sizeof(double));
        f(&ps->kappa[nq * c], nq * sizeof(double));
        f(&ps->yielded[c], 1);
      }
  }
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding)
    {
      InterfaceState &is = s.interfaces[k];
      for (unsigned int p = 0; p < is.points.size(); ++p)
        if (own.point_rank[k][p] == r)
        {
          f(&is.points[p], sizeof(CohesiveState));
          for_each_point_row(is.pairing, p, f);
          // The kernel's row follows the pairing a rank received.
          if constexpr (F::writes)
            share_row(is.pairing, p);
        }
    }
  for (unsigned int k = 0; k < model.constraints.size(); ++k)
    if (own.node_rank[model.constraints[k].dof / 3] == r)
      f(&s.reaction_previous[k], sizeof(double));
}

/// Appends what @p f is given to a byte buffer.
struct Packer
{
  static constexpr bool writes = false; ///< reads what it is given
  std::vector<char> &buffer;
  void
  operator()(const void *data, const std::size_t bytes) const
  {
    const char *c = static_cast<const char *>(data);
    buffer.insert(buffer.end(), c, c + bytes);
  }
};

/// Copies from a byte buffer into what @p f is given.
struct Unpacker
{
  static constexpr bool writes = true; ///< writes what it is given
  const char *&cursor;
  void
  operator()(void *data, const std::size_t bytes) const
  {
    std::memcpy(data, cursor, bytes);
    cursor += bytes;
  }
};

/// Where each rank's bytes lie in a gathered buffer.
struct Parts
{
  std::vector<char> bytes;
  std::vector<std::size_t> begin, size; ///< per rank
};

/// Every rank's buffer on rank 0 (@p all_ranks false) or on all ranks. Sent in units of
/// 64 bytes (the buffers padded), so that the counts MPI takes as int reach 128 GB.
Parts
gather_bytes(std::vector<char> mine, MPI_Comm comm, const bool all_ranks)
{
  constexpr std::size_t unit = 64;
  const unsigned int n = dealii::Utilities::MPI::n_mpi_processes(comm);
  const unsigned long long size = mine.size();
  mine.resize((mine.size() + unit - 1) / unit * unit);
  AssertThrow(mine.size() / unit < static_cast<std::size_t>(std::numeric_limits<int>::max()),
              dealii::ExcMessage("a rank's part of the state exceeds 128 GB"));
  const int units = static_cast<int>(mine.size() / unit);
  std::vector<unsigned long long> sizes(n);
  if (all_ranks)
    MPI_Allgather(&size, 1, MPI_UNSIGNED_LONG_LONG, sizes.data(), 1, MPI_UNSIGNED_LONG_LONG, comm);
  else
    MPI_Gather(&size, 1, MPI_UNSIGNED_LONG_LONG, sizes.data(), 1, MPI_UNSIGNED_LONG_LONG, 0, comm);
  Parts parts;
  std::vector<int> counts(n), displacements(n);
  std::size_t total = 0;
  for (unsigned int r = 0; r < n; ++r)
  {
    const std::size_t u = (sizes[r] + unit - 1) / unit;
    AssertThrow(total + u < static_cast<std::size_t>(std::numeric_limits<int>::max()),
                dealii::ExcMessage("the gathered state exceeds 128 GB"));
    counts[r] = static_cast<int>(u);
    displacements[r] = static_cast<int>(total);
    parts.begin.push_back(total * unit);
    parts.size.push_back(sizes[r]);
    total += u;
  }
  MPI_Datatype block;
  MPI_Type_contiguous(static_cast<int>(unit), MPI_BYTE, &block);
  MPI_Type_commit(&block);
  parts.bytes.resize(total * unit);
  if (all_ranks)
    MPI_Allgatherv(mine.data(), units, block, parts.bytes.data(), counts.data(),
                   displacements.data(), block, comm);
  else
    MPI_Gatherv(mine.data(), units, block, parts.bytes.data(), counts.data(), displacements.data(),
                block, 0, comm);
  MPI_Type_free(&block);
  return parts;
}
} // namespace

Distribution::Distribution(const MPI_Comm c)
    : communicator(c), rank(dealii::Utilities::MPI::this_mpi_process(c)),
      n_ranks(dealii::Utilities::MPI::n_mpi_processes(c))
{
  MPI_Comm node;
  MPI_Comm_split_type(c, MPI_COMM_TYPE_SHARED, static_cast<int>(rank), MPI_INFO_NULL, &node);
  local_ranks = dealii::Utilities::MPI::n_mpi_processes(node);
  MPI_Comm_free(&node);
}

Distribution::~Distribution() = default;

void
Distribution::prepare(const Model &model, State &state)
{
  MPI_Bcast(&state.dt, 1, MPI_DOUBLE, 0, communicator);
  ownership = partition_model(model, n_ranks);
  debonded_sent.clear();
  work = rank_work(model, state, ownership, rank);
  set_up_exchange(model);
}

void
Distribution::set_up_exchange(const Model &model)
{
  using Index = dealii::types::global_dof_index;
  const Index invalid = dealii::numbers::invalid_dof_index;
  const std::size_t nd = 3 * std::size_t(model.n_nodes);
  // Indexed by degree of freedom, padded where this rank neither owns nor reads: the
  // partitioner then reads and writes the state's own vectors.
  std::vector<Index> owned(nd, invalid), ghosts(nd, invalid);
  for (const auto &[b, e] : work.owned_dofs)
    for (std::size_t i = b; i < e; ++i)
      owned[i] = i;
  for (const unsigned int n : work.ghost_nodes)
    for (unsigned int d = 0; d < 3; ++d)
      ghosts[3 * std::size_t(n) + d] = 3 * std::size_t(n) + d;
  exchange = std::make_unique<dealii::Utilities::MPI::NoncontiguousPartitioner>(owned, ghosts,
                                                                                communicator);
  exchange_buffer.resize(exchange->temporary_storage_size());
  const auto [sends, receives] = exchange->n_targets();
  requests.resize(sends + receives); // the partitioner's start() does not size them
}

void
Distribution::exchange_ghosts(State &state)
{
  for (std::vector<double> *x : {&state.u, &state.v})
  {
    const dealii::ArrayView<const double> from(x->data(), x->size());
    const dealii::ArrayView<double> to(x->data(), x->size());
    const dealii::ArrayView<double> buffer(exchange_buffer.data(), exchange_buffer.size());
    exchange->export_to_ghosted_array_start<double>(0, from, buffer, requests);
    exchange->export_to_ghosted_array_finish<double>(buffer, to, requests);
  }
}

namespace
{
/// @p values reduced with @p op over the ranks of @p comm, in place.
void
reduce_in_place(std::vector<double> &values, const MPI_Op op, const MPI_Comm comm)
{
  if (!values.empty())
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, op, comm);
}
} // namespace

void
Distribution::sum(std::vector<double> &values) const
{
  reduce_in_place(values, MPI_SUM, communicator);
}

double
Distribution::max(const double value) const
{
  return dealii::Utilities::MPI::max(value, communicator);
}

void
Distribution::max(std::vector<double> &values) const
{
  reduce_in_place(values, MPI_MAX, communicator);
}

void
Distribution::gather_debonded(const Model &model, State &state)
{
  debonded_sent.resize(model.interfaces.size());
  std::vector<char> mine;
  const Packer pack{mine};
  for (unsigned int k = 0; k < model.interfaces.size() && !root(); ++k)
  {
    const auto &points = state.interfaces[k].points;
    debonded_sent[k].resize(points.size(), 0);
    for (unsigned int p = 0; p < points.size(); ++p)
      if (points[p].debonded && !debonded_sent[k][p] && ownership.point_rank[k][p] == rank)
      {
        debonded_sent[k][p] = 1;
        pack(&k, sizeof k);
        pack(&p, sizeof p);
      }
  }
  const Parts all = gather_bytes(std::move(mine), communicator, false);
  for (unsigned int r = 1; r < n_ranks && root(); ++r)
  {
    const char *cursor = all.bytes.data() + all.begin[r];
    const char *const end = cursor + all.size[r];
    const Unpacker unpack{cursor};
    while (cursor < end)
    {
      unsigned int k = 0, p = 0;
      unpack(&k, sizeof k);
      unpack(&p, sizeof p);
      state.interfaces[k].points[p].debonded = true;
    }
  }
}

unsigned long
Distribution::share_repaired(const Model &model,
                             State &state,
                             const std::vector<std::pair<unsigned int, unsigned int>> &repaired)
{
  std::vector<char> mine;
  const Packer pack{mine};
  for (const auto &[k, p] : repaired)
  {
    pack(&k, sizeof k);
    pack(&p, sizeof p);
    pack(&state.interfaces[k].points[p], sizeof(CohesiveState));
    for_each_point_row(state.interfaces[k].pairing, p, pack);
  }
  const Parts all = gather_bytes(std::move(mine), communicator, true);
  unsigned long count = 0;
  for (unsigned int r = 0; r < n_ranks; ++r)
  {
    const char *cursor = all.bytes.data() + all.begin[r];
    const char *const end = cursor + all.size[r];
    const Unpacker unpack{cursor};
    while (cursor < end)
    {
      unsigned int k = 0, p = 0;
      unpack(&k, sizeof k);
      unpack(&p, sizeof p);
      InterfaceState &is = state.interfaces[k];
      unpack(&is.points[p], sizeof(CohesiveState));
      for_each_point_row(is.pairing, p, unpack);
      share_row(is.pairing, p);
      is.pairing.separated = true;
      ++count;
    }
  }
  if (count > 0)
  {
    // The new pairings' work; the ghost exchange again only where some rank's ghosts
    // changed (its set-up is collective, and most re-pairings stay among the nodes a
    // rank reads already). New ghosts get their values at once: what is evaluated
    // before the step's exchange (release_open_offsets) reads them.
    const std::vector<unsigned int> ghosts_before = std::move(work.ghost_nodes);
    work = rank_work(model, state, ownership, rank);
    if (max(work.ghost_nodes != ghosts_before ? 1.0 : 0.0) > 0)
    {
      set_up_exchange(model);
      exchange_ghosts(state);
    }
  }
  return count;
}

void
Distribution::gather_state(const Model &model, State &state) const
{
  std::vector<char> mine;
  if (!root())
    visit_owned(model, state, ownership, rank, Packer{mine});
  const Parts all = gather_bytes(std::move(mine), communicator, false);
  if (!root())
    return;
  for (unsigned int r = 1; r < n_ranks; ++r)
  {
    const char *cursor = all.bytes.data() + all.begin[r];
    visit_owned(model, state, ownership, r, Unpacker{cursor});
  }
}

void
Distribution::replicate_state(const Model &model, State &state) const
{
  std::vector<char> mine;
  visit_owned(model, state, ownership, rank, Packer{mine});
  const Parts all = gather_bytes(std::move(mine), communicator, true);
  for (unsigned int r = 0; r < n_ranks; ++r)
    if (r != rank)
    {
      const char *cursor = all.bytes.data() + all.begin[r];
      visit_owned(model, state, ownership, r, Unpacker{cursor});
    }
}

void
Distribution::join_facets(std::vector<CrackedFacet> &found, double &largest) const
{
  std::vector<char> mine;
  Packer{mine}(found.data(), found.size() * sizeof(CrackedFacet));
  const Parts all = gather_bytes(std::move(mine), communicator, true);
  found.clear();
  for (unsigned int r = 0; r < n_ranks; ++r)
  {
    const std::size_t n = all.size[r] / sizeof(CrackedFacet);
    const std::size_t first = found.size();
    found.resize(first + n);
    std::memcpy(found.data() + first, all.bytes.data() + all.begin[r], n * sizeof(CrackedFacet));
  }
  largest = max(largest);
}

std::string
Distribution::first_message(const bool has, const std::string &message) const
{
  const unsigned int first = dealii::Utilities::MPI::min(has ? rank : n_ranks, communicator);
  if (first == n_ranks)
    return "";
  std::vector<char> text(message.begin(), message.end());
  int length = static_cast<int>(text.size());
  MPI_Bcast(&length, 1, MPI_INT, static_cast<int>(first), communicator);
  text.resize(length);
  MPI_Bcast(text.data(), length, MPI_CHAR, static_cast<int>(first), communicator);
  return std::string(text.begin(), text.end());
}
} // namespace plydem
