#include <plydem/interface/crack_faces.h>
#include <plydem/interface/face_geometry.h>

#include <deal.II/base/exceptions.h>

#include <array>
#include <cmath>

namespace plydem
{
namespace
{
using Vec3 = std::array<double, 3>;

Vec3
position(const CellNodes &cells, const unsigned int node)
{
  return {{cells.X[3 * node], cells.X[3 * node + 1], cells.X[3 * node + 2]}};
}

Vec3
centroid(const CellNodes &cells, const unsigned int cell)
{
  Vec3 c{};
  const unsigned int n = cells.vertices_per_cell;
  for (unsigned int a = 0; a < n; ++a)
    for (unsigned int d = 0; d < 3; ++d)
      c[d] += cells.X[3 * cells.cell_nodes[std::size_t(cell) * n + a] + d] / n;
  return c;
}

/// The nodes of face @p f of @p cell at the unit-face corners (0,0) (1,0) (0,1) [(1,1)],
/// ordered so that the face's r x s points along @p direction: deal.II's face order
/// (lexicographic on quadrilaterals), with r and s swapped where it points the other way.
std::vector<unsigned int>
oriented_face(const CellNodes &cells, const unsigned int cell, const unsigned int f,
              const Vec3 &direction)
{
  std::vector<unsigned int> nodes;
  for (const unsigned int v : face_vertices(cells.vertices_per_cell, f))
    nodes.push_back(cells.cell_nodes[std::size_t(cell) * cells.vertices_per_cell + v]);
  const Vec3 x0 = position(cells, nodes[0]), x1 = position(cells, nodes[1]),
             x2 = position(cells, nodes[2]);
  const Vec3 r = {{x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]}};
  const Vec3 s = {{x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]}};
  const Vec3 n = {{r[1] * s[2] - r[2] * s[1], r[2] * s[0] - r[0] * s[2], r[0] * s[1] - r[1] * s[0]}};
  if (n[0] * direction[0] + n[1] * direction[1] + n[2] * direction[2] < 0)
    std::swap(nodes[1], nodes[2]);
  return nodes;
}

/// Unit-face coordinates of the corners, in the order of oriented_face().
constexpr double corner_unit[8] = {0, 0, 1, 0, 0, 1, 1, 1};

/// Tangents dx/dr, dx/ds of a face at corner @p k and its shape derivatives there.
struct CornerFrame
{
  double N[4], dr[4], ds[4];
  Vec3 ar{}, as{};
};

CornerFrame
corner_frame(const CellNodes &cells, const std::vector<unsigned int> &face, const unsigned int k)
{
  CornerFrame c;
  const unsigned int n = face.size();
  face_shape(n, corner_unit, 1, n == 3, corner_unit[2 * k], corner_unit[2 * k + 1], c.N, c.dr,
             c.ds);
  for (unsigned int b = 0; b < n; ++b)
    for (unsigned int d = 0; d < 3; ++d)
    {
      c.ar[d] += c.dr[b] * cells.X[3 * face[b] + d];
      c.as[d] += c.ds[b] * cells.X[3 * face[b] + d];
    }
  return c;
}

/// Appends the point joining corner @p k of side-a face @p a to its twin (corner @p j of
/// side-b face @p b, facet @p facet).
void
add_corner_point(const CellNodes &cells, const std::vector<unsigned int> &a,
                 const std::vector<unsigned int> &b, const unsigned int k, const unsigned int j,
                 const unsigned int facet, InterfacePoints &ip)
{
  const unsigned int n = a.size();
  const CornerFrame m = corner_frame(cells, b, j), s = corner_frame(cells, a, k);
  for (unsigned int i = 0; i < n; ++i)
  {
    ip.master_nodes.push_back(b[i]);
    ip.master_values.push_back(i == j ? 1.0 : 0.0);
    ip.master_dr.push_back(m.dr[i]);
    ip.master_ds.push_back(m.ds[i]);
    ip.slave_face_nodes.push_back(a[i]);
    ip.slave_face_dr.push_back(s.dr[i]);
    ip.slave_face_ds.push_back(s.ds[i]);
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    ip.tangent_r.push_back(m.ar[d]);
    ip.tangent_s.push_back(m.as[d]);
    ip.slave_tangent_r.push_back(s.ar[d]);
    ip.slave_tangent_s.push_back(s.as[d]);
    ip.g0.push_back(0); // twins coincide in the reference configuration
    ip.offset.push_back(0);
  }
  // Nodal quadrature of a degree-1 face: the corner's share of |a_r x a_s| times the
  // unit face (a quarter of the unit square, a sixth of the unit triangle).
  const Vec3 c = {{s.ar[1] * s.as[2] - s.ar[2] * s.as[1], s.ar[2] * s.as[0] - s.ar[0] * s.as[2],
                   s.ar[0] * s.as[1] - s.ar[1] * s.as[0]}};
  ip.weight.push_back(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) *
                      (n == 3 ? 1.0 / 6 : 0.25));
  ip.slave_nodes.push_back(a[k]);
  ip.slave_values.push_back(1);
  ip.master_face.push_back(facet);
  ip.master_unit.insert(ip.master_unit.end(), {corner_unit[2 * j], corner_unit[2 * j + 1]});
  ++ip.n_points;
}
} // namespace

