#pragma once
/**
 * @file
 * One side of a ply (its top or bottom cell faces) as the pairing sees it: the faces'
 * nodes, their reference positions and the face's Lagrange space. Plain data: the ply
 * builds it (solver/), the pairing reads it (interface/), so a rebuilt ply — or, in a
 * distributed run, a ghosted one — is paired by the same code.
 */
#include <vector>

namespace plydem
{
struct FaceLayer
{
  unsigned int ply = 0;
  unsigned int degree = 1;
  bool triangles = false;       ///< triangular faces (wedges), else quadrilaterals
  unsigned int nodes_per_face = 0;
  /// Unit-face coordinates of the face's nodes ([b][2]), corners first in the order
  /// (0,0) (1,0) (0,1) [(1,1)].
  std::vector<double> node_unit;
  std::vector<unsigned int> cells; ///< [f] the ply's cell of face f
  std::vector<unsigned int> nodes; ///< [f][b] global node numbers
  std::vector<double> X;           ///< [f][b][3] reference positions
  /// A Gauss rule of the face with degree + 1 points per direction: unit coordinates
  /// ([q][2]) and weights (unit face).
  std::vector<double> gauss_unit, gauss_weight;

  unsigned int
  n_faces() const
  {
    return static_cast<unsigned int>(cells.size());
  }
  unsigned int
  n_corners() const
  {
    return triangles ? 3 : 4;
  }
  const double *
  position(const unsigned int f, const unsigned int b) const
  {
    return &X[3 * (static_cast<std::size_t>(f) * nodes_per_face + b)];
  }
  unsigned int
  node(const unsigned int f, const unsigned int b) const
  {
    return nodes[static_cast<std::size_t>(f) * nodes_per_face + b];
  }
};
} // namespace plydem
