#pragma once
// Cracks placed by hand for tests: the facets of a ply in a coordinate plane.
#include <plydem/fracture/crack_insertion.h>
#include <plydem/solver/model.h>

#include <cmath>
#include <vector>

namespace plydem::test
{
/// Facets of ply @p ply in the plane X[axis] = value: (cell, face) of the cells below it.
inline std::vector<CrackedFacet>
plane_facets(const Model &model, const unsigned int ply, const unsigned int axis,
             const double value, const CrackKind kind)
{
  const PlyMesh &m = model.plies[ply]->mesh;
  const unsigned int vpc = m.vertices_per_cell, nf = vpc == 8 ? 6 : 5;
  std::vector<CrackedFacet> result;
  for (unsigned int c = 0; c < m.n_cells(); ++c)
  {
    double centre = 0;
    for (unsigned int a = 0; a < vpc; ++a)
      centre += m.vertices[3 * m.cell_vertices[c * vpc + a] + axis] / vpc;
    if (centre > value)
      continue;
    for (unsigned int f = 0; f < nf; ++f)
    {
      bool on = true;
      for (const unsigned int a : face_vertices(vpc, f))
        on = on && std::abs(m.vertices[3 * m.cell_vertices[c * vpc + a] + axis] - value) < 1e-12;
      if (on)
        result.push_back({ply, c, f, kind, 0});
    }
  }
  return result;
}

} // namespace plydem::test
