#include <plydem/io/impact_measures.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace plydem
{
namespace
{
/// Reference position of point @p p of a pairing (its slave side).
void
point_position(const Model &model, const InterfacePoints &ip, const unsigned int p, double *x)
{
  x[0] = x[1] = x[2] = 0;
  for (unsigned int a = 0; a < ip.slave_per_point; ++a)
  {
    const unsigned int n = ip.slave_nodes[p * ip.slave_per_point + a];
    const double N = ip.slave_values[p * ip.slave_per_point + a];
    for (unsigned int d = 0; d < 3; ++d)
      x[d] += N * model.X[3 * n + d];
  }
}
} // namespace

namespace
{
/// The point's square; on an edge of the plan the half-cell beside it (twice as long
/// along the edge as across it), in a corner the quarter-cell: its x and y sides.
std::pair<double, double>
square_sides(const double *x, const double weight, const double Lx, const double Ly)
{
  const double tol = 1e-9 * std::max(Lx, Ly);
  const bool edge_x = x[0] < tol || x[0] > Lx - tol, edge_y = x[1] < tol || x[1] > Ly - tol;
  double sx = std::sqrt(weight), sy = sx;
  if (edge_x != edge_y)
    (edge_x ? sx : sy) *= std::sqrt(0.5), (edge_x ? sy : sx) *= std::sqrt(2.0);
  return {std::min(sx, Lx), std::min(sy, Ly)};
}

bool
counts(const ModelInterface &mi)
{
  return mi.debonding && !mi.is_crack();
}
} // namespace

void
DelaminationMap::reset(const Model &m, const State &s)
{
  model = &m;
  rebuilds = s.n_rebuilds;
  const double Lx = m.scene.length_x, Ly = m.scene.length_y;
  // The raster: an eighth of the smallest point's shorter side (a half-cell's is 0.7 of
  // its square's), at most about 1.6e7 bins (2 MB).
  double smallest = std::max(Lx, Ly);
  for (const ModelInterface &mi : m.interfaces)
    if (counts(mi))
      for (const double w : mi.paired.points.weight)
        smallest = std::min(smallest, std::sqrt(0.5 * w));
  bin = std::max(smallest / 8, std::sqrt(Lx * Ly / 1.6e7));
  nx = static_cast<long long>(std::ceil(Lx / bin));
  ny = static_cast<long long>(std::ceil(Ly / bin));
  bins.assign(static_cast<std::size_t>(nx * ny), false);
  covered = 0;
  marked.assign(m.interfaces.size(), {});
  for (unsigned int k = 0; k < m.interfaces.size(); ++k)
    if (counts(m.interfaces[k]))
      marked[k].assign(m.interfaces[k].paired.points.n_points, false);
}

double
DelaminationMap::area(const Model &m, const State &s)
{
  if (model != &m || rebuilds != s.n_rebuilds || marked.size() != m.interfaces.size())
    reset(m, s);
  const double Lx = m.scene.length_x, Ly = m.scene.length_y;
  for (unsigned int k = 0; k < m.interfaces.size(); ++k)
  {
    if (!counts(m.interfaces[k]))
      continue;
    // The model's pairing: reference positions and weights of the points as built.
    const InterfacePoints &ip = m.interfaces[k].paired.points;
    const auto &points = s.interfaces[k].points;
    for (std::size_t p = 0; p < points.size() && p < marked[k].size(); ++p)
    {
      if (!points[p].debonded || marked[k][p])
        continue;
      marked[k][p] = true;
      double x[3];
      point_position(m, ip, static_cast<unsigned int>(p), x);
      const auto [sx, sy] = square_sides(x, ip.weight[p], Lx, Ly);
      const double x0 = std::clamp(x[0] - 0.5 * sx, 0.0, Lx - sx),
                   y0 = std::clamp(x[1] - 0.5 * sy, 0.0, Ly - sy);
      const long long i0 = std::max(0LL, std::llround(x0 / bin)),
                      i1 = std::min(nx, std::llround((x0 + sx) / bin)),
                      j0 = std::max(0LL, std::llround(y0 / bin)),
                      j1 = std::min(ny, std::llround((y0 + sy) / bin));
      for (long long j = j0; j < j1; ++j)
        for (long long i = i0; i < i1; ++i)
        {
          const auto at = static_cast<std::size_t>(j * nx + i);
          if (!bins[at])
          {
            bins[at] = true;
            ++covered;
          }
        }
    }
  }
  return static_cast<double>(covered) * bin * bin;
}

double
projected_delamination_area(const Model &model, const State &state)
{
  DelaminationMap map;
  return map.area(model, state);
}

double
indentation(const Model &model, const State &s)
{
  if (!model.impactor)
    return 0;
  const ImpactorContact &c = *model.impactor;
  // u at the energies' time, as the probes report it.
  const double back = s.n_steps > 0 ? s.dt_previous : 0.0;
  const auto uz = [&](const unsigned int n) { return s.u[3 * n + 2] - back * s.v[3 * n + 2]; };
  return uz(c.bottom_node) - uz(c.top_node);
}
} // namespace plydem
