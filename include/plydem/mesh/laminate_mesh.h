#pragma once
/**
 * @file
 * Per-ply mesh generation: a box [0, Lx] x [0, Ly] x [z0, z1] of hexahedra, or of
 * wedges from splitting each hexahedron along an in-plane diagonal, optionally graded
 * in-plane. Every cell's local third axis points up through the thickness, so the
 * faces at unit-cell z = 0 and z = 1 of the bottom and top cell layers are the ply's
 * interface faces.
 */
#include <plydem/scene/scene.h>

#include <vector>

namespace dealii
{
template <int dim, int spacedim> class Triangulation;
}

namespace plydem
{
/// Node coordinates of n cells on [0, length], graded towards x0 with exponent p
/// when @p graded (cells on each side of x0 in proportion to its length).
std::vector<double>
graded_coordinates(double length, unsigned int n, double x0, double exponent, bool graded);

/**
 * A ply's mesh as plain data, what deal.II's Triangulation::create_triangulation takes:
 * vertex coordinates and each cell's vertices in deal.II's order. This is what a
 * rebuild changes (crack insertion duplicates vertices) and what a checkpoint stores.
 */
struct PlyMesh
{
  std::vector<double> vertices;            ///< 3 per vertex
  std::vector<unsigned int> cell_vertices; ///< vertices_per_cell per cell
  unsigned int vertices_per_cell = 8;      ///< 8 hexahedra, 6 wedges

  unsigned int
  n_vertices() const
  {
    return static_cast<unsigned int>(vertices.size() / 3);
  }
  unsigned int
  n_cells() const
  {
    return static_cast<unsigned int>(cell_vertices.size() / vertices_per_cell);
  }
};

/// The generated mesh of ply @p ply of @p scene, whose bottom is at height @p z0.
PlyMesh
make_ply_mesh(const Scene &scene, unsigned int ply, double z0);

/// Fills @p tria from @p mesh; its cells keep the order and vertex order of @p mesh.
void
create_triangulation(const PlyMesh &mesh, dealii::Triangulation<3, 3> &tria);
} // namespace plydem
