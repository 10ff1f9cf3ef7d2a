#include <plydem/interface/crack_tie.h>
#include <plydem/solver/ply.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/hp/q_collection.h>

#include <cmath>
#include <map>

namespace plydem
{
namespace
{
using dealii::Tensor;

/// Scalar-element dofs (= local nodes) of face @p f of a cell.
std::vector<unsigned int>
face_dofs(const dealii::FiniteElement<3> &fe, const unsigned int f)
{
  std::vector<unsigned int> d(fe.n_dofs_per_face(f));
  for (unsigned int i = 0; i < d.size(); ++i)
    d[i] = fe.face_to_cell_index(i, f);
  return d;
}

/// Two unit tangents t1, t2 with t1 x t2 = n.
void
tangents_of(const Tensor<1, 3> &n, Tensor<1, 3> &t1, Tensor<1, 3> &t2)
{
  Tensor<1, 3> e;
  e[std::abs(n[0]) < 0.9 ? 0 : 1] = 1;
  t1 = e - (e * n) * n;
  t1 /= t1.norm();
  t2 = dealii::cross_product_3d(n, t1);
}
/// A new point joining node @p na to its twin @p nb in the frame of the face normal @p n.
void
add_point(InterfacePoints &ip, const unsigned int na, const unsigned int nb, const Tensor<1, 3> &n)
{
  ++ip.n_points;
  ip.slave_nodes.push_back(na);
  ip.slave_values.push_back(1);
  ip.master_nodes.push_back(nb);
  ip.master_values.push_back(1);
  ip.master_dr.push_back(0);
  ip.master_ds.push_back(0);
  Tensor<1, 3> t1, t2;
  tangents_of(n, t1, t2);
  for (unsigned int d = 0; d < 3; ++d)
  {
    ip.tangent_r.push_back(t1[d]);
    ip.tangent_s.push_back(t2[d]);
    ip.g0.push_back(0);
    ip.offset.push_back(0);
  }
  ip.weight.push_back(0);
  ip.master_face.push_back(0);
  ip.master_unit.insert(ip.master_unit.end(), {0.0, 0.0});
}
} // namespace

PairedInterface
tie_faces(const Ply &ply, const std::vector<FacePair> &pairs)
{
  using namespace dealii;
  PairedInterface result;
  result.below = result.above = ply.index;
  result.slave_is_below = true;
  auto &ip = result.points;
  ip.slave_per_point = ip.master_per_point = 1;
  ip.normal_sign = 1;
  ip.separated = false;
  const FiniteElement<3> &fe = ply.scalar_element();
  hp::QCollection<2> q;
  for (unsigned int f = 0; f < fe.reference_cell().n_faces(); ++f)
    if (fe.reference_cell().face_reference_cell(f).is_simplex())
      q.push_back(QGaussSimplex<2>(ply.degree + 1));
    else
      q.push_back(QGauss<2>(ply.degree + 1));
  FEFaceValues<3> fv(ply.mapping(), fe, q, update_values | update_JxW_values | update_normal_vectors);
  const auto &b = ply.block;
  const auto node = [&](unsigned int cell, unsigned int a)
  { return b.cell_nodes[static_cast<std::size_t>(cell) * b.nodes_per_cell + a]; };
  const auto X = [&](unsigned int n) { return &ply.X[3 * (n - ply.node_offset)]; };
  std::map<unsigned int, unsigned int> point_of; // node of side a -> point
  for (const FacePair &fp : pairs)
  {
    const auto da = face_dofs(fe, fp.face_a), db = face_dofs(fe, fp.face_b);
    AssertThrow(da.size() == db.size(), ExcMessage("tied faces of different shapes"));
    const unsigned int corners = fe.reference_cell().face_reference_cell(fp.face_a).n_vertices();
    if (result.corners_per_face == 0)
      result.corners_per_face = corners;
    AssertThrow(corners == result.corners_per_face, ExcMessage("tied faces of different shapes"));
    const typename Triangulation<3>::active_cell_iterator cell(&ply.triangulation(), 0, fp.cell_a);
    fv.reinit(cell, fp.face_a);
    // The face size sets the tolerance of "the same position".
    const double h = cell->face(fp.face_a)->diameter();
    for (unsigned int i = 0; i < da.size(); ++i)
    {
      const unsigned int na = node(fp.cell_a, da[i]);
      unsigned int nb = numbers::invalid_unsigned_int;
      for (const unsigned int j : db)
        if (std::hypot(X(na)[0] - X(node(fp.cell_b, j))[0], X(na)[1] - X(node(fp.cell_b, j))[1],
                       X(na)[2] - X(node(fp.cell_b, j))[2]) <= 1e-9 * h)
          nb = node(fp.cell_b, j);
      AssertThrow(nb != numbers::invalid_unsigned_int,
                  ExcMessage("a node of a tied face has no twin on the partner face"));
      // A node the rebuild kept shared (a crack front inside the ply) is joined already.
      if (nb == na)
        continue;
      double w = 0;
      for (unsigned int qp = 0; qp < fv.n_quadrature_points; ++qp)
        w += fv.shape_value(da[i], qp) * fv.JxW(qp);
      auto [it, fresh] = point_of.emplace(na, ip.n_points);
      if (fresh)
        add_point(ip, na, nb, fv.normal_vector(0));
      ip.weight[it->second] += w;
      result.face_points.push_back(it->second);
    }
    if (result.face_offsets.empty())
      result.face_offsets.push_back(0);
    result.face_offsets.push_back(result.face_points.size());
    // VTK corner order: deal.II's quadrilateral vertices are lexicographic.
    const unsigned int vtk_quad[4] = {0, 1, 3, 2};
    for (unsigned int v = 0; v < corners; ++v)
      result.face_corners.push_back(node(fp.cell_a, da[corners == 4 ? vtk_quad[v] : v]));
  }
  share_rows(ip, row_tolerance);
  return result;
}
} // namespace plydem
