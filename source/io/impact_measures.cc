#include <plydem/io/impact_measures.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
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

double
projected_delamination_area(const Model &model, const State &s)
{
  const double Lx = model.scene.length_x, Ly = model.scene.length_y;
  // The raster: an eighth of the smallest point's square (a half-cell's short side is
  // 0.7 of it), at most 4096 bins a side.
  double smallest = std::max(Lx, Ly);
  bool any = false;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    if (!mi.debonding || mi.is_crack())
      continue;
    for (std::size_t p = 0; p < s.interfaces[k].points.size(); ++p)
      if (s.interfaces[k].points[p].debonded)
      {
        smallest = std::min(smallest, std::sqrt(0.5 * mi.paired.points.weight[p]));
        any = true;
      }
  }
  if (!any)
    return 0;
  const double bin = std::max(smallest / 8, std::max(Lx, Ly) / 4096);
  const auto nx = static_cast<std::int64_t>(std::ceil(Lx / bin)),
             ny = static_cast<std::int64_t>(std::ceil(Ly / bin));
  std::vector<std::int64_t> covered;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    if (!mi.debonding || mi.is_crack())
      continue;
    // The model's pairing: reference positions and weights of the points as built.
    const InterfacePoints &ip = mi.paired.points;
    for (std::size_t p = 0; p < s.interfaces[k].points.size(); ++p)
    {
      if (!s.interfaces[k].points[p].debonded)
        continue;
      double x[3];
      point_position(model, ip, static_cast<unsigned int>(p), x);
      // The point's square; on an edge of the plan the half-cell beside it (twice as
      // long along the edge as across it), in a corner the quarter-cell: moved inside.
      const double tol = 1e-9 * std::max(Lx, Ly);
      const bool edge_x = x[0] < tol || x[0] > Lx - tol, edge_y = x[1] < tol || x[1] > Ly - tol;
      double sx = std::sqrt(ip.weight[p]), sy = sx;
      if (edge_x != edge_y)
        (edge_x ? sx : sy) *= std::sqrt(0.5), (edge_x ? sy : sx) *= std::sqrt(2.0);
      sx = std::min(sx, Lx), sy = std::min(sy, Ly);
      const double x0 = std::clamp(x[0] - 0.5 * sx, 0.0, Lx - sx),
                   y0 = std::clamp(x[1] - 0.5 * sy, 0.0, Ly - sy);
      const auto i0 = static_cast<std::int64_t>(std::lround(x0 / bin)),
                 i1 = static_cast<std::int64_t>(std::lround((x0 + sx) / bin)),
                 j0 = static_cast<std::int64_t>(std::lround(y0 / bin)),
                 j1 = static_cast<std::int64_t>(std::lround((y0 + sy) / bin));
      for (std::int64_t j = std::max<std::int64_t>(j0, 0); j < std::min(j1, ny); ++j)
        for (std::int64_t i = std::max<std::int64_t>(i0, 0); i < std::min(i1, nx); ++i)
          covered.push_back(j * nx + i);
    }
  }
  std::sort(covered.begin(), covered.end());
  const auto n = std::unique(covered.begin(), covered.end()) - covered.begin();
  return static_cast<double>(n) * bin * bin;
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
