#include <plydem/mesh/fibre_mesh.h>
#include <plydem/scene/input_error.h>

#include <deal.II/grid/grid_reordering.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <vector>

namespace plydem
{
std::vector<double>
graded_side(const double length, const double h, const double p)
{
  if (!(length > 0))
    return {0};
  const unsigned int n =
      std::max(1u, static_cast<unsigned int>(std::ceil(std::pow(length / h, 1 / p) - 1e-9)));
  std::vector<double> x(n + 1);
  for (unsigned int i = 0; i <= n; ++i)
    x[i] = length * std::pow(double(i) / n, p);
  return x;
}

namespace
{
/// One lattice axis through the grading point: nodes from @p lo (< 0) to @p hi (> 0).
std::vector<double>
lattice_axis(const double lo, const double hi, const double h, const double p)
{
  const auto left = graded_side(-lo, h, p), right = graded_side(hi, h, p);
  std::vector<double> x;
  for (std::size_t i = left.size(); i-- > 1;)
    x.push_back(-left[i]);
  x.insert(x.end(), right.begin(), right.end());
  return x;
}

/// The larger of the intervals next to node @p i of @p x.
double
local_spacing(const std::vector<double> &x, const std::size_t i)
{
  double s = 0;
  if (i > 0)
    s = std::max(s, x[i] - x[i - 1]);
  if (i + 1 < x.size())
    s = std::max(s, x[i + 1] - x[i]);
  return s;
}

/// The interval of @p x that holds @p t (the end ones beyond the ends).
double
spacing_at(const std::vector<double> &x, const double t)
{
  const auto it = std::upper_bound(x.begin(), x.end(), t);
  const std::size_t i =
      std::min<std::size_t>(std::max<std::ptrdiff_t>(it - x.begin(), 1), x.size() - 1);
  return x[i] - x[i - 1];
}

/// Gmsh is one process-wide model: one mesh at a time, and finalised on every way out.
struct GmshSession
{
  explicit GmshSession(std::mutex &m) : lock(m)
  {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("General.AbortOnError", 0);
    gmsh::model::add("ply");
  }
  ~GmshSession()
  {
    gmsh::finalize();
  }
  std::lock_guard<std::mutex> lock;
};

std::mutex gmsh_mutex;

/// Where the line @p base + t @p dir enters and leaves @p q: t_in < t_out if it crosses.
std::array<double, 2>
crossing(const PlanBox &q, const double base[2], const double dir[2])
{
  double t_in = -1e300, t_out = 1e300;
  const double lo[2] = {q.x0, q.y0}, hi[2] = {q.x0 + q.lx, q.y0 + q.ly};
  for (int k = 0; k < 2; ++k)
  {
    if (std::abs(dir[k]) < 1e-14)
    {
      if (base[k] < lo[k] || base[k] > hi[k])
        return {{1, 0}};
      continue;
    }
    const double t1 = (lo[k] - base[k]) / dir[k], t2 = (hi[k] - base[k]) / dir[k];
    t_in = std::max(t_in, std::min(t1, t2));
    t_out = std::min(t_out, std::max(t1, t2));
  }
  return {{t_in, t_out}};
}

/**
 * Mesh sizes and structure of the fragmented plan: every point sized as the lattice is
 * there, every curve cut into pieces of about that size (a lattice edge: one), and every
 * face bounded by four single-piece curves (a lattice cell) transfinite.
 */
template <typename SizeAt>
void
set_lattice_meshing(const SizeAt &size_at)
{
  namespace mesh = gmsh::model::mesh;
  gmsh::vectorpair points, curves, faces;
  gmsh::model::getEntities(points, 0);
  for (const auto &[dim, t] : points)
  {
    std::vector<double> x;
    gmsh::model::getValue(0, t, {}, x);
    mesh::setSize({{0, t}}, size_at(x[0], x[1]));
  }
  gmsh::model::getEntities(curves, 1);
  std::vector<int> pieces_of(1, 0);
  for (const auto &[dim, t] : curves)
  {
    // Straight lines: the length between the two ends.
    gmsh::vectorpair ends;
    gmsh::model::getBoundary({{1, t}}, ends, false, false, false);
    std::vector<double> p, r;
    gmsh::model::getValue(0, std::abs(ends.front().second), {}, p);
    gmsh::model::getValue(0, std::abs(ends.back().second), {}, r);
    const double length = std::hypot(r[0] - p[0], r[1] - p[1]),
                 h = size_at(0.5 * (p[0] + r[0]), 0.5 * (p[1] + r[1]));
    const int n = std::max(1, static_cast<int>(std::ceil(length / h - 1e-6)));
    mesh::setTransfiniteCurve(t, n + 1);
    if (pieces_of.size() <= std::size_t(t))
      pieces_of.resize(t + 1, 0);
    pieces_of[t] = n;
  }
  gmsh::model::getEntities(faces, 2);
  for (const auto &[dim, t] : faces)
  {
    gmsh::vectorpair boundary;
    gmsh::model::getBoundary({{2, t}}, boundary, false, false, false);
    if (boundary.size() == 4 &&
        std::all_of(boundary.begin(), boundary.end(),
                    [&](const auto &e) { return pieces_of[std::abs(e.second)] == 1; }))
      mesh::setTransfiniteSurface(t);
  }
}

/// A point on the plan's outline, by its distance along it from (x0, y0) round
/// counter-clockwise.
struct OutlinePoint
{
  double t = 0, x = 0, y = 0, h = 0;
  int from = 0; ///< the lattice point whose fibre line ends here
};

double
outline_position(const PlanBox &q, const double x, const double y)
{
  const double tol = 1e-12 * (q.lx + q.ly);
  if (std::abs(y - q.y0) <= tol)
    return x - q.x0;
  if (std::abs(x - q.x0 - q.lx) <= tol)
    return q.lx + (y - q.y0);
  if (std::abs(y - q.y0 - q.ly) <= tol)
    return q.lx + q.ly + (q.x0 + q.lx - x);
  return 2 * q.lx + q.ly + (q.y0 + q.ly - y);
}

/// The lattice of a fibre-aligned mesh: its points as Gmsh (OpenCASCADE) points, made
/// when first asked for, and the lattice's spacing anywhere in the plan.
struct Lattice
{
  Lattice(const FibreMeshSpec &spec, const std::vector<double> &a, const std::vector<double> &b)
      : spec(spec), a(a), b(b), c(std::cos(spec.angle)), s(std::sin(spec.angle)),
        tags(a.size() * b.size(), -1)
  {
  }

