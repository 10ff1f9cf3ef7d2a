#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>
#include <plydem/solver/partition.h>
#include <plydem/solver/state.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace plydem
{
std::vector<WorkRange>
serial_work(const Model &model)
{
  std::vector<WorkRange> work;
  for (const auto &p : model.plies)
  {
    work.push_back({false, p->index, 0, p->block.n_cells, true});
    for (unsigned int k = 0; k < model.interfaces.size(); ++k)
      if (model.interfaces[k].paired.above == p->index && !model.interfaces[k].pure_tie)
        work.push_back({true, k, 0, model.interfaces[k].paired.points.n_points, true});
  }
  return work;
}

namespace
{
/// A cell as the bisection sees it: its centre in the plane and its cost.
struct PlaneCell
{
  double x, y, weight;
  unsigned int ply, cell;
};

/// Assigns ranks [first, first + n) to cells [b, e) of @p cells by recursive bisection
/// along the longer side; cells with the same coordinate along the cut go to one side
/// (a column through the plies stays whole).
void
bisect(std::vector<PlaneCell> &cells,
       const std::size_t b,
       const std::size_t e,
       const unsigned int first,
       const unsigned int n,
       Ownership &own)
{
  if (n == 1 || e - b <= 1)
  {
    for (std::size_t i = b; i < e; ++i)
      own.cell_rank[cells[i].ply][cells[i].cell] = first;
    return;
  }
  double lo[2] = {cells[b].x, cells[b].y}, hi[2] = {lo[0], lo[1]}, total = 0;
  for (std::size_t i = b; i < e; ++i)
  {
    lo[0] = std::min(lo[0], cells[i].x), hi[0] = std::max(hi[0], cells[i].x);
    lo[1] = std::min(lo[1], cells[i].y), hi[1] = std::max(hi[1], cells[i].y);
    total += cells[i].weight;
  }
  const bool along_x = hi[0] - lo[0] >= hi[1] - lo[1];
  const auto key = [along_x](const PlaneCell &c)
  {
    return along_x ? std::make_tuple(c.x, c.y, c.ply, c.cell)
                   : std::make_tuple(c.y, c.x, c.ply, c.cell);
  };
  std::sort(cells.begin() + b, cells.begin() + e,
            [&](const PlaneCell &p, const PlaneCell &q) { return key(p) < key(q); });
  const auto coordinate = [along_x](const PlaneCell &c) { return along_x ? c.x : c.y; };
  const unsigned int n_left = n / 2;
  const double target = total * n_left / n;
  // The cut closest to the target weight between two different coordinates.
  std::size_t best = b;
  double used = 0, best_miss = total + 1;
  for (std::size_t i = b; i < e; ++i)
  {
    if (i > b && coordinate(cells[i]) != coordinate(cells[i - 1]) &&
        std::abs(used - target) < best_miss)
    {
      best_miss = std::abs(used - target);
      best = i;
    }
    used += cells[i].weight;
  }
  if (best == b) // one coordinate only: split the other way
  {
    for (std::size_t i = b; i < e; ++i)
      own.cell_rank[cells[i].ply][cells[i].cell] =
          first + static_cast<unsigned int>((i - b) * n / (e - b));
    return;
  }
  bisect(cells, b, best, first, n_left, own);
  bisect(cells, best, e, first + n_left, n - n_left, own);
}

/// Calls @p f for every node interface point @p p reads or loads.
template <typename F>
void
for_point_nodes(const InterfacePoints &ip, const unsigned int p, const F &f)
{
  for (unsigned int a = 0; a < ip.slave_per_point; ++a)
    f(ip.slave_nodes[std::size_t(p) * ip.slave_per_point + a]);
  for (unsigned int b = 0; b < ip.master_per_point; ++b)
    f(ip.master_nodes[std::size_t(p) * ip.master_per_point + b]);
  for (unsigned int c = 0; c < ip.slave_face_per_point; ++c)
    f(ip.slave_face_nodes[std::size_t(p) * ip.slave_face_per_point + c]);
}

/// Marks the nodes of the faces a re-pairing of point @p p searches (its partner face
/// and those that share a node with it: interface_builder.cc, find_foot), so that every
/// rank evaluating the point can re-pair it from the displacements it holds.
void
mark_search_faces(const PairedInterface &pairing,
                  const InterfacePoints &ip,
                  const unsigned int p,
                  std::vector<char> &needed)
{
  const unsigned int nm = ip.master_per_point;
  const unsigned int face = ip.master_face[p];
  for (unsigned int b = 0; b < nm; ++b)
  {
    const auto it =
        pairing.master_faces_of_node.find(pairing.master_face_nodes[std::size_t(face) * nm + b]);
    if (it == pairing.master_faces_of_node.end())
      continue;
    for (const unsigned int f : it->second)
      for (unsigned int c = 0; c < nm; ++c)
        needed[pairing.master_face_nodes[std::size_t(f) * nm + c]] = 1;
  }
}

/// Appends [i, i + 1) of kind (interface, index, owned) to @p ranges, merging runs.
void
append(std::vector<WorkRange> &ranges,
       const bool interface,
       const unsigned int index,
       const unsigned int i,
       const bool owned)
{
  if (!ranges.empty())
  {
    WorkRange &last = ranges.back();
    if (last.interface == interface && last.index == index && last.owned == owned && last.end == i)
    {
      ++last.end;
      return;
    }
  }
  ranges.push_back({interface, index, i, i + 1, owned});
}
} // namespace

Ownership
partition_model(const Model &model, const unsigned int n_ranks)
{
  Ownership own;
  own.n_ranks = std::max(1u, n_ranks);
  std::vector<PlaneCell> cells;
  own.cell_rank.resize(model.plies.size());
  for (const auto &p : model.plies)
  {
    const ElementBlock &blk = p->block;
    own.cell_rank[p->index].assign(blk.n_cells, 0);
    for (unsigned int c = 0; c < blk.n_cells; ++c)
    {
      double x = 0, y = 0;
      for (unsigned int a = 0; a < blk.nodes_per_cell; ++a)
      {
        const unsigned int n = blk.cell_nodes[std::size_t(c) * blk.nodes_per_cell + a];
        x += model.X[3 * std::size_t(n)];
        y += model.X[3 * std::size_t(n) + 1];
      }
      cells.push_back({x / blk.nodes_per_cell, y / blk.nodes_per_cell,
                       double(blk.nodes_per_cell) * blk.n_qp, p->index, c});
    }
  }
  bisect(cells, 0, cells.size(), 0, own.n_ranks, own);
  // A node belongs to the first cell, in model order, that holds it.
  const unsigned int none = static_cast<unsigned int>(-1);
  own.node_rank.assign(model.n_nodes, none);
  for (const auto &p : model.plies)
  {
    const ElementBlock &blk = p->block;
    for (unsigned int c = 0; c < blk.n_cells; ++c)
      for (unsigned int a = 0; a < blk.nodes_per_cell; ++a)
      {
        unsigned int &r = own.node_rank[blk.cell_nodes[std::size_t(c) * blk.nodes_per_cell + a]];
        if (r == none)
          r = own.cell_rank[p->index][c];
      }
  }
  std::replace(own.node_rank.begin(), own.node_rank.end(), none, 0u);
  // A tied slave node belongs to the rank of its master nodes, which integrates the
  // tie (solver/ties.h); its point with it.
  for (const ModelInterface &mi : model.interfaces)
  {
    const InterfacePoints &ip = mi.paired.points;
    for (unsigned int p = 0; p < mi.tie_eligible.size(); ++p)
      if (mi.tie_eligible[p])
        for (unsigned int b = 0; b < ip.master_per_point; ++b)
          if (std::abs(ip.master_values[std::size_t(p) * ip.master_per_point + b]) > tie_weight_floor)
          {
            own.node_rank[ip.slave_nodes[p]] =
                own.node_rank[ip.master_nodes[std::size_t(p) * ip.master_per_point + b]];
            break;
          }
  }
  own.point_rank.resize(model.interfaces.size());
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const InterfacePoints &ip = model.interfaces[k].paired.points;
    own.point_rank[k].resize(ip.n_points);
    for (unsigned int p = 0; p < ip.n_points; ++p)
      own.point_rank[k][p] = own.node_rank[ip.slave_nodes[std::size_t(p) * ip.slave_per_point]];
  }
  return own;
}

