#pragma once
/**
 * @file
 * One ply as a deformable body: its triangulation, DoFHandler and vector Lagrange
 * space (FE_Q on hexahedra, FE_WedgeP on wedges), the lumped mass, and what the
 * explicit step needs of its cells, precomputed once in the reference configuration.
 */
#include <plydem/interface/face_layer.h>
#include <plydem/mesh/laminate_mesh.h>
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
  /// Builds ply @p index of @p scene with its bottom at @p z0 on @p mesh (the generated
  /// mesh, or a rebuilt one); its nodes are numbered node_offset, node_offset + 1, ...
  /// in the model.
  Ply(const Scene &scene, unsigned int index, double z0, PlyMesh mesh, unsigned int node_offset);
  ~Ply();

  /// Renumbers the ply's nodes from @p offset (another ply before it has grown).
  void
  set_node_offset(unsigned int offset);


  unsigned int index;
  double angle; ///< radians
  double z0, z1;
  OrthotropicMaterial material;
  unsigned int degree;
  /// The mesh this ply was built on.
  PlyMesh mesh;
  /// The mesh has been rebuilt at run time (it is no longer the scene's).
  bool rebuilt = false;

  /// Cells as the kernel sees them (global node numbers: local node + node_offset).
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

  /// Hoffman plasticity of the ply, or null for an elastic ply (block.hoffman points here).
  std::unique_ptr<HoffmanModel> hoffman;
  /// The plastic state of a ply that has not yielded (empty for an elastic ply).
  PlasticState
  initial_plastic_state() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl;
  /// Per distinct cell geometry: the lumped masses of its nodes.
  std::vector<std::vector<double>> geometry_mass;

  void
  make_space(const Scene &scene);
  void
  build_cell_tables();
  void
  make_plasticity(const Scene &scene);
  void
  compute_stable_step();
};
/// The top (@p top) or bottom faces of @p ply as the pairing sees them.
FaceLayer
face_layer(const Ply &ply, bool top);
} // namespace plydem
