#pragma once
/**
 * @file
 * One ply as a deformable body: its triangulation, DoFHandler and vector Lagrange
 * space (FE_Q on hexahedra, FE_WedgeP on wedges), the lumped mass, and what the
 * explicit step needs of its cells, precomputed once in the reference configuration.
 */
#include <plydem/scene/scene.h>
#include <plydem/solver/element_kernel.h>

#include <memory>
#include <string>
#include <vector>

namespace dealii
{
template <int dim, int spacedim> class Triangulation;
template <int dim, int spacedim> class DoFHandler;
template <int dim, int spacedim> class FiniteElement;
template <int dim, int spacedim> class Mapping;
} // namespace dealii

namespace plydem
{
class Ply
{
public:
  /// Builds ply @p index of @p scene with its bottom at @p z0; its nodes are numbered
  /// node_offset, node_offset + 1, ... in the model.
  Ply(const Scene &scene, unsigned int index, double z0, unsigned int node_offset);
  ~Ply();

  unsigned int index;
  double angle; ///< radians
  double z0, z1;
  OrthotropicMaterial material;
  unsigned int degree;

  /// Cells as the kernel sees them (global node numbers).
  ElementBlock block;

  unsigned int node_offset = 0, n_nodes = 0;
  /// Reference positions (3 per node) and lumped masses of this ply's nodes.
  std::vector<double> X, mass;
  /// Local node of every (cell, local node) — block.cell_nodes minus node_offset.
  unsigned int
  local_node(unsigned int cell, unsigned int a) const
  {
    return block.cell_nodes[cell * block.nodes_per_cell + a] - node_offset;
  }

  /// Element stable step: 2 / sqrt(largest eigenvalue of M_e^-1 K_e) over the cells
  /// (Irons' bound), and the cell that gives it.
  double dt_element = 0;
  unsigned int dt_cell = 0;
  unsigned int
  n_geometries() const
  {
    return static_cast<unsigned int>(block.jxw.size() / block.n_qp);
  }

  const dealii::Triangulation<3, 3> &
  triangulation() const;
  const dealii::DoFHandler<3, 3> &
  dof_handler() const;
  /// The scalar element whose shape functions are the cells' local nodes.
  const dealii::FiniteElement<3, 3> &
  scalar_element() const;
  const dealii::Mapping<3, 3> &
  mapping() const;

  /// Hoffman plasticity state, or null for an elastic ply (block.plastic points here).
  std::unique_ptr<PlasticState> plastic;

private:
  struct Impl;
  std::unique_ptr<Impl> impl;
};
} // namespace plydem