unsigned int
face_rank(const Model &model, const Ownership &own, const unsigned int k, const std::size_t face)
{
  const PairedInterface &pi = model.interfaces[k].paired;
  if (pi.face_offsets[face] < pi.face_offsets[face + 1])
    return own.point_rank[k][pi.face_points[pi.face_offsets[face]]];
  return own.node_rank[pi.face_corners[face * pi.corners_per_face]];
}

namespace
{
/// The points of interface @p k on the faces @p rank writes in a frame (their other
/// points may belong to other ranks: a nodal point to its node's); the corners of such
/// faces without points are marked in @p needed.
std::vector<char>
points_of_written_faces(const Model &model, const Ownership &own, const unsigned int k,
                        const unsigned int rank, std::vector<char> &needed)
{
  const PairedInterface &pi = model.interfaces[k].paired;
  std::vector<char> written(pi.points.n_points, 0);
  const unsigned int nc = pi.corners_per_face;
  for (std::size_t f = 0; nc > 0 && f < pi.face_corners.size() / nc; ++f)
  {
    if (face_rank(model, own, k, f) != rank)
      continue;
    for (unsigned int q = pi.face_offsets[f]; q < pi.face_offsets[f + 1]; ++q)
      written[pi.face_points[q]] = 1;
    if (pi.face_offsets[f] == pi.face_offsets[f + 1])
      for (unsigned int c = 0; c < nc; ++c)
        needed[pi.face_corners[f * nc + c]] = 1;
  }
  return written;
}
} // namespace

