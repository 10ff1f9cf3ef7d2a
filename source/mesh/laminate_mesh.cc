#include <plydem/mesh/fibre_mesh.h>
#include <plydem/mesh/laminate_mesh.h>
#include <plydem/mesh/plane_mesh.h>
#include <plydem/scene/input_error.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <functional>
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

/// The cells of an nx x ny x nz vertex grid (x fastest) whose column (i, j) @p keep
/// accepts: hexahedra, or two wedges per hexahedron.
PlyMesh
box_grid_mesh(const CellType type, const unsigned int nx, const unsigned int ny,
              const unsigned int nz, const std::vector<dealii::Point<3>> &vertices,
              const std::function<bool(unsigned int, unsigned int)> &keep)
{
  auto v = [&](unsigned int i, unsigned int j, unsigned int k) { return i + nx * (j + ny * k); };
  PlyMesh mesh;
  const bool hex = type == CellType::hexahedron;
  mesh.vertices_per_cell = hex ? 8 : 6;
  mesh.vertices.reserve(3 * vertices.size());
  for (const auto &x : vertices)
    mesh.vertices.insert(mesh.vertices.end(), {x[0], x[1], x[2]});
  mesh.cell_vertices.reserve(std::size_t(nx) * ny * nz * 8);
  auto &cells = mesh.cell_vertices;
  for (unsigned int k = 0; k + 1 < nz; ++k)
    for (unsigned int j = 0; j + 1 < ny; ++j)
      for (unsigned int i = 0; i + 1 < nx; ++i)
      {
        if (!keep(i, j))
          continue;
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

/// Removes the vertices no cell uses (the box of the continuum's grid), keeping the order.
void
compact_vertices(PlyMesh &mesh)
{
  std::vector<unsigned int> renumber(mesh.n_vertices(), ~0u);
  for (const unsigned int v : mesh.cell_vertices)
    renumber[v] = 0;
  std::vector<double> kept;
  unsigned int n = 0;
  for (unsigned int v = 0; v < renumber.size(); ++v)
    if (renumber[v] == 0)
    {
      renumber[v] = n++;
      kept.insert(kept.end(), &mesh.vertices[3 * v], &mesh.vertices[3 * v] + 3);
    }
  for (unsigned int &v : mesh.cell_vertices)
    v = renumber[v];
  mesh.vertices = std::move(kept);
}
} // namespace

double
smallest_interval(const std::vector<double> &x)
{
  double h = x.back() - x.front();
  for (std::size_t i = 1; i < x.size(); ++i)
    h = std::min(h, x[i] - x[i - 1]);
  return h;
}

namespace
{
/// Ply @p p's fibre-aligned mesh: cells of the area of the smallest of the grid
/// @p xs x @p ys would have, graded as it is.
PlyMesh
fibre_aligned_ply_mesh(const Scene &scene, const unsigned int p, const std::vector<double> &xs,
                       const std::vector<double> &ys, const double z0)
{
  const PlySpec &ply = scene.plies[p];
  const GradingSpec &g = scene.mesh.grading;
  FibreMeshSpec f;
  f.angle = ply.angle_degrees * M_PI / 180;
  f.plan = PlanBox{xs.front(), ys.front(), xs.back() - xs.front(), ys.back() - ys.front()};
  const bool graded = g.kind == GradingSpec::Kind::point && g.exponent != 1;
  f.point = graded ? g.point
                   : std::array<double, 2>{{f.plan.x0 + 0.5 * f.plan.lx, f.plan.y0 + 0.5 * f.plan.ly}};
  f.point[0] = std::clamp(f.point[0], f.plan.x0, f.plan.x0 + f.plan.lx);
  f.point[1] = std::clamp(f.point[1], f.plan.y0, f.plan.y0 + f.plan.ly);
  f.exponent = graded ? g.exponent : 1;
  f.cell_size = std::sqrt(smallest_interval(xs) * smallest_interval(ys));
  f.cell_type = scene.mesh.cell_type;
  const std::string what = "bad input in " + scene.file + ": ply " + std::to_string(p + 1) +
                           "'s fibre-aligned mesh (" + ply.mesh_entry + ")";
  dealii::Triangulation<2> plane;
  make_fibre_aligned_plane_mesh(f, what, 1e7, plane);
  try
  {
    return extrude_plane_triangulation(plane, what, scene.mesh.cell_type, f.plan, z0,
                                       ply.thickness, ply.cells_z);
  }
  catch (const InputError &e)
  {
    // Gmsh made a mesh that fails the checks of an imported one (seen: a tangled mesh
    // of 5° fibres graded towards a corner): what the user can change is the grading.
    throw InputError(std::string(e.what()) +
                     " — Gmsh's mesh along the fibres failed; allowed: a grading point "
                     "inside the plan, a smaller 'Grading exponent', or the grid for this ply "
                     "('Mesh / Ply mesh files' = grid)");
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
  // With FE/DE regions the discrete plies cover the box only.
  const RegionSpec &r = scene.regions;
  const double ox = r.on ? r.x0 : 0, oy = r.on ? r.y0 : 0;
  auto xs = graded_coordinates(r.on ? r.x1 - r.x0 : scene.length_x, ply.cells_x, g.point[0] - ox,
                               g.exponent, gx);
  auto ys = graded_coordinates(r.on ? r.y1 - r.y0 : scene.length_y, ply.cells_y, g.point[1] - oy,
                               g.exponent, gy);
  for (double &x : xs)
    x += ox;
  for (double &y : ys)
    y += oy;
  if (ply.fibre_aligned)
    return fibre_aligned_ply_mesh(scene, p, xs, ys, z0);
  std::vector<double> zs(ply.cells_z + 1);
  for (unsigned int k = 0; k <= ply.cells_z; ++k)
    zs[k] = z0 + ply.thickness * k / ply.cells_z;
  std::vector<dealii::Point<3>> vertices;
  vertices.reserve(xs.size() * ys.size() * zs.size());
  for (const double z : zs)
    for (const double y : ys)
      for (const double x : xs)
        vertices.emplace_back(x, y, z);
  if (scene.mesh.distortion > 0)
    distort(scene.mesh.distortion, p, xs, ys, zs, vertices);
  return box_grid_mesh(scene.mesh.cell_type, xs.size(), ys.size(), zs.size(), vertices,
                       [](unsigned int, unsigned int) { return true; });
}

namespace
{
/// Equal cells not larger than @p h on each stretch between consecutive @p breaks.
std::vector<double>
stretch_coordinates(const std::vector<double> &breaks, const double h)
{
  std::vector<double> x{breaks.front()};
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k)
  {
    const double a = breaks[k], b = breaks[k + 1];
    if (b - a <= 1e-12 * (breaks.back() - breaks.front()))
      continue;
    const unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil((b - a) / h - 1e-9)));
    for (unsigned int i = 1; i <= n; ++i)
      x.push_back(i == n ? b : a + (b - a) * i / n);
  }
  return x;
}
} // namespace

