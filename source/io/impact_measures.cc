#include <plydem/interface/interface_builder.h>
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

/// For every point of @p pi, the pieces of slave faces it stands for (see
/// projected_delamination_area()): 4 corners (x, y) each, CSR by point.
void
collect_pieces(const Model &m, const PairedInterface &pi, std::vector<std::size_t> &offsets,
               std::vector<double> &pieces)
{
  const InterfacePoints &ip = pi.points;
  const unsigned int nc = pi.corners_per_face;
  std::vector<std::vector<double>> of_point(ip.n_points);
  for (std::size_t f = 0; nc > 0 && f + 1 < pi.face_offsets.size(); ++f)
  {
    const unsigned int *corner = &pi.face_corners[f * nc];
    double centre[2] = {0, 0};
    for (unsigned int c = 0; c < nc; ++c)
      for (unsigned int d = 0; d < 2; ++d)
        centre[d] += m.X[3 * corner[c] + d] / nc;
    const double size = std::hypot(m.X[3 * corner[1]] - m.X[3 * corner[0]],
                                   m.X[3 * corner[1] + 1] - m.X[3 * corner[0] + 1]);
    for (std::size_t q = pi.face_offsets[f]; q < pi.face_offsets[f + 1]; ++q)
    {
      const unsigned int p = pi.face_points[q];
      double x[3];
      point_position(m, ip, p, x);
      for (unsigned int c = 0; c < nc; ++c)
      {
        const double *P = &m.X[3 * corner[c]];
        if (std::hypot(P[0] - x[0], P[1] - x[1]) > 1e-9 * size)
          continue;
        // The corner, the midpoint of the next edge, the centroid, the previous edge's.
        const double *N = &m.X[3 * corner[(c + 1) % nc]], *B = &m.X[3 * corner[(c + nc - 1) % nc]];
        of_point[p].insert(of_point[p].end(),
                           {P[0], P[1], 0.5 * (P[0] + N[0]), 0.5 * (P[1] + N[1]), centre[0],
                            centre[1], 0.5 * (P[0] + B[0]), 0.5 * (P[1] + B[1])});
      }
    }
  }
  offsets.assign(1, 0);
  pieces.clear();
  for (const auto &v : of_point)
  {
    pieces.insert(pieces.end(), v.begin(), v.end());
    offsets.push_back(pieces.size());
  }
}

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
  piece_offsets.assign(m.interfaces.size(), {});
  pieces.assign(m.interfaces.size(), {});
  for (unsigned int k = 0; k < m.interfaces.size(); ++k)
    if (counts(m.interfaces[k]))
    {
      marked[k].assign(m.interfaces[k].paired.points.n_points, false);
      collect_pieces(m, m.interfaces[k].paired, piece_offsets[k], pieces[k]);
    }
}

void
DelaminationMap::mark_polygon(const double *xy, const unsigned int n)
{
  // Bins whose centre lies in the convex polygon (either orientation).
  double lo[2] = {xy[0], xy[1]}, hi[2] = {xy[0], xy[1]};
  for (unsigned int c = 1; c < n; ++c)
    for (unsigned int d = 0; d < 2; ++d)
      lo[d] = std::min(lo[d], xy[2 * c + d]), hi[d] = std::max(hi[d], xy[2 * c + d]);
  const long long i0 = std::max(0LL, static_cast<long long>(std::floor(lo[0] / bin))),
                  i1 = std::min(nx, static_cast<long long>(std::ceil(hi[0] / bin))),
                  j0 = std::max(0LL, static_cast<long long>(std::floor(lo[1] / bin))),
                  j1 = std::min(ny, static_cast<long long>(std::ceil(hi[1] / bin)));
  for (long long j = j0; j < j1; ++j)
    for (long long i = i0; i < i1; ++i)
    {
      const double px = (i + 0.5) * bin, py = (j + 0.5) * bin;
      bool positive = false, negative = false;
      for (unsigned int c = 0; c < n; ++c)
      {
        const double *a = xy + 2 * c, *b = xy + 2 * ((c + 1) % n);
        const double cross = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
        positive = positive || cross > 0;
        negative = negative || cross < 0;
      }
      const auto at = static_cast<std::size_t>(j * nx + i);
      if (!(positive && negative) && !bins[at])
      {
        bins[at] = true;
        ++covered;
      }
    }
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
      // Its pieces of the faces at whose corners it sits; else its square.
      if (piece_offsets[k][p + 1] > piece_offsets[k][p])
      {
        for (std::size_t q = piece_offsets[k][p]; q < piece_offsets[k][p + 1]; q += 8)
          mark_polygon(&pieces[k][q], 4);
        continue;
      }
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