RankWork
rank_work(const Model &model, const State &state, const Ownership &own, const unsigned int rank)
{
  RankWork w;
  w.rank = rank;
  std::vector<char> needed(model.n_nodes, 0);
  const auto mine = [&](const unsigned int n) { return own.node_rank[n] == rank; };
  for (const WorkRange &r : serial_work(model))
    if (!r.interface)
    {
      const ElementBlock &blk = model.plies[r.index]->block;
      for (unsigned int c = 0; c < blk.n_cells; ++c)
      {
        const unsigned int *nodes = &blk.cell_nodes[std::size_t(c) * blk.nodes_per_cell];
        const bool owned = own.cell_rank[r.index][c] == rank;
        if (!owned && std::none_of(nodes, nodes + blk.nodes_per_cell, mine))
          continue;
        append(w.ranges, false, r.index, c, owned);
        ++(owned ? w.owned_cells : w.halo_cells);
        for (unsigned int a = 0; a < blk.nodes_per_cell; ++a)
          needed[nodes[a]] = 1;
      }
    }
    else
    {
      const InterfacePoints &ip = interface_points(model, state, r.index);
      const std::vector<char> written = points_of_written_faces(model, own, r.index, rank, needed);
      for (unsigned int p = 0; p < ip.n_points; ++p)
      {
        const bool owned = own.point_rank[r.index][p] == rank;
        bool touches = owned || written[p];
        for_point_nodes(ip, p, [&](const unsigned int n) { touches = touches || mine(n); });
        if (!touches)
          continue;
        append(w.ranges, true, r.index, p, owned);
        ++(owned ? w.owned_points : w.halo_points);
        for_point_nodes(ip, p, [&](const unsigned int n) { needed[n] = 1; });
        if (model.interfaces[r.index].debonding)
          mark_search_faces(model.interfaces[r.index].paired, ip, p, needed);
      }
    }
  if (model.impactor)
  {
    needed[model.impactor->top_node] = needed[model.impactor->bottom_node] = 1;
    for (const unsigned int n : model.impactor->nodes)
      w.impactor_skip.push_back(!mine(n));
  }
  for (unsigned int n = 0; n < model.n_nodes; ++n)
  {
    if (!mine(n))
    {
      if (needed[n])
        w.ghost_nodes.push_back(n);
      continue;
    }
    ++w.owned_nodes;
    if (!w.owned_dofs.empty() && w.owned_dofs.back().second == 3 * std::size_t(n))
      w.owned_dofs.back().second += 3;
    else
      w.owned_dofs.emplace_back(3 * std::size_t(n), 3 * std::size_t(n) + 3);
  }
  for (unsigned int k = 0; k < model.constraints.size(); ++k)
    if (mine(model.constraints[k].dof / 3))
      w.owned_constraints.push_back(k);
  w.owned_load_entries.resize(model.loads.size());
  for (unsigned int l = 0; l < model.loads.size(); ++l)
    for (unsigned int i = 0; i < model.loads[l].dofs.size(); ++i)
      if (mine(model.loads[l].dofs[i] / 3))
        w.owned_load_entries[l].push_back(i);
  return w;
}
} // namespace plydem
