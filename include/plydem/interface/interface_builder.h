#pragma once
/**
 * @file
 * Pairing of two adjacent plies: quadrature points of the interface faces of one ply
 * (the slave, the ply with more faces there) with their closest points on the other
 * ply's faces, in the reference configuration; and re-pairing in the current one.
 * Works for matching and non-matching in-plane meshes, hexahedra and wedges, degree 1
 * and 2, on plain face data (FaceLayer) without the element library.
 */
#include <plydem/interface/face_layer.h>
#include <plydem/interface/interface_kernel.h>

#include <unordered_map>

namespace plydem
{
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
  /// The nodes of the master faces ([f][b], global numbers, the element's face order),
  /// for re-pairing.
  std::vector<unsigned int> master_face_nodes;
  /// The master ply's cell of each master face.
  std::vector<unsigned int> master_face_cells;
  /// Unit-face coordinates of the master face's nodes ([b][2]) and their degree.
  std::vector<double> master_node_unit;
  unsigned int master_degree = 1;
  /// The master faces that hold each master node.
  std::unordered_map<unsigned int, std::vector<unsigned int>> master_faces_of_node;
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

/// Pairs the points of the @p slave faces with the @p master faces (the top faces of the
/// ply below and the bottom faces of the ply above, either way round); @p mid_surface:
/// store the slave faces for the mid-surface frame (debonding interfaces).
PairedInterface
pair_layers(const FaceLayer &slave,
            const FaceLayer &master,
            bool slave_is_below,
            InterfaceQuadrature quadrature,
            bool mid_surface);

/**
 * Re-pairs point @p p of @p pairing in the current configuration (displacements @p u,
 * reference coordinates @p X, 3 per global node): the slave point is projected on the
 * partner face, then on the faces that share a node with it (a point slides a fraction
 * of a face per step); the master nodes, shape values and derivatives, reference
 * tangents and g0 follow the new partner, and the offset is reset so that the local gap
 * does not jump. A foot up to a tenth of a face outside the master ply's boundary is
 * accepted (on the extended face), so that points on a boundary both plies share keep
 * their contact. Returns false (and changes nothing) when none holds the projection:
 * the point has slid past the edge of the master ply. @p fresh (a point coming back over
 * the master ply): the gap starts from the new pair's separation, tangential part zero;
 * a point that comes back penetrated starts at zero normal gap (its penetration kept as
 * an offset until it is open again), not with a contact force it did not build up.
 */
bool
repair_point(const PairedInterface &pairing,
             InterfacePoints &points,
             unsigned int p,
             const double *X,
             const double *u,
             bool fresh = false);
} // namespace plydem
