#pragma once
/**
 * @file
 * Fibre-aligned in-plane meshes of off-axis plies (doc/theory.md §8f). Crack insertion
 * opens only cell faces along a ply's fibres or across them (§8d); the laminate grid
 * has such faces in 0° and 90° plies only. A fibre-aligned mesh is a lattice of
 * rectangles with sides along and across the fibres, graded towards a point, cut into
 * the plan by Gmsh (OpenCASCADE): inside the plan the cells are the lattice's
 * rectangles (split into two triangles for wedges, into four quadrilaterals for
 * hexahedra); the lattice points within half a cell of the outline are left out, where
 * they would make slivers, and the pieces there, between the fibre lines carried on to
 * the outline, are meshed freely. Plies meet their neighbours through non-matching
 * interfaces.
 */
#include <plydem/mesh/plane_mesh.h>

#include <array>

namespace plydem
{
/// What a fibre-aligned in-plane mesh is made from.
struct FibreMeshSpec
{
  double angle = 0; ///< fibre direction from the x axis, rad
  PlanBox plan;
  /// The lattice is graded towards this point with exponent @p exponent (1: uniform).
  std::array<double, 2> point = {{0, 0}};
  double exponent = 1;
  /// Size of the smallest cells (at @p point), along and across the fibres.
  double cell_size = 0;
  CellType cell_type = CellType::hexahedron;
};

/**
 * Fills the empty @p tria with the fibre-aligned mesh of @p spec, generated through the
 * Gmsh API (one thread, so that the mesh is the same on every run and every rank).
 * Throws InputError naming @p what when Gmsh fails or the mesh would exceed
 * @p max_cells.
 */
void
make_fibre_aligned_plane_mesh(const FibreMeshSpec &spec,
                              const std::string &what,
                              double max_cells,
                              dealii::Triangulation<2, 2> &tria);

/// The nodes along one side of a lattice axis, from 0 to @p length: the first cell of
/// size @p h, graded with exponent @p p as the laminate grid is (x = L s^p).
std::vector<double>
graded_side(double length, double h, double p);
} // namespace plydem
