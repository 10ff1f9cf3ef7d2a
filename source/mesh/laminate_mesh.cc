#include <plydem/mesh/laminate_mesh.h>
#include <plydem/mesh/plane_mesh.h>

#include <deal.II/grid/tria.h>

#include <cmath>
#include <limits>
#include <random>

namespace plydem
{
std::vector<double>
graded_coordinates(const double length,
                   const unsigned int n,
                   const double x0_in,
                   const double p,
                   const bool graded)
{
  std::vector<double> x(n + 1);
  if (!graded || p == 1)
  {
    for (unsigned int i = 0; i <= n; ++i)
      x[i] = length * i / n;
    return x;
  }
  const double x0 = std::min(std::max(x0_in, 0.0), length);
  unsigned int n_left = static_cast<unsigned int>(std::lround(n * x0 / length));
  if (x0 > 0 && x0 < length)
    n_left = std::min(std::max(n_left, 1u), n - 1);
  const unsigned int n_right = n - n_left;
  for (unsigned int i = 0; i <= n_left; ++i) // from 0 up to x0
  {
    const double s = n_left == 0 ? 0 : double(n_left - i) / n_left;
    x[i] = x0 - x0 * std::pow(s, p);
  }
  for (unsigned int i = 0; i <= n_right; ++i)
  {
    const double s = n_right == 0 ? 0 : double(i) / n_right;
    x[n_left + i] = x0 + (length - x0) * std::pow(s, p);
  }
  x.front() = 0;
  x.back() = length;
  return x;
}

namespace
{
/// Moves every vertex of the nx x ny x nz box grid by a random fraction @p f of the
/// smaller of its neighbouring spacings, only along directions in which it is not on a
/// boundary; reproducible per ply.
void
distort(const double f,
        const unsigned int p,
        const std::vector<double> &xs,
        const std::vector<double> &ys,
        const std::vector<double> &zs,
        std::vector<dealii::Point<3>> &vertices)
{
  const unsigned int nx = xs.size(), ny = ys.size();
  auto v = [&](unsigned int i, unsigned int j, unsigned int k) { return i + nx * (j + ny * k); };
  std::mt19937 rng(12345 + p);
  std::uniform_real_distribution<double> r(-1, 1);
  auto spacing = [](const std::vector<double> &c, unsigned int i)
  {
    double h = std::numeric_limits<double>::max();
    if (i > 0)
      h = std::min(h, c[i] - c[i - 1]);
    if (i + 1 < c.size())
      h = std::min(h, c[i + 1] - c[i]);
    return h;
  };
  for (unsigned int k = 0; k < zs.size(); ++k)
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
      {
        auto &x = vertices[v(i, j, k)];
        const double dx = r(rng), dy = r(rng), dz = r(rng);
        if (i > 0 && i + 1 < nx)
          x[0] += f * spacing(xs, i) * dx;
        if (j > 0 && j + 1 < ny)
          x[1] += f * spacing(ys, j) * dy;
        if (k > 0 && k + 1 < zs.size())
          x[2] += f * spacing(zs, k) * dz;
      }
}
} // namespace

PlyMesh
make_ply_mesh(const Scene &scene, const unsigned int p, const double z0)
{
  const PlySpec &ply = scene.plies[p];
  if (!ply.mesh_file.empty())
    return extrude_plane_mesh(ply.mesh_file, scene.file, ply.mesh_entry, scene.mesh.cell_type,
                              scene.length_x,
                              scene.length_y, z0, ply.thickness, ply.cells_z);
  const GradingSpec &g = scene.mesh.grading;
  const bool gx = g.kind == GradingSpec::Kind::point || g.kind == GradingSpec::Kind::line_x;
  const bool gy = g.kind == GradingSpec::Kind::point || g.kind == GradingSpec::Kind::line_y;
  const auto xs = graded_coordinates(scene.length_x, ply.cells_x, g.point[0], g.exponent, gx);
  const auto ys = graded_coordinates(scene.length_y, ply.cells_y, g.point[1], g.exponent, gy);
  std::vector<double> zs(ply.cells_z + 1);
  for (unsigned int k = 0; k <= ply.cells_z; ++k)
    zs[k] = z0 + ply.thickness * k / ply.cells_z;

  const unsigned int nx = ply.cells_x + 1, ny = ply.cells_y + 1;
  std::vector<dealii::Point<3>> vertices;
  vertices.reserve(nx * ny * zs.size());
  for (const double z : zs)
    for (const double y : ys)
      for (const double x : xs)
        vertices.emplace_back(x, y, z);
  auto v = [&](unsigned int i, unsigned int j, unsigned int k) { return i + nx * (j + ny * k); };

  if (scene.mesh.distortion > 0)
    distort(scene.mesh.distortion, p, xs, ys, zs, vertices);

  PlyMesh mesh;
  const bool hex = scene.mesh.cell_type == CellType::hexahedron;
  mesh.vertices_per_cell = hex ? 8 : 6;
  mesh.vertices.reserve(3 * vertices.size());
  for (const auto &x : vertices)
    mesh.vertices.insert(mesh.vertices.end(), {x[0], x[1], x[2]});
  mesh.cell_vertices.reserve(std::size_t(ply.cells_x) * ply.cells_y * ply.cells_z * 8);
  auto &cells = mesh.cell_vertices;
  for (unsigned int k = 0; k < ply.cells_z; ++k)
    for (unsigned int j = 0; j < ply.cells_y; ++j)
      for (unsigned int i = 0; i < ply.cells_x; ++i)
      {
        if (hex)
          // deal.II's lexicographic vertex order: x fastest, then y, then z.
          cells.insert(cells.end(), {v(i, j, k), v(i + 1, j, k), v(i, j + 1, k),
                                     v(i + 1, j + 1, k), v(i, j, k + 1), v(i + 1, j, k + 1),
                                     v(i, j + 1, k + 1), v(i + 1, j + 1, k + 1)});
        else
        {
          // Two wedges, bottom triangle counter-clockwise seen from above, then the
          // top triangle: the unit wedge (0,0,0) (1,0,0) (0,1,0) (0,0,1) (1,0,1) (0,1,1).
          const unsigned int a[2][3] = {{v(i, j, 0), v(i + 1, j, 0), v(i, j + 1, 0)},
                                        {v(i + 1, j + 1, 0), v(i, j + 1, 0), v(i + 1, j, 0)}};
          for (const auto &tri : a)
          {
            for (unsigned int q = 0; q < 3; ++q)
              cells.push_back(tri[q] + nx * ny * k);
            for (unsigned int q = 0; q < 3; ++q)
              cells.push_back(tri[q] + nx * ny * (k + 1));
          }
        }
      }
  return mesh;
}

void
create_triangulation(const PlyMesh &mesh, dealii::Triangulation<3, 3> &tria)
{
  std::vector<dealii::Point<3>> vertices(mesh.n_vertices());
  for (unsigned int i = 0; i < vertices.size(); ++i)
    vertices[i] = dealii::Point<3>(mesh.vertices[3 * i], mesh.vertices[3 * i + 1],
                                   mesh.vertices[3 * i + 2]);
  std::vector<dealii::CellData<3>> cells(mesh.n_cells(), dealii::CellData<3>(mesh.vertices_per_cell));
  for (unsigned int c = 0; c < cells.size(); ++c)
    for (unsigned int a = 0; a < mesh.vertices_per_cell; ++a)
      cells[c].vertices[a] = mesh.cell_vertices[std::size_t(c) * mesh.vertices_per_cell + a];
  tria.clear();
  tria.create_triangulation(vertices, cells, dealii::SubCellData());
}
} // namespace plydem