  /// Point (i, j): its Gmsh tag, or 0 when it lies within half a local spacing of the
  /// outline (left out: it would make slivers there).
  int
  point(const std::size_t i, const std::size_t j)
  {
    int &t = tags[i + a.size() * j];
    if (t < 0)
    {
      const PlanBox &q = spec.plan;
      const double x = spec.point[0] + a[i] * c - b[j] * s, y = spec.point[1] + a[i] * s + b[j] * c;
      const double h = std::max(local_spacing(a, i), local_spacing(b, j));
      const bool inside =
          std::min({x - q.x0, q.x0 + q.lx - x, y - q.y0, q.y0 + q.ly - y}) >= 0.5 * h;
      t = inside ? gmsh::model::occ::addPoint(x, y, 0) : 0;
    }
    return t;
  }

  /// The larger lattice spacing at (x, y).
  double
  size_at(const double x, const double y) const
  {
    const double dx = x - spec.point[0], dy = y - spec.point[1];
    return std::max(spacing_at(a, dx * c + dy * s), spacing_at(b, -dx * s + dy * c));
  }

  const FibreMeshSpec &spec;
  const std::vector<double> &a, &b; ///< along the fibres, across them
  const double c, s;
  std::vector<int> tags; ///< -1: not made yet
};

/// Where the fibre lines of @p lattice, carried on from their last points, meet the
/// outline; one too close to a corner or to another is left out (no sliver cells there).
std::vector<OutlinePoint>
fibre_line_ends(Lattice &lattice)
{
  const PlanBox &q = lattice.spec.plan;
  const std::size_t na = lattice.a.size(), nb = lattice.b.size();
  const double c = lattice.c, s = lattice.s;
  const double perimeter = 2 * (q.lx + q.ly);
  const double corner_t[4] = {0, q.lx, q.lx + q.ly, 2 * q.lx + q.ly};
  const double e1[2] = {c, s};
  std::vector<OutlinePoint> ends;
  for (std::size_t j = 0; j < nb; ++j)
  {
    std::size_t first = na, last = na;
    for (std::size_t i = 0; i < na; ++i)
      if (lattice.point(i, j) > 0)
      {
        first = first == na ? i : first;
        last = i;
      }
    if (first == na)
      continue;
    const double base[2] = {lattice.spec.point[0] - lattice.b[j] * s,
                            lattice.spec.point[1] + lattice.b[j] * c};
    const auto t = crossing(q, base, e1);
    for (const auto &[end, i] : {std::pair<double, std::size_t>{t[0], first}, {t[1], last}})
    {
      OutlinePoint o;
      o.x = std::clamp(base[0] + end * c, q.x0, q.x0 + q.lx);
      o.y = std::clamp(base[1] + end * s, q.y0, q.y0 + q.ly);
      o.t = outline_position(q, o.x, o.y);
      o.h = lattice.size_at(o.x, o.y);
      o.from = lattice.point(i, j);
      const auto near = [&](const double t2)
      {
        const double d = std::abs(o.t - t2);
        return std::min(d, perimeter - d) < 0.3 * o.h;
      };
      if (std::none_of(std::begin(corner_t), std::end(corner_t), near) &&
          std::none_of(ends.begin(), ends.end(), [&](const OutlinePoint &e) { return near(e.t); }))
        ends.push_back(o);
    }
  }
  return ends;
}

/**
 * The lattice of @p spec as Gmsh geometry (OpenCASCADE): the lattice edges whose ends
 * both lie at least half a local spacing inside the plan, and every fibre line carried
 * on from its last such point to the outline, cut into the plan's rectangle (a
 * fragment: every piece of the plan a face of its own). Only the fibre lines reach the
 * outline, so that a matrix crack can cut a ply from edge to edge while no cell is a
 * sliver between a lattice point and the outline. Each lattice cell becomes one
 * transfinite quadrilateral; the pieces along the outline are meshed freely.
 */
void
add_lattice_geometry(const FibreMeshSpec &spec,
                     const std::vector<double> &a,
                     const std::vector<double> &b)
{
  namespace occ = gmsh::model::occ;
  Lattice lattice(spec, a, b);
  std::vector<std::pair<int, int>> lines;
  for (std::size_t j = 0; j < b.size(); ++j)
    for (std::size_t i = 0; i < a.size(); ++i)
    {
      const int p = lattice.point(i, j);
      if (p == 0)
        continue;
      if (i + 1 < a.size() && lattice.point(i + 1, j) > 0)
        lines.emplace_back(1, occ::addLine(p, lattice.point(i + 1, j)));
      if (j + 1 < b.size() && lattice.point(i, j + 1) > 0)
        lines.emplace_back(1, occ::addLine(p, lattice.point(i, j + 1)));
    }
  for (const OutlinePoint &o : fibre_line_ends(lattice))
    lines.emplace_back(1, occ::addLine(o.from, occ::addPoint(o.x, o.y, 0)));
  const PlanBox &q = spec.plan;
  const int plan = occ::addRectangle(q.x0, q.y0, 0, q.lx, q.ly);
  std::vector<std::pair<int, int>> pieces;
  std::vector<std::vector<std::pair<int, int>>> map;
  occ::fragment({{2, plan}}, lines, pieces, map);
  occ::synchronize();
  set_lattice_meshing([&](const double x, const double y) { return lattice.size_at(x, y); });
}

/// The 2D elements of the current Gmsh model as deal.II cells.
void
read_gmsh_cells(const bool quadrilaterals, const std::string &what, dealii::Triangulation<2> &tria)
{
  std::vector<std::size_t> node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, true, false);
  std::size_t max_tag = 0;
  for (const std::size_t t : node_tags)
    max_tag = std::max(max_tag, t);
  std::vector<unsigned int> index(max_tag + 1, 0);
  std::vector<dealii::Point<2>> vertices(node_tags.size());
  for (std::size_t k = 0; k < node_tags.size(); ++k)
  {
    index[node_tags[k]] = static_cast<unsigned int>(k);
    vertices[k] = dealii::Point<2>(coords[3 * k], coords[3 * k + 1]);
  }
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, element_nodes;
  gmsh::model::mesh::getElements(types, element_tags, element_nodes, 2, -1);
  std::vector<dealii::CellData<2>> cells;
  for (std::size_t t = 0; t < types.size(); ++t)
  {
    // Gmsh's types 2 and 3: 3-node triangles, 4-node quadrilaterals.
    const unsigned int n = types[t] == 2 ? 3 : types[t] == 3 ? 4 : 0;
    if (n == 0 || (n == 4) != quadrilaterals)
      throw InputError(what + ": Gmsh made cells of type " + std::to_string(types[t]) + " where " +
                       (quadrilaterals ? "quadrilaterals" : "triangles") + " were asked for");
    for (std::size_t e = 0; e < element_tags[t].size(); ++e)
    {
      dealii::CellData<2> cell(n);
      const std::size_t *v = &element_nodes[t][n * e];
      // Gmsh lists corners round the cell; deal.II's quadrilateral is lexicographic.
      if (n == 3)
        cell.vertices = {index[v[0]], index[v[1]], index[v[2]]};
      else
        cell.vertices = {index[v[0]], index[v[1]], index[v[3]], index[v[2]]};
      cells.push_back(cell);
    }
  }
  dealii::SubCellData none;
  dealii::GridTools::delete_unused_vertices(vertices, cells, none);
  if (quadrilaterals)
    dealii::GridTools::consistently_order_cells(cells);
  tria.create_triangulation(vertices, cells, none);
}
} // namespace

