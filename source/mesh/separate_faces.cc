#include <plydem/mesh/laminate_mesh.h>

#include <deal.II/grid/reference_cell.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

namespace plydem
{
std::vector<unsigned int>
face_vertices(const unsigned int vertices_per_cell, const unsigned int f)
{
  const dealii::ReferenceCell cell =
      vertices_per_cell == 8 ? dealii::ReferenceCells::Hexahedron : dealii::ReferenceCells::Wedge;
  if (f >= cell.n_faces())
    throw std::invalid_argument("no face " + std::to_string(f) + " of this cell");
  std::vector<unsigned int> v(cell.face_reference_cell(f).n_vertices());
  for (unsigned int i = 0; i < v.size(); ++i)
    v[i] = cell.face_to_cell_vertices(f, i, 1); // 1: the standard orientation
  return v;
}

namespace
{
using FaceKey = std::vector<unsigned int>;

FaceKey
key_of(const PlyMesh &m, const unsigned int c, const unsigned int f)
{
  FaceKey k;
  for (const unsigned int v : face_vertices(m.vertices_per_cell, f))
    k.push_back(m.cell_vertices[std::size_t(c) * m.vertices_per_cell + v]);
  std::sort(k.begin(), k.end());
  return k;
}

unsigned int
find(std::vector<unsigned int> &parent, unsigned int i)
{
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}
} // namespace

SeparatedMesh
separate_faces(const PlyMesh &mesh,
               const std::vector<std::pair<unsigned int, unsigned int>> &faces)
{
  const unsigned int vpc = mesh.vertices_per_cell, nc = mesh.n_cells();
  const unsigned int nf = vpc == 8 ? 6 : 5;
  // Every interior face with its two cells.
  std::map<FaceKey, std::vector<std::pair<unsigned int, unsigned int>>> cells_of_face;
  for (unsigned int c = 0; c < nc; ++c)
    for (unsigned int f = 0; f < nf; ++f)
      cells_of_face[key_of(mesh, c, f)].push_back({c, f});
  SeparatedMesh result;
  std::set<FaceKey> cut;
  for (const auto &[c, f] : faces)
  {
    const FaceKey k = key_of(mesh, c, f);
    const auto &around = cells_of_face.at(k);
    if (around.size() != 2 || !cut.insert(k).second)
      continue;
    const auto other = around[0].first == c ? around[1] : around[0];
    result.faces.push_back({c, f, other.first, other.second});
  }
  // Around each vertex, unite the cells joined through an uncut face holding it.
  std::vector<std::vector<unsigned int>> cells_of_vertex(mesh.n_vertices());
  for (unsigned int c = 0; c < nc; ++c)
    for (unsigned int a = 0; a < vpc; ++a)
      cells_of_vertex[mesh.cell_vertices[std::size_t(c) * vpc + a]].push_back(c);
  result.mesh = mesh;
  std::vector<unsigned int> parent(nc);
  std::iota(parent.begin(), parent.end(), 0u);
  for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
  {
    const auto &around = cells_of_vertex[v];
    if (around.size() < 2)
      continue;
    for (const unsigned int c : around)
      parent[c] = c;
    for (const unsigned int c : around)
      for (unsigned int f = 0; f < nf; ++f)
      {
        const FaceKey k = key_of(mesh, c, f);
        if (!std::binary_search(k.begin(), k.end(), v) || cut.count(k))
          continue;
        for (const auto &[d, g] : cells_of_face[k])
          if (d != c)
            parent[find(parent, d)] = find(parent, c);
      }
    // The group of the first cell keeps v; every other group gets a copy.
    std::map<unsigned int, unsigned int> vertex_of_group;
    for (const unsigned int c : around)
    {
      const unsigned int g = find(parent, c);
      auto it = vertex_of_group.find(g);
      if (it == vertex_of_group.end())
      {
        unsigned int nv = v;
        if (!vertex_of_group.empty())
        {
          nv = result.mesh.n_vertices();
          result.mesh.vertices.insert(result.mesh.vertices.end(), &mesh.vertices[3 * v],
                                      &mesh.vertices[3 * v] + 3);
        }
        it = vertex_of_group.emplace(g, nv).first;
      }
      for (unsigned int a = 0; a < vpc; ++a)
        if (mesh.cell_vertices[std::size_t(c) * vpc + a] == v)
          result.mesh.cell_vertices[std::size_t(c) * vpc + a] = it->second;
    }
  }
  return result;
}
} // namespace plydem
