#include <plydem/mesh/plane_mesh.h>
#include <plydem/scene/input_error.h>

#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace plydem
{
namespace
{
std::string
where(const std::string &scene_file, const std::string &entry, const std::string &file)
{
  return "bad input in " + scene_file + ": entry '" + entry + "' = '" + file + "'";
}

/// Twice the signed area of the triangle (a, b, c) in the plane.
double
signed_area2(const dealii::Point<2> &a, const dealii::Point<2> &b, const dealii::Point<2> &c)
{
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// The plane cells as vertex lists in deal.II's order, counter-clockwise (a triangle
/// listed clockwise is turned round; deal.II's reader already orders quadrilaterals).
std::vector<std::vector<unsigned int>>
plane_cells(const dealii::Triangulation<2> &tria, const std::string &what, const bool triangles)
{
  double mean = 0;
  for (const auto &cell : tria.active_cell_iterators())
    mean += std::abs(cell->measure()) / tria.n_active_cells();
  std::vector<std::vector<unsigned int>> cells;
  for (const auto &cell : tria.active_cell_iterators())
  {
    const unsigned int n = cell->n_vertices();
    if ((n == 3) != triangles)
      throw InputError(what + " has " + (n == 3 ? "triangles" : "quadrilaterals") +
                       " but 'Mesh / Cell type' asks for " + (triangles ? "wedges" : "hexahedra") +
                       "; allowed: triangles with wedge, quadrilaterals with hexahedron");
    std::vector<unsigned int> v(n);
    for (unsigned int i = 0; i < n; ++i)
      v[i] = cell->vertex_index(i);
    // The Jacobian at every corner: twice the area of the corner's triangle (a
    // quadrilateral in deal.II's order v0 v1 v3 v2 round the cell).
    const auto P = [&](unsigned int i) { return tria.get_vertices()[v[i]]; };
    std::vector<double> corner;
    if (n == 3)
      corner = {signed_area2(P(0), P(1), P(2))};
    else
      corner = {signed_area2(P(0), P(1), P(2)), signed_area2(P(1), P(3), P(0)),
                signed_area2(P(3), P(2), P(1)), signed_area2(P(2), P(0), P(3))};
    const double lo = *std::min_element(corner.begin(), corner.end()),
                 hi = *std::max_element(corner.begin(), corner.end());
    const auto refuse = [&](const std::string &why)
    {
      std::ostringstream s;
      s << what << ": cell " << cell->active_cell_index() << " at (" << cell->center()[0] << ", "
        << cell->center()[1] << ") " << why << "; allowed: cells of positive area, "
        << "quadrilaterals convex";
      throw InputError(s.str());
    };
    if (!(std::max(std::abs(lo), std::abs(hi)) > 2e-10 * mean))
    {
      std::ostringstream area;
      area << "is degenerate (area " << 0.5 * hi << " m^2)";
      refuse(area.str());
    }
    if (lo < 0 && hi > 0)
      refuse("is not convex (its Jacobian changes sign)");
    if (std::min(std::abs(lo), std::abs(hi)) <= 2e-10 * mean)
      refuse("is degenerate at a corner");
    // Listed clockwise: turned round (a reflection of the unit cell).
    if (hi < 0)
      std::swap(v[1], v[2]);
    cells.push_back(v);
  }
  return cells;
}
} // namespace

namespace
{
/**
 * Throws InputError when two of the vertices @p used (indices into @p X) coincide, to
 * 1e-9 of the plan's size @p scale: two parts meshed separately, or a node written twice,
 * would leave every ply slit along the seam (its cells do not share the vertices there).
 */
void
refuse_coincident_vertices(const std::vector<dealii::Point<2>> &X,
                           const std::vector<unsigned int> &used,
                           const std::string &what,
                           const double scale)
{
  const double tol = 1e-9 * scale;
  std::vector<unsigned int> order = used;
  std::sort(order.begin(), order.end(),
            [&](const unsigned int a, const unsigned int b)
            { return X[a][0] < X[b][0] || (X[a][0] == X[b][0] && X[a][1] < X[b][1]); });
  unsigned int count = 0;
  dealii::Point<2> first;
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = i + 1; j < order.size() && X[order[j]][0] - X[order[i]][0] <= tol; ++j)
      if (std::abs(X[order[j]][1] - X[order[i]][1]) <= tol)
      {
        if (count++ == 0)
          first = X[order[i]];
      }
  if (count == 0)
    return;
  std::ostringstream s;
  s << what << " has " << count << " pair(s) of coincident vertices, the first at (" << first[0]
    << ", " << first[1]
    << "): cells that do not share their vertices there would leave the ply slit along the "
       "seam; allowed: a conforming mesh (in Gmsh, 'Coherence Mesh;' or one surface mesh of "
       "the whole plan)";
  throw InputError(s.str());
}
} // namespace

PlyMesh
extrude_plane_mesh(const std::string &file,
                   const std::string &scene_file,
                   const std::string &entry,
                   const CellType cell_type,
                   const double length_x,
                   const double length_y,
                   const double z0,
                   const double thickness,
                   const unsigned int layers)
{
  const std::string what = where(scene_file, entry, file);
  dealii::Triangulation<2> tria;
  {
    std::ifstream in(file);
    if (!in)
      throw InputError(what + " cannot be read; allowed: a readable Gmsh .msh file");
    dealii::GridIn<2> reader;
    reader.attach_triangulation(tria);
    try
    {
      reader.read_msh(in);
    }
    catch (const std::exception &)
    {
      // deal.II's reason quotes the file, which may be anything: not repeated.
      throw InputError(what + " is not a Gmsh mesh plydem can read (deal.II's GridIn::read_msh "
                              "refused it); allowed: an ASCII .msh (format 2 or 4) of triangles "
                              "or quadrilaterals");
    }
  }
  return extrude_plane_triangulation(tria, what, cell_type, PlanBox{0, 0, length_x, length_y}, z0,
                                     thickness, layers);
}

PlyMesh
extrude_plane_triangulation(const dealii::Triangulation<2> &tria,
                            const std::string &what,
                            const CellType cell_type,
                            const PlanBox &plan,
                            const double z0,
                            const double thickness,
                            const unsigned int layers)
{
  const double length_x = plan.lx, length_y = plan.ly;
  const auto &X = tria.get_vertices();
  for (const auto &cell : tria.active_cell_iterators())
    for (unsigned int i = 0; i < cell->n_vertices(); ++i)
    {
      const auto &p = cell->vertex(i);
      const double tol = 1e-9 * std::max(length_x, length_y);
      if (p[0] < plan.x0 - tol || p[0] > plan.x0 + length_x + tol || p[1] < plan.y0 - tol ||
          p[1] > plan.y0 + length_y + tol)
      {
        std::ostringstream s;
        s << what << " has a vertex at (" << p[0] << ", " << p[1]
          << ") outside the laminate's plan [" << plan.x0 << ", " << plan.x0 + length_x << "] x ["
          << plan.y0 << ", " << plan.y0 + length_y
          << "] (Laminate / Length x, Length y); allowed: a mesh inside it";
        throw InputError(s.str());
      }
    }
  const bool triangles = cell_type == CellType::wedge;
  const auto cells = plane_cells(tria, what, triangles);
  // The whole plan: loads, conditions and the impactor are placed on it.
  double area = 0;
  for (const auto &cell : tria.active_cell_iterators())
    area += std::abs(cell->measure());
  if (std::abs(area - length_x * length_y) > 1e-6 * length_x * length_y)
  {
    std::ostringstream s;
    s << what << " covers " << area << " m^2 of the laminate's plan [" << plan.x0 << ", "
      << plan.x0 + length_x << "] x [" << plan.y0 << ", " << plan.y0 + length_y << "] ("
      << length_x * length_y
      << " m^2); allowed: a mesh of the whole plan (Laminate / Length x, Length y)";
    throw InputError(s.str());
  }
  // Only the vertices the cells use (a file may list others), numbered in order.
  std::vector<unsigned int> number(X.size(), static_cast<unsigned int>(-1));
  std::vector<unsigned int> used;
  for (const auto &v : cells)
    for (const unsigned int a : v)
      if (number[a] == static_cast<unsigned int>(-1))
      {
        number[a] = static_cast<unsigned int>(used.size());
        used.push_back(a);
      }
  refuse_coincident_vertices(X, used, what, std::max(length_x, length_y));
  PlyMesh mesh;
  mesh.vertices_per_cell = triangles ? 6 : 8;
  const std::size_t nv = used.size();
  for (unsigned int k = 0; k <= layers; ++k)
    for (const unsigned int a : used)
      mesh.vertices.insert(mesh.vertices.end(), {X[a][0], X[a][1], z0 + thickness * k / layers});
  for (unsigned int k = 0; k < layers; ++k)
    for (const auto &v : cells)
    {
      // Bottom face then the same vertices one layer up (deal.II's wedge and hexahedron).
      for (const unsigned int a : v)
        mesh.cell_vertices.push_back(static_cast<unsigned int>(number[a] + k * nv));
      for (const unsigned int a : v)
        mesh.cell_vertices.push_back(static_cast<unsigned int>(number[a] + (k + 1) * nv));
    }
  return mesh;
}
} // namespace plydem