unsigned int
corners_of_face(const unsigned int vertices_per_cell, const unsigned int f)
{
  return face_vertices(vertices_per_cell, f).size();
}

PairedInterface
pair_crack_faces(const unsigned int ply, const CellNodes &cells, const std::vector<FacePair> &facets)
{
  using dealii::ExcMessage;
  PairedInterface result;
  result.below = result.above = ply;
  result.slave_is_below = true;
  InterfacePoints &ip = result.points;
  ip.normal_sign = 1; // every face is oriented from side a to side b
  ip.slave_per_point = 1;
  ip.separated = true; // crack points carry the offset that starts them at their traction
  result.master_degree = 1;
  result.face_offsets.push_back(0);
  const unsigned int vtk_quad[4] = {0, 1, 3, 2};
  for (unsigned int f = 0; f < facets.size(); ++f)
  {
    const FacePair &fp = facets[f];
    const Vec3 ca = centroid(cells, fp.cell_a), cb = centroid(cells, fp.cell_b);
    const Vec3 ab = {{cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]}};
    const auto a = oriented_face(cells, fp.cell_a, fp.face_a, ab);
    const auto b = oriented_face(cells, fp.cell_b, fp.face_b, ab);
    const unsigned int n = a.size();
    AssertThrow(n == b.size() && (n == 3 || n == 4), ExcMessage("crack faces of different shapes"));
    if (f == 0)
    {
      ip.master_per_point = ip.slave_face_per_point = n;
      ip.triangle_faces = n == 3;
      result.corners_per_face = n;
      result.master_node_unit.assign(corner_unit, corner_unit + 2 * n);
    }
    AssertThrow(n == ip.master_per_point, ExcMessage("crack faces of different shapes"));
    // The face size sets the tolerance of "the same position".
    const Vec3 x0 = position(cells, a[0]), x3 = position(cells, a[n - 1]);
    const double h = std::hypot(x3[0] - x0[0], x3[1] - x0[1], x3[2] - x0[2]);
    for (unsigned int k = 0; k < n; ++k)
    {
      const Vec3 xa = position(cells, a[k]);
      unsigned int twin = n;
      for (unsigned int j = 0; j < n; ++j)
      {
        const Vec3 xb = position(cells, b[j]);
        if (std::hypot(xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]) <= 1e-9 * h)
          twin = j;
      }
      AssertThrow(twin < n, ExcMessage("a corner of a crack face has no twin on the other side"));
      add_corner_point(cells, a, b, k, twin, f, ip);
      result.face_points.push_back(ip.n_points - 1);
    }
    result.face_offsets.push_back(result.face_points.size());
    for (unsigned int k = 0; k < n; ++k)
      result.face_corners.push_back(a[n == 4 ? vtk_quad[k] : k]);
    result.master_face_cells.push_back(fp.cell_b);
    for (unsigned int j = 0; j < n; ++j)
    {
      result.master_face_nodes.push_back(b[j]);
      result.master_faces_of_node[b[j]].push_back(f);
    }
  }
  compact_slave_faces(ip);
  share_rows(ip, row_tolerance);
  return result;
}
} // namespace plydem