void
make_fibre_aligned_plane_mesh(const FibreMeshSpec &spec,
                              const std::string &what,
                              const double max_cells,
                              dealii::Triangulation<2> &tria)
{
  const bool quadrilaterals = spec.cell_type == CellType::hexahedron;
  const double c = std::cos(spec.angle), s = std::sin(spec.angle);
  const PlanBox &q = spec.plan;
  // The lattice's extent: the plan's corners in the fibre frame about the point.
  double lo[2] = {0, 0}, hi[2] = {0, 0};
  for (const double x : {q.x0, q.x0 + q.lx})
    for (const double y : {q.y0, q.y0 + q.ly})
    {
      const double dx = x - spec.point[0], dy = y - spec.point[1];
      const double t[2] = {dx * c + dy * s, -dx * s + dy * c};
      for (int k = 0; k < 2; ++k)
      {
        lo[k] = std::min(lo[k], t[k]);
        hi[k] = std::max(hi[k], t[k]);
      }
    }
  // Hexahedra: every lattice cell becomes four quadrilaterals (Gmsh's subdivision).
  const double h = spec.cell_size * (quadrilaterals ? 2 : 1);
  const auto a = lattice_axis(lo[0], hi[0], h, spec.exponent),
             b = lattice_axis(lo[1], hi[1], h, spec.exponent);
  const double estimate = double(a.size()) * b.size() * (quadrilaterals ? 4 : 2);
  if (estimate > max_cells)
  {
    std::ostringstream m;
    m << what << ": the fibre-aligned lattice would have about " << estimate
      << " cells; allowed: at most " << max_cells << " (fewer cells)";
    throw InputError(m.str());
  }
  try
  {
    GmshSession session(gmsh_mutex);
    add_lattice_geometry(spec, a, b);
    // Frontal-Delaunay for the free pieces; recombination then subdivision makes every
    // cell a quadrilateral.
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    // Sizes from the lattice's points only: taken from the curves' pieces, the short
    // sides of long lattice cells would fill the free pieces with small cells.
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    if (quadrilaterals)
    {
      gmsh::option::setNumber("Mesh.RecombineAll", 1);
      gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 1);
      gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 1);
    }
    gmsh::model::mesh::generate(2);
    read_gmsh_cells(quadrilaterals, what, tria);
  }
  catch (const InputError &)
  {
    throw;
  }
  catch (...)
  {
    throw InputError(what + ": Gmsh could not mesh the ply's plan along its fibres");
  }
}
} // namespace plydem
