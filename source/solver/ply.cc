#include <plydem/mesh/laminate_mesh.h>
#include <plydem/solver/ply.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/fe_wedge_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/tria.h>

#include <Eigen/Dense>

#include <cmath>
#include <unordered_map>

namespace plydem
{
struct Ply::Impl
{
  dealii::Triangulation<3, 3> tria;
  std::unique_ptr<dealii::FiniteElement<3, 3>> fe_scalar, fe;
  std::unique_ptr<dealii::Mapping<3, 3>> mapping;
  dealii::DoFHandler<3, 3> dof_handler;
};

namespace
{
/**
 * Largest eigenvalue of M^-1 K for one cell (lumped M, linear elastic K at the
 * reference configuration), by power iteration on M^-1/2 K M^-1/2. By Irons' theorem
 * the largest element eigenvalue bounds the assembled one.
 */
double
element_max_eigenvalue(const ElementBlock &b,
                       const unsigned int geo,
                       const std::vector<double> &element_mass)
{
  const unsigned int npc = b.nodes_per_cell, nq = b.n_qp, n = 3 * npc;
  const double *G = &b.gradients[static_cast<std::size_t>(geo) * npc * 3 * nq];
  const double *W = &b.jxw[static_cast<std::size_t>(geo) * nq];
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  Eigen::Matrix<double, 6, 6> C;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      C(i, j) = b.C[6 * i + j];
  for (unsigned int q = 0; q < nq; ++q)
  {
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, n);
    for (unsigned int a = 0; a < npc; ++a)
    {
      const double dx = G[(a * 3 + 0) * nq + q], dy = G[(a * 3 + 1) * nq + q],
                   dz = G[(a * 3 + 2) * nq + q];
      B(0, 3 * a) = dx;
      B(1, 3 * a + 1) = dy;
      B(2, 3 * a + 2) = dz;
      B(3, 3 * a + 1) = dz;
      B(3, 3 * a + 2) = dy;
      B(4, 3 * a + 0) = dz;
      B(4, 3 * a + 2) = dx;
      B(5, 3 * a + 0) = dy;
      B(5, 3 * a + 1) = dx;
    }
    K += B.transpose() * C * B * W[q];
  }
  Eigen::VectorXd s(n);
  for (unsigned int a = 0; a < npc; ++a)
    for (unsigned int i = 0; i < 3; ++i)
      s(3 * a + i) = 1 / std::sqrt(element_mass[a]);
  const Eigen::MatrixXd A = s.asDiagonal() * K * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

/// Hash of a geometry table, quantised so that translated copies of a cell coincide.
std::size_t
table_hash(const double *g, const std::size_t n, const double scale)
{
  std::size_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i)
  {
    const long long k = std::llround(g[i] / scale * 1e8);
    h ^= static_cast<std::size_t>(k) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  }
  return h;
}
} // namespace

