#pragma once
/**
 * @file
 * Unstructured ply meshes: an in-plane mesh read from a Gmsh file (triangles or
 * quadrilaterals in the x-y plane, through deal.II's GridIn) and extruded through a
 * ply's thickness into wedges or hexahedra, with each cell's local third axis up so
 * that the ply's top and bottom faces are its interface faces, as for generated meshes.
 */
#include <plydem/mesh/laminate_mesh.h>

#include <string>

namespace dealii
{
template <int dim, int spacedim> class Triangulation;
}

namespace plydem
{
/// The part of the plan a ply mesh covers: [x0, x0 + lx] x [y0, y0 + ly].
struct PlanBox
{
  double x0 = 0, y0 = 0, lx = 0, ly = 0;
};

/**
 * The in-plane mesh of @p file extruded from @p z0 through @p thickness in @p layers
 * cells. Cells must all be triangles (wedges) or all quadrilaterals (hexahedra); a cell
 * listed clockwise is turned round; a degenerate cell (area below 1e-10 of the mesh's
 * mean), a cell shape other than the scene's @p cell_type, or a mesh outside
 * [0, Lx] x [0, Ly] throws InputError naming the scene, @p entry and the cell.
 */
PlyMesh
extrude_plane_mesh(const std::string &file,
                   const std::string &scene_file,
                   const std::string &entry,
                   CellType cell_type,
                   double length_x,
                   double length_y,
                   double z0,
                   double thickness,
                   unsigned int layers);

/**
 * The in-plane mesh @p tria extruded as extrude_plane_mesh() does, after the same
 * checks: inside and covering @p plan, cells of the shape @p cell_type asks for, no
 * degenerate or non-convex cell, no coincident vertices; @p what names the mesh in
 * messages.
 */
PlyMesh
extrude_plane_triangulation(const dealii::Triangulation<2, 2> &tria,
                            const std::string &what,
                            CellType cell_type,
                            const PlanBox &plan,
                            double z0,
                            double thickness,
                            unsigned int layers);
} // namespace plydem