PlyMesh
make_continuum_mesh(const Scene &scene, std::vector<std::vector<unsigned int>> &layer_plies)
{
  const RegionSpec &r = scene.regions;
  Assert(r.on, dealii::ExcInternalError());
  const auto xs = stretch_coordinates({0, r.x0, r.x1, scene.length_x}, r.cell_size);
  const auto ys = stretch_coordinates({0, r.y0, r.y1, scene.length_y}, r.cell_size);
  std::vector<double> zs{0};
  layer_plies.clear();
  double z = 0;
  for (unsigned int p = 0; p < scene.plies.size(); ++p)
  {
    if (p % r.plies_per_layer == 0)
      layer_plies.emplace_back();
    layer_plies.back().push_back(p);
    z += scene.plies[p].thickness;
    if (layer_plies.back().size() == r.plies_per_layer || p + 1 == scene.plies.size())
      zs.push_back(z);
  }
  std::vector<dealii::Point<3>> vertices;
  for (const double zz : zs)
    for (const double y : ys)
      for (const double x : xs)
        vertices.emplace_back(x, y, zz);
  const double tol = 1e-9 * std::max(scene.length_x, scene.length_y);
  PlyMesh mesh = box_grid_mesh(scene.mesh.cell_type, xs.size(), ys.size(), zs.size(), vertices,
                               [&](const unsigned int i, const unsigned int j)
                               {
                                 return !r.inside(0.5 * (xs[i] + xs[i + 1]),
                                                  0.5 * (ys[j] + ys[j + 1]), -tol);
                               });
  // The cells are made layer by layer, the same number in each.
  const unsigned int per_layer = mesh.n_cells() / (zs.size() - 1);
  for (unsigned int c = 0; c < mesh.n_cells(); ++c)
    mesh.cell_layers.push_back(c / per_layer);
  compact_vertices(mesh);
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
