#pragma once
/**
 * @file
 * The faces of a crack inside one ply as an interface: after a rebuild has duplicated
 * the vertices of a set of facets (mesh/laminate_mesh.h, separate_faces), each facet's
 * two coincident faces are joined point by point, one point at every corner of the
 * side-a face (nodal quadrature, as the ply interfaces), paired with its twin on the
 * side-b face. Every point keeps the faces it was made from, so the frame turns with
 * the faces and a point that slides is re-paired like a ply-interface point: the same
 * kernel, laws, contact and friction (interface/interface_kernel.h).
 *
 * Points are numbered facet by facet, corner by corner, so that appending facets
 * (a crack that grows) keeps the numbers, and so the history, of the old points.
 */
#include <plydem/interface/interface_builder.h>
#include <plydem/mesh/laminate_mesh.h>

#include <vector>

namespace plydem
{
/// One ply's cells as the crack pairing needs them (plain data).
struct CellNodes
{
  unsigned int vertices_per_cell = 8;
  const unsigned int *cell_nodes = nullptr; ///< [cell][a] global node numbers
  const double *X = nullptr;                ///< reference positions, 3 per global node
};

/**
 * Pairs the facets @p facets of ply @p ply (side a: cell_a, face_a; side b: its twin
 * face) for a debonding law with the mid-surface frame. The frame's normal points from
 * side a to side b. All facets must have the same number of corners (quadrilaterals
 * or triangles) and degree-1 faces; throws ExcMessage otherwise, or when a corner has
 * no twin at its position.
 */
PairedInterface
pair_crack_faces(unsigned int ply, const CellNodes &cells, const std::vector<FacePair> &facets);

/// The number of corners of face @p f of a cell with @p vertices_per_cell vertices.
unsigned int
corners_of_face(unsigned int vertices_per_cell, unsigned int f);
} // namespace plydem
