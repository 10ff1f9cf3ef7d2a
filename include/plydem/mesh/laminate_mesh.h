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

/// Builds the mesh of ply @p ply of @p scene, whose bottom is at height @p z0.
void
make_ply_mesh(const Scene &scene, unsigned int ply, double z0, dealii::Triangulation<3, 3> &tria);
} // namespace plydem