Ply::Ply(const Scene &scene, const unsigned int idx, const double bottom, const unsigned int offset)
    : index(idx), angle(scene.plies[idx].angle_degrees * M_PI / 180), z0(bottom),
      z1(bottom + scene.plies[idx].thickness),
      material(scene.materials.at(scene.plies[idx].material)), degree(scene.mesh.degree),
      node_offset(offset), impl(std::make_unique<Impl>())
{
  using namespace dealii;
  make_ply_mesh(scene, idx, z0, impl->tria);
  const bool hex = scene.mesh.cell_type == CellType::hexahedron;
  if (hex)
  {
    impl->fe_scalar = std::make_unique<FE_Q<3>>(degree);
    impl->mapping = std::make_unique<MappingQ<3>>(1);
  }
  else
  {
    impl->fe_scalar = std::make_unique<FE_WedgeP<3>>(degree);
    impl->mapping = std::make_unique<MappingFE<3>>(FE_WedgeP<3>(1));
  }
  impl->fe = std::make_unique<FESystem<3>>(*impl->fe_scalar, 3);
  impl->dof_handler.reinit(impl->tria);
  impl->dof_handler.distribute_dofs(*impl->fe);
  const FiniteElement<3> &fs = *impl->fe_scalar;
  const Mapping<3> &mp = *impl->mapping;

  const Quadrature<3> quadrature =
      hex ? Quadrature<3>(QGauss<3>(degree + 1)) : Quadrature<3>(QGaussWedge<3>(degree + 1));
  // Row-sum lumping is exact nodal quadrature for degree 1; for degree-2 hexahedra
  // Gauss-Lobatto points are the nodes, so the same sum gives positive nodal masses.
  // Degree-2 wedges take the diagonal scaling of Hinton, Rock & Zienkiewicz (HRZ),
  // since their row sums vanish at the vertices.
  const bool hrz = !hex && degree == 2;
  const Quadrature<3> mass_quadrature =
      (hex && degree == 2) ? Quadrature<3>(QGaussLobatto<3>(3)) : quadrature;

  const unsigned int npc = fs.n_dofs_per_cell(), nq = quadrature.size();
  n_nodes = impl->dof_handler.n_dofs() / 3;
  block.nodes_per_cell = npc;
  block.n_qp = nq;
  block.n_cells = impl->tria.n_active_cells();
  block.C = rotate_about_z(ply_stiffness(material), angle);
  // The element kernel relies on the monoclinic structure of a stiffness rotated about
  // z: no coupling between the components 11 22 33 12 and 23 13.
  for (const unsigned int I : {0u, 1u, 2u, 5u})
    for (const unsigned int J : {3u, 4u})
    {
      AssertThrow(std::abs(block.C[6 * I + J]) <= 1e-12 * block.C[0], ExcInternalError());
      block.C[6 * I + J] = block.C[6 * J + I] = 0;
    }
  block.cell_nodes.resize(static_cast<std::size_t>(block.n_cells) * npc);
  block.cell_geometry.resize(block.n_cells);
  X.assign(3 * n_nodes, 0);
  mass.assign(n_nodes, 0);

  FEValues<3> fv(mp, fs, quadrature, update_gradients | update_JxW_values);
  FEValues<3> fm(mp, fs, mass_quadrature, update_values | update_JxW_values);
  FEValues<3> fx(mp, fs, Quadrature<3>(fs.get_unit_support_points()), update_quadrature_points);
  std::vector<types::global_dof_index> dofs(impl->fe->n_dofs_per_cell());
  std::vector<double> table(npc * 3 * nq);
  std::unordered_multimap<std::size_t, unsigned int> known;
  std::vector<std::vector<double>> geometry_mass;
  std::vector<double> me(npc);
  double scale = 0;

  for (const auto &cell : impl->dof_handler.active_cell_iterators())
  {
    const unsigned int c = cell->active_cell_index();
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i)
    {
      const auto [comp, base] = impl->fe->system_to_component_index(i);
      if (comp == 0)
        block.cell_nodes[static_cast<std::size_t>(c) * npc + base] = dofs[i] / 3 + node_offset;
      // The solver stores a node's three components consecutively.
      AssertThrow(dofs[i] % 3 == comp, ExcInternalError());
    }
    fx.reinit(cell);
    for (unsigned int a = 0; a < npc; ++a)
      for (unsigned int d = 0; d < 3; ++d)
        X[3 * local_node(c, a) + d] = fx.quadrature_point(a)[d];

    fm.reinit(cell);
    for (unsigned int a = 0; a < npc; ++a)
    {
      me[a] = 0;
      for (unsigned int q = 0; q < mass_quadrature.size(); ++q)
        me[a] += material.density *
                 (hrz ? fm.shape_value(a, q) * fm.shape_value(a, q) : fm.shape_value(a, q)) *
                 fm.JxW(q);
    }
    if (hrz)
    {
      double volume = 0, diagonal = 0;
      for (unsigned int q = 0; q < mass_quadrature.size(); ++q)
        volume += fm.JxW(q);
      for (unsigned int a = 0; a < npc; ++a)
        diagonal += me[a];
      for (unsigned int a = 0; a < npc; ++a)
        me[a] *= material.density * volume / diagonal;
    }
    for (unsigned int a = 0; a < npc; ++a)
    {
      Assert(me[a] > 0, ExcInternalError());
      mass[local_node(c, a)] += me[a];
    }

    fv.reinit(cell);
    for (unsigned int a = 0; a < npc; ++a)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int q = 0; q < nq; ++q)
          table[(a * 3 + j) * nq + q] = fv.shape_grad(a, q)[j];
    if (scale == 0)
      for (const double g : table)
        scale = std::max(scale, std::abs(g));
    const std::size_t h = table_hash(table.data(), table.size(), scale);
    unsigned int geo = numbers::invalid_unsigned_int;
    for (auto [it, e] = known.equal_range(h); it != e && geo == numbers::invalid_unsigned_int; ++it)
    {
      const double *g = &block.gradients[static_cast<std::size_t>(it->second) * table.size()];
      const double *w = &block.jxw[static_cast<std::size_t>(it->second) * nq];
      bool same = true;
      for (std::size_t i = 0; i < table.size() && same; ++i)
        same = std::abs(g[i] - table[i]) <= 1e-12 * scale;
      for (unsigned int q = 0; q < nq && same; ++q)
        same = std::abs(w[q] - fv.JxW(q)) <= 1e-12 * std::abs(fv.JxW(q));
      for (unsigned int a = 0; a < npc && same; ++a)
        same = std::abs(geometry_mass[it->second][a] - me[a]) <= 1e-12 * me[a];
      if (same)
        geo = it->second;
    }
    if (geo == numbers::invalid_unsigned_int)
    {
      geo = static_cast<unsigned int>(geometry_mass.size());
      known.emplace(h, geo);
      block.gradients.insert(block.gradients.end(), table.begin(), table.end());
      for (unsigned int q = 0; q < nq; ++q)
        block.jxw.push_back(fv.JxW(q));
      geometry_mass.push_back(me);
    }
    block.cell_geometry[c] = geo;
  }
  if (scene.plasticity.enabled && material.strengths.set())
  {
    const auto &ps = scene.plasticity;
    plastic = std::make_unique<PlasticState>();
    plastic->model =
        make_hoffman_model(ply_stiffness(material), material.strengths, angle, ps.hardening,
                           ps.tolerance, ps.max_iterations, ps.max_substeps, material.name.c_str());
    plastic->plastic_strain.assign(static_cast<std::size_t>(block.n_cells) * nq * 6, 0.0);
    plastic->kappa.assign(static_cast<std::size_t>(block.n_cells) * nq, 0.0);
    plastic->yielded.assign(block.n_cells, 0);
    block.plastic = plastic.get();
  }

  // Stable step per geometry, then the smallest over the cells.
  std::vector<double> geometry_dt(geometry_mass.size());
  for (unsigned int g = 0; g < geometry_mass.size(); ++g)
    geometry_dt[g] = 2 / std::sqrt(element_max_eigenvalue(block, g, geometry_mass[g]));
  dt_element = std::numeric_limits<double>::max();
  for (unsigned int c = 0; c < block.n_cells; ++c)
    if (geometry_dt[block.cell_geometry[c]] < dt_element)
    {
      dt_element = geometry_dt[block.cell_geometry[c]];
      dt_cell = c;
    }
}

Ply::~Ply() = default;

const dealii::Triangulation<3, 3> &
Ply::triangulation() const
{
  return impl->tria;
}
const dealii::DoFHandler<3, 3> &
Ply::dof_handler() const
{
  return impl->dof_handler;
}
const dealii::FiniteElement<3, 3> &
Ply::scalar_element() const
{
  return *impl->fe_scalar;
}
const dealii::Mapping<3, 3> &
Ply::mapping() const
{
  return *impl->mapping;
}
} // namespace plydem
