#include <plydem/interface/interface_builder.h>
#include <plydem/solver/ply.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace plydem
{
namespace
{
using dealii::Point;
using dealii::Tensor;

/// One face of the interface layer of a ply: its cell and corner vertices in the
/// unit-face order (0,0) (1,0) (0,1) [(1,1)].
struct LayerFace
{
  unsigned int cell;
  std::vector<Point<3>> corners;
  double xmin, xmax, ymin, ymax;
};

/// Faces of the top (z_unit = 1) or bottom (z_unit = 0) cell layer of a ply.
std::vector<LayerFace>
layer_faces(const Ply &ply, const bool top)
{
  std::vector<LayerFace> faces;
  const double tol = 1e-9 * (ply.z1 - ply.z0);
  for (const auto &cell : ply.triangulation().active_cell_iterators())
  {
    const unsigned int nv = cell->n_vertices(), nf = nv / 2;
    const double zf = top ? ply.z1 : ply.z0;
    bool on = true;
    for (unsigned int v = 0; v < nf; ++v)
      on = on && std::abs(cell->vertex(top ? v + nf : v)[2] - zf) < tol;
    if (!on)
      continue;
    LayerFace f;
    f.cell = cell->active_cell_index();
    for (unsigned int v = 0; v < nf; ++v)
      f.corners.push_back(cell->vertex(top ? v + nf : v));
    f.xmin = f.ymin = std::numeric_limits<double>::max();
    f.xmax = f.ymax = -std::numeric_limits<double>::max();
    for (const auto &p : f.corners)
    {
      f.xmin = std::min(f.xmin, p[0]);
      f.xmax = std::max(f.xmax, p[0]);
      f.ymin = std::min(f.ymin, p[1]);
      f.ymax = std::max(f.ymax, p[1]);
    }
    faces.push_back(f);
  }
  return faces;
}

/**
 * Closest point to @p x on a face of @p n nodes at @p xyz ([b][3]) with unit-face
 * coordinates @p unit ([b][2]) and Lagrange shape functions of @p degree: Gauss-Newton on
 * the face's own geometry from its centre. Sets (r, s) and the distance; true when the
 * foot lies on the face. Used for the pairing (reference corners) and the re-pairing
 * (current nodes).
 */
bool
project_on_face(const unsigned int n,
                const double *unit,
                const unsigned int degree,
                const bool triangle,
                const double *xyz,
                const Point<3> &x,
                double &r,
                double &s,
                double &distance)
{
  double N[9], dNr[9], dNs[9];
  Assert(n <= 9, dealii::ExcInternalError());
  r = s = triangle ? 1.0 / 3 : 0.5;
  Tensor<1, 3> res;
  for (unsigned int it = 0; it < 30; ++it)
  {
    face_shape(n, unit, degree, triangle, r, s, N, dNr, dNs);
    Tensor<1, 3> dr, ds;
    res = -x;
    for (unsigned int b = 0; b < n; ++b)
      for (unsigned int d = 0; d < 3; ++d)
      {
        res[d] += N[b] * xyz[3 * b + d];
        dr[d] += dNr[b] * xyz[3 * b + d];
        ds[d] += dNs[b] * xyz[3 * b + d];
      }
    const double a = dr * dr, bb = dr * ds, dd = ds * ds, det = a * dd - bb * bb;
    const double gr = dr * res, gs = ds * res;
    const double du = -(dd * gr - bb * gs) / det, dv = -(-bb * gr + a * gs) / det;
    r += du;
    s += dv;
    if (std::abs(du) + std::abs(dv) < 1e-14)
      break;
  }
  face_shape(n, unit, degree, triangle, r, s, N, dNr, dNs);
  res = -x;
  for (unsigned int b = 0; b < n; ++b)
    for (unsigned int d = 0; d < 3; ++d)
      res[d] += N[b] * xyz[3 * b + d];
  distance = res.norm();
  const double tol = 1e-9;
  return triangle ? (r >= -tol && s >= -tol && r + s <= 1 + tol)
                  : (r >= -tol && r <= 1 + tol && s >= -tol && s <= 1 + tol);
}

/// The same on a layer face's corners (bilinear quadrilateral or linear triangle).
bool
project(const LayerFace &f, const Point<3> &x, double &r, double &s, double &distance)
{
  static const double unit[8] = {0, 0, 1, 0, 0, 1, 1, 1};
  double xyz[12];
  for (unsigned int c = 0; c < f.corners.size(); ++c)
    for (unsigned int d = 0; d < 3; ++d)
      xyz[3 * c + d] = f.corners[c][d];
  return project_on_face(f.corners.size(), unit, 1, f.corners.size() == 3, xyz, x, r, s, distance);
}

/// Base indices of the nodes of the unit-cell face z = zf.
std::vector<unsigned int>
face_nodes(const dealii::FiniteElement<3, 3> &fe, const double zf)
{
  std::vector<unsigned int> nodes;
  const auto pts = fe.get_unit_support_points();
  for (unsigned int a = 0; a < pts.size(); ++a)
    if (std::abs(pts[a][2] - zf) < 1e-12)
      nodes.push_back(a);
  return nodes;
}
} // namespace

PairedInterface
pair_plies(const Ply &below,
           const Ply &above,
           const InterfaceQuadrature quadrature,
           const bool mid_surface)
{
  using namespace dealii;
  PairedInterface result;
  result.below = below.index;
  result.above = above.index;
  const std::vector<LayerFace> top = layer_faces(below, true);
  const std::vector<LayerFace> bottom = layer_faces(above, false);
  result.slave_is_below = top.size() >= bottom.size();
  const Ply &slave = result.slave_is_below ? below : above;
  const Ply &master = result.slave_is_below ? above : below;
  const auto &sfaces = result.slave_is_below ? top : bottom;
  const auto &mfaces = result.slave_is_below ? bottom : top;
  const double zs = result.slave_is_below ? 1.0 : 0.0, zm = 1.0 - zs;
  auto &ip = result.points;
  // a_r x a_s of a master face points up (+z); from slave to master only when the
  // master is above.
  ip.normal_sign = result.slave_is_below ? 1.0 : -1.0;

  // Bins of master faces over their in-plane bounding boxes.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto &f : mfaces)
  {
    xmin = std::min(xmin, f.xmin);
    xmax = std::max(xmax, f.xmax);
    ymin = std::min(ymin, f.ymin);
    ymax = std::max(ymax, f.ymax);
  }
  const unsigned int nb = std::max(1u, static_cast<unsigned int>(std::sqrt(double(mfaces.size()))));
  const double bx = (xmax - xmin) / nb * (1 + 1e-12) + 1e-300,
               by = (ymax - ymin) / nb * (1 + 1e-12) + 1e-300;
  auto bin_of = [&](double v, double lo, double w)
  { return std::min(nb - 1, static_cast<unsigned int>(std::max(0.0, (v - lo) / w))); };
  std::vector<std::vector<unsigned int>> bins(nb * nb);
  for (unsigned int i = 0; i < mfaces.size(); ++i)
    for (unsigned int by0 = bin_of(mfaces[i].ymin, ymin, by);
         by0 <= bin_of(mfaces[i].ymax, ymin, by); ++by0)
      for (unsigned int bx0 = bin_of(mfaces[i].xmin, xmin, bx);
           bx0 <= bin_of(mfaces[i].xmax, xmin, bx); ++bx0)
        bins[by0 * nb + bx0].push_back(i);

  const FiniteElement<3> &fs = slave.scalar_element(), &fmst = master.scalar_element();
  const auto snodes = face_nodes(fs, zs), mnodes = face_nodes(fmst, zm);
  AssertThrow(snodes.size() == mnodes.size(), ExcInternalError());
  ip.master_per_point = mnodes.size();

  // Pairs a slave point with the closest master face point; returns its index or
  // invalid_unsigned_int when it has no partner.
  auto pair_point = [&](const Point<3> &xs, const double weight,
                        const std::vector<unsigned int> &nodes, const std::vector<double> &values)
  {
    unsigned int best = numbers::invalid_unsigned_int;
    double br = 0, bs = 0, bd = 1e300;
    for (const unsigned int i : bins[bin_of(xs[1], ymin, by) * nb + bin_of(xs[0], xmin, bx)])
    {
      double r, s, d;
      if (project(mfaces[i], xs, r, s, d) && d < bd)
      {
        best = i;
        br = r;
        bs = s;
        bd = d;
      }
    }
    if (best == numbers::invalid_unsigned_int)
    {
      ++result.n_unpaired;
      return numbers::invalid_unsigned_int;
    }
    const Point<3> pm(br, bs, zm);
    const unsigned int mc = mfaces[best].cell;
    ip.master_face.push_back(best);
    ip.master_unit.push_back(br);
    ip.master_unit.push_back(bs);
    Tensor<1, 3> xm, ar, as;
    for (const unsigned int b : mnodes)
    {
      const double N = fmst.shape_value(b, pm);
      const auto dN = fmst.shape_grad(b, pm); // unit-cell derivatives
      const unsigned int ln = master.local_node(mc, b);
      ip.master_nodes.push_back(master.block.cell_nodes[mc * master.block.nodes_per_cell + b]);
      ip.master_values.push_back(N);
      ip.master_dr.push_back(dN[0]);
      ip.master_ds.push_back(dN[1]);
      for (unsigned int d = 0; d < 3; ++d)
      {
        xm[d] += N * master.X[3 * ln + d];
        ar[d] += dN[0] * master.X[3 * ln + d];
        as[d] += dN[1] * master.X[3 * ln + d];
      }
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      ip.tangent_r.push_back(ar[d]);
      ip.tangent_s.push_back(as[d]);
      ip.g0.push_back(xm[d] - xs[d]);
    }
    for (unsigned int d = 0; d < 3; ++d)
      ip.offset.push_back(0); // set below, once the frame is known
    ip.slave_nodes.insert(ip.slave_nodes.end(), nodes.begin(), nodes.end());
    ip.slave_values.insert(ip.slave_values.end(), values.begin(), values.end());
    ip.weight.push_back(weight);
    return ip.n_points++;
  };

  const bool triangle = !sfaces.empty() && sfaces[0].corners.size() == 3;
  const bool nodal = quadrature == InterfaceQuadrature::nodal && !(triangle && slave.degree == 2);
  const unsigned int n_corners = triangle ? 3 : 4;
  // The vertex nodes come first in FE_Q and FE_WedgeP, so a face's first nodes are its
  // corners, in unit-face order (0,0) (1,0) (0,1) [(1,1)]; VTK wants a quad's corners
  // in cyclic order.
  const unsigned int vtk_order[4] = {0, 1, 3, 2};
  result.corners_per_face = n_corners;
  auto slave_node = [&](const LayerFace &f, unsigned int a)
  { return slave.block.cell_nodes[f.cell * slave.block.nodes_per_cell + a]; };
  for (const auto &sf : sfaces)
    for (unsigned int k = 0; k < n_corners; ++k)
      result.face_corners.push_back(slave_node(sf, snodes[triangle ? k : vtk_order[k]]));
  // The master faces by their nodes, for re-pairing.
  for (const unsigned int b : mnodes)
  {
    result.master_node_unit.push_back(fmst.get_unit_support_points()[b][0]);
    result.master_node_unit.push_back(fmst.get_unit_support_points()[b][1]);
  }
  result.master_degree = master.degree;
  for (const auto &mf : mfaces)
  {
    result.master_face_cells.push_back(mf.cell);
    for (const unsigned int b : mnodes)
      result.master_face_nodes.push_back(
          master.block.cell_nodes[mf.cell * master.block.nodes_per_cell + b]);
  }
  for (unsigned int f = 0; f < mfaces.size(); ++f)
    for (unsigned int b = 0; b < mnodes.size(); ++b)
      result.master_faces_of_node[result.master_face_nodes[f * mnodes.size() + b]].push_back(f);
  ip.triangle_faces = !mfaces.empty() && mfaces[0].corners.size() == 3;
  if (mid_surface)
    ip.slave_face_per_point = snodes.size();
  // The slave face through a point, for the mid-surface frame: its nodes and their
  // derivatives along the unit-face axes at the point's unit coordinates.
  auto add_slave_face = [&](const LayerFace &sf, const Point<3> &unit_point)
  {
    if (!mid_surface)
      return;
    Tensor<1, 3> br, bs;
    for (const unsigned int a : snodes)
    {
      const auto dN = fs.shape_grad(a, unit_point);
      const unsigned int ln = slave.local_node(sf.cell, a);
      ip.slave_face_nodes.push_back(slave_node(sf, a));
      ip.slave_face_dr.push_back(dN[0]);
      ip.slave_face_ds.push_back(dN[1]);
      for (unsigned int d = 0; d < 3; ++d)
      {
        br[d] += dN[0] * slave.X[3 * ln + d];
        bs[d] += dN[1] * slave.X[3 * ln + d];
      }
    }
    for (unsigned int d = 0; d < 3; ++d)
    {
      ip.slave_tangent_r.push_back(br[d]);
      ip.slave_tangent_s.push_back(bs[d]);
    }
  };

  // Quadrature points in unit-face coordinates (r, s) with weights: the face nodes
  // with Newton-Cotes / Gauss-Lobatto weights, or Gauss points.
  std::vector<Point<3>> unit;
  std::vector<double> unit_weight;
  if (nodal)
  {
    const auto pts = fs.get_unit_support_points();
    for (const unsigned int a : snodes)
    {
      unit.emplace_back(pts[a][0], pts[a][1], zs);
      auto w1 = [&](double x)
      { return slave.degree == 1 ? 0.5 : (std::abs(x - 0.5) < 1e-12 ? 4.0 / 6 : 1.0 / 6); };
      unit_weight.push_back(triangle ? 1.0 / 6 : w1(pts[a][0]) * w1(pts[a][1]));
    }
  }
  else
  {
    const Quadrature<2> q2 = triangle ? Quadrature<2>(QGaussSimplex<2>(slave.degree + 1))
                                      : Quadrature<2>(QGauss<2>(slave.degree + 1));
    for (unsigned int q = 0; q < q2.size(); ++q)
    {
      unit.emplace_back(q2.point(q)[0], q2.point(q)[1], zs);
      unit_weight.push_back(q2.weight(q));
    }
  }
  ip.slave_per_point = nodal ? 1 : snodes.size();
  FEValues<3> fv(slave.mapping(), fs, Quadrature<3>(unit),
                 update_values | update_jacobians | update_quadrature_points);
  auto area_weight = [&](unsigned int q)
  {
    const DerivativeForm<1, 3, 3> J = fv.jacobian(q);
    Tensor<1, 3> j0, j1;
    for (unsigned int d = 0; d < 3; ++d)
    {
      j0[d] = J[d][0];
      j1[d] = J[d][1];
    }
    return cross_product_3d(j0, j1).norm() * unit_weight[q];
  };

  result.face_offsets.push_back(0);
  if (nodal)
  {
    // Nodal weights summed over the faces that share a node, then one point per node.
    std::map<unsigned int, std::pair<double, Point<3>>> node_weight;
    std::vector<unsigned int> order;
    std::map<unsigned int, std::pair<const LayerFace *, unsigned int>> first_face;
    for (const auto &sf : sfaces)
    {
      fv.reinit(
          typename Triangulation<3>::active_cell_iterator(&slave.triangulation(), 0, sf.cell));
      for (unsigned int q = 0; q < unit.size(); ++q)
      {
        const unsigned int node = slave_node(sf, snodes[q]);
        auto [it, fresh] = node_weight.emplace(node, std::make_pair(0.0, fv.quadrature_point(q)));
        it->second.first += area_weight(q);
        if (fresh)
        {
          order.push_back(node);
          first_face[node] = {&sf, q};
        }
      }
    }
    std::map<unsigned int, unsigned int> point_of;
    for (const unsigned int node : order)
    {
      const auto &[w, x] = node_weight[node];
      const unsigned int p = pair_point(x, w, {node}, {1.0});
      if (p != numbers::invalid_unsigned_int)
      {
        point_of[node] = p;
        add_slave_face(*first_face[node].first, unit[first_face[node].second]);
      }
    }
    for (const auto &sf : sfaces)
    {
      for (const unsigned int a : snodes)
        if (const auto it = point_of.find(slave_node(sf, a)); it != point_of.end())
          result.face_points.push_back(it->second);
      result.face_offsets.push_back(result.face_points.size());
    }
  }
  else
    for (const auto &sf : sfaces)
    {
      fv.reinit(
          typename Triangulation<3>::active_cell_iterator(&slave.triangulation(), 0, sf.cell));
      std::vector<unsigned int> nodes;
      for (const unsigned int a : snodes)
        nodes.push_back(slave_node(sf, a));
      for (unsigned int q = 0; q < unit.size(); ++q)
      {
        std::vector<double> values;
        for (const unsigned int a : snodes)
          values.push_back(fv.shape_value(a, q));
        const unsigned int p = pair_point(fv.quadrature_point(q), area_weight(q), nodes, values);
        if (p != numbers::invalid_unsigned_int)
        {
          result.face_points.push_back(p);
          add_slave_face(sf, unit[q]);
        }
      }
      result.face_offsets.push_back(result.face_points.size());
    }

  // Plies paired flat have g0 = 0 up to round-off (1e-12 of the face size here).
  {
    double size = 0, largest = 0;
    for (const auto &f : mfaces)
      size = std::max(size, std::max(f.xmax - f.xmin, f.ymax - f.ymin));
    for (const double v : ip.g0)
      largest = std::max(largest, std::abs(v));
    if (largest <= 1e-12 * size)
    {
      std::fill(ip.g0.begin(), ip.g0.end(), 0.0);
      ip.separated = false;
    }
  }
  // The offset o = R_0^T g0: the gap of the reference configuration is zero.
  std::vector<double> zero(
      3 * (1 + std::max(*std::max_element(ip.slave_nodes.begin(), ip.slave_nodes.end()),
                        *std::max_element(ip.master_nodes.begin(), ip.master_nodes.end()))),
      0.0);
  const TiedLaw none{0, 0};
  if (ip.separated)
    for (unsigned int p = 0; p < ip.n_points; ++p)
    {
      // With separated false the kernel leaves the (zero) offset out anyway.
      const InterfacePointState st = interface_point_state(ip, none, p, zero.data());
      for (unsigned int d = 0; d < 3; ++d)
        ip.offset[3 * p + d] = st.gap[d];
    }
  return result;
}

bool
repair_point(const PairedInterface &pairing,
             InterfacePoints &ip,
             const unsigned int p,
             const double *X,
             const double *u,
             const bool fresh)
{
  using namespace dealii;
  const unsigned int nm = ip.master_per_point, ns = ip.slave_per_point;
  std::vector<double> N(nm), dNr(nm), dNs(nm);
  auto shape = [&](double r, double s)
  {
    face_shape(nm, pairing.master_node_unit.data(), pairing.master_degree, ip.triangle_faces, r, s,
               N.data(), dNr.data(), dNs.data());
  };
  Point<3> xs, Xs;
  for (unsigned int a = 0; a < ns; ++a)
  {
    const unsigned int node = ip.slave_nodes[p * ns + a];
    const double v = ip.slave_values[p * ns + a];
    for (unsigned int d = 0; d < 3; ++d)
    {
      Xs[d] += v * X[3 * node + d];
      xs[d] += v * (X[3 * node + d] + u[3 * node + d]);
    }
  }
  auto node_of = [&](unsigned int f, unsigned int b)
  { return pairing.master_face_nodes[f * nm + b]; };
  // Closest point of x_s on the current face f.
  std::vector<double> xyz(3 * nm);
  auto project_current = [&](unsigned int f, double &r, double &s, double &distance)
  {
    for (unsigned int b = 0; b < nm; ++b)
      for (unsigned int d = 0; d < 3; ++d)
      {
        const unsigned int node = node_of(f, b);
        xyz[3 * b + d] = X[3 * node + d] + u[3 * node + d];
      }
    return project_on_face(nm, pairing.master_node_unit.data(), pairing.master_degree,
                           ip.triangle_faces, xyz.data(), xs, r, s, distance);
  };
  // How far a foot lies outside its face, in unit-face coordinates.
  auto outside = [&](double r, double s)
  {
    if (ip.triangle_faces)
      return std::max({0.0, -r, -s, r + s - 1});
    return std::max({0.0, -r, r - 1, -s, s - 1});
  };
  // A foot up to a tenth of a face beyond the master ply's boundary still counts: at a
  // boundary the other ply shares (a symmetry plane, a clamped edge) a point that opens
  // or closes under a tilted face projects just outside it, and dropping its contact
  // lets the plies pass through each other until it comes back with a penetration of
  // stored energy out of nothing (doc/theory.md §4a). The same tenth as the slide check.
  constexpr double edge_tolerance = 0.1;
  unsigned int best = numbers::invalid_unsigned_int;
  double best_r = 0, best_s = 0, best_d = std::numeric_limits<double>::max(),
         best_out = std::numeric_limits<double>::max();
  auto consider = [&](unsigned int f)
  {
    double r, s, d;
    project_current(f, r, s, d);
    // Faces that hold the foot first (out = 0), the nearest of them; then the least outside.
    const double out = outside(r, s);
    if (out <= edge_tolerance && (out < best_out || (out == best_out && d < best_d)))
    {
      best = f;
      best_r = r;
      best_s = s;
      best_d = d;
      best_out = out;
    }
  };
  // The partner face first, then the faces sharing a node with it: a point slides a
  // fraction of a face per step, so it cannot have gone further.
  const unsigned int current = ip.master_face[p];
  consider(current);
  if (best_out > 0)
  {
    std::vector<unsigned int> near;
    for (unsigned int b = 0; b < nm; ++b)
      if (const auto it = pairing.master_faces_of_node.find(node_of(current, b));
          it != pairing.master_faces_of_node.end())
        near.insert(near.end(), it->second.begin(), it->second.end());
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (const unsigned int f : near)
      consider(f);
  }
  if (best == numbers::invalid_unsigned_int)
    return false;

  const TiedLaw none{0, 0};
  const InterfacePointState before = interface_point_state(ip, none, p, u);
  ip.separated = true;
  ip.master_face[p] = best;
  ip.master_unit[2 * p] = best_r;
  ip.master_unit[2 * p + 1] = best_s;
  Tensor<1, 3> Xm, Ar, As;
  shape(best_r, best_s);
  for (unsigned int b = 0; b < nm; ++b)
  {
    const unsigned int node = node_of(best, b);
    ip.master_nodes[p * nm + b] = node;
    ip.master_values[p * nm + b] = N[b];
    ip.master_dr[p * nm + b] = dNr[b];
    ip.master_ds[p * nm + b] = dNs[b];
    for (unsigned int d = 0; d < 3; ++d)
    {
      Xm[d] += N[b] * X[3 * node + d];
      Ar[d] += dNr[b] * X[3 * node + d];
      As[d] += dNs[b] * X[3 * node + d];
    }
  }
  for (unsigned int d = 0; d < 3; ++d)
  {
    ip.tangent_r[3 * p + d] = Ar[d];
    ip.tangent_s[3 * p + d] = As[d];
    ip.g0[3 * p + d] = Xm[d] - Xs[d];
    ip.offset[3 * p + d] = 0;
  }
  // The gap is continuous: the new pair's separation in its frame, less the old gap.
  const InterfacePointState after = interface_point_state(ip, none, p, u);
  for (unsigned int d = 0; d < 3; ++d)
    ip.offset[3 * p + d] = fresh ? (d == 0 ? 0.0 : after.gap[d]) : after.gap[d] - before.gap[d];
  return true;
}
} // namespace plydem
