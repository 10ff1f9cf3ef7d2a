#pragma once
/**
 * @file
 * Pairing of two adjacent plies: quadrature points of the interface faces of one ply
 * (the slave, the ply with more faces there) with their closest points on the other
 * ply's faces, in the reference configuration. Works for matching and non-matching
 * in-plane meshes, hexahedra and wedges, degree 1 and 2.
 */
#include <plydem/interface/interface_kernel.h>

namespace plydem
{
class Ply;

struct PairedInterface
{
  unsigned int below = 0, above = 0; ///< ply indices
  bool slave_is_below = true;
  InterfacePoints points;
  /// Points of the slave face whose projection fell outside every master face.
  unsigned int n_unpaired = 0;
  /// For output: corner nodes of each slave face (3 or 4, VTK order), and the points
  /// of each face (CSR: face f has points face_points[face_offsets[f] .. [f+1])).
  unsigned int corners_per_face = 0;
  std::vector<unsigned int> face_corners, face_offsets, face_points;
};

/// How the interface integral over the slave faces is evaluated.
enum class InterfaceQuadrature
{
  /// Newton-Cotes/Gauss-Lobatto points at the slave face nodes, merged node by node:
  /// no spurious traction oscillations (Schellekens & de Borst 1993) and a quarter of
  /// the points of Gauss on degree-1 faces. Degree-2 triangles fall back to Gauss
  /// since their nodal rule has zero vertex weights.
  nodal,
  gauss
};

/// Pairs the top faces of @p below with the bottom faces of @p above.
PairedInterface
pair_plies(const Ply &below, const Ply &above, InterfaceQuadrature quadrature);
} // namespace plydem
