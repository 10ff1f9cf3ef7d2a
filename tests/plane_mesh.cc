// Unstructured ply meshes from Gmsh (mesh/plane_mesh.h), prm/meshes/quarter_plate*.msh:
// the patch test on a [30/-30] plate whose plies have different unstructured meshes
// (fine triangles below, coarse above: wedges; quadrilaterals: hexahedra), degree 1 and
// 2, tied across the non-matching interface: an affine displacement gives the exact
// stress at every point, no force at any node off the outer boundary, and the strain
// energy of the exact stress over the plate's volume. A mesh listed clockwise gives the
// same model. Bad meshes are refused with a message naming the entry and the cell:
// degenerate, non-convex quadrilaterals, quadrilaterals for wedges, outside the plan,
// part of the plan, not a mesh.
//
// usage: test_plane_mesh SOURCE_DIR WORK_DIR
#include "test_tools.h"

#include <plydem/mesh/plane_mesh.h>

#include <filesystem>

using namespace plydem;
using namespace plydem::test;

namespace
{
std::string source, work;

std::string
scene_text(const std::string &cell, const unsigned int degree, const std::string &meshes)
{
  return "subsection Laminate\n set Length x = 0.025\n set Length y = 0.025\n set Layup = 30/-30\n"
         " set Ply thickness = 0.5e-3\n set Material = T300/976\nend\n"
         "subsection Mesh\n set Cell type = " + cell + "\n set Polynomial degree = " +
         std::to_string(degree) + "\n set Ply mesh files = " + meshes +
         "\n set Cells per ply thickness = 2\nend\n";
}

std::string
mesh(const std::string &name)
{
  return source + "/prm/meshes/" + name;
}

/// Patch test of the whole model; returns the strain energy.
double
patch(const Scene &scene, const std::string &what)
{
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 1e-9);
  const double A[3][3] = {
      {1.0e-3, 2.0e-4, -3.0e-4}, {-1.5e-4, -6.0e-4, 2.5e-4}, {4.0e-4, 1.0e-4, 8.0e-4}};
  for (unsigned int n = 0; n < model.n_nodes; ++n)
    for (unsigned int i = 0; i < 3; ++i)
    {
      state.u[3 * n + i] = 0;
      for (unsigned int j = 0; j < 3; ++j)
        state.u[3 * n + i] += A[i][j] * model.X[3 * n + j];
    }
  std::vector<double> f(state.u.size());
  const ForceTotals ft = solver.compute_forces(state, f);
  const std::array<double, 6> e = affine_strain(A);
  double err = 0, energy = 0, stress[2][3][3];
  for (const auto &ply : model.plies)
  {
    const auto &b = ply->block;
    double S[6], smax = 0, density = 0;
    for (unsigned int I = 0; I < 6; ++I)
    {
      S[I] = 0;
      for (unsigned int J = 0; J < 6; ++J)
        S[I] += b.C[6 * I + J] * e[J];
      smax = std::max(smax, std::abs(S[I]));
      density += 0.5 * S[I] * e[I];
    }
    energy += density * 0.025 * 0.025 * (ply->z1 - ply->z0);
    // Voigt 11 22 33 23 13 12 as a tensor.
    const unsigned int voigt[3][3] = {{0, 5, 4}, {5, 1, 3}, {4, 3, 2}};
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        stress[ply->index][i][j] = S[voigt[i][j]];
    for (unsigned int c = 0; c < b.n_cells; ++c)
      for (unsigned int q = 0; q < b.n_qp; ++q)
      {
        std::array<double, 6> es, ss;
        point_strain_stress(b, nullptr, c, q, state.u.data(), es, ss);
        for (unsigned int I = 0; I < 6; ++I)
          err = std::max(err, std::abs(ss[I] - S[I]) / smax);
      }
  }
  // Off the outer boundary and off the ply interface (each ply is its own body: its top
  // or bottom face carries the traction sigma n, which the tie passes on through a gap
  // the affine field does not open), no node carries a force; the two faces of the
  // interface carry equal and opposite totals, sigma n times the plate's area.
  double fmax = 0, finterior = 0;
  std::array<double, 3> below{}, above{};
  const double tol = 1e-9, z_mid = model.plies[0]->z1;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
  {
    const double *x = position(model, n);
    const bool on_interface = std::abs(x[2] - z_mid) < tol;
    const bool interior = x[0] > tol && x[0] < 0.025 - tol && x[1] > tol && x[1] < 0.025 - tol &&
                          x[2] > tol && x[2] < 1e-3 - tol && !on_interface;
    for (unsigned int i = 0; i < 3; ++i)
    {
      fmax = std::max(fmax, std::abs(f[3 * n + i]));
      if (interior)
        finterior = std::max(finterior, std::abs(f[3 * n + i]));
      if (on_interface)
        (model.ply_of_node(n) == 0 ? below : above)[i] += f[3 * n + i];
    }
  }
  const std::string w = what + " (" + std::to_string(model.n_cells()) + " cells)";
  check_below(w + ": max nodal force off the outer boundary and the ply interface / max nodal "
                  "force",
              finterior / fmax, 1e-9);
  // Each face's total is the first Piola-Kirchhoff traction (I + A) S e_z of its ply
  // times the plate's area (out of ply 1's top, into ply 2's bottom).
  for (unsigned int k = 0; k < 2; ++k)
  {
    const std::array<double, 3> &got = k == 0 ? below : above;
    double error = 0, size = 0;
    for (unsigned int i = 0; i < 3; ++i)
    {
      double t = 0;
      for (unsigned int j = 0; j < 3; ++j)
        t += ((i == j) + A[i][j]) * stress[k][j][2];
      const double expected = (k == 0 ? 1 : -1) * t * 0.025 * 0.025;
      error = std::max(error, std::abs(got[i] - expected));
      size = std::max(size, std::abs(expected));
    }
    check_below(w + ": ply " + std::to_string(k + 1) + "'s force on the interface against its "
                    "traction times the plate's area (relative)",
                error / size, 1e-9);
  }
  check_relative(w + ": strain energy against the exact stress over the plate's volume", ft.strain,
                 energy, 1e-9);
  return ft.strain;
}

/// @p from with every element's nodes listed the other way round (MSH 2.2).
std::string
reversed(const std::string &from)
{
  std::ifstream in(from);
  std::ostringstream out;
  std::string line;
  bool elements = false;
  while (std::getline(in, line))
  {
    if (line == "$Elements")
      elements = true, out << line << '\n', std::getline(in, line);
    else if (line == "$EndElements")
      elements = false;
    else if (elements)
    {
      std::istringstream s(line);
      std::vector<long> v;
      long x;
      while (s >> x)
        v.push_back(x);
      const std::size_t first = 3 + v[2];
      std::reverse(v.begin() + first, v.end());
      for (std::size_t i = 0; i < v.size(); ++i)
        out << (i ? " " : "") << v[i];
      out << '\n';
      continue;
    }
    out << line << '\n';
  }
  const std::string path = work + "/reversed.msh";
  std::ofstream(path) << out.str();
  return path;
}

/// A two-triangle MSH 2.2 file with the given fourth node (a degenerate or an outside
/// cell), and a quadrilateral file.
std::string
small_mesh(const std::string &name, const double x3, const double y3, const bool quad = false)
{
  const std::string path = work + "/" + name + ".msh";
  std::ofstream f(path);
  f << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 0.025 0 0\n3 0.025 0.025 0\n"
    << "4 " << x3 << " " << y3 << " 0\n$EndNodes\n$Elements\n" << (quad ? 1 : 2) << "\n";
  if (quad)
    f << "1 3 2 1 1 1 2 3 4\n";
  else
    f << "1 2 2 1 1 1 2 3\n2 2 2 1 1 1 3 4\n";
  f << "$EndElements\n";
  return path;
}

/// The plan meshed as two halves whose nodes on the seam x = 0.0125 are written twice
/// (two surfaces meshed separately).
std::string
two_halves()
{
  const std::string path = work + "/halves.msh";
  std::ofstream f(path);
  f << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n1 0 0 0\n2 0.0125 0 0\n"
    << "3 0.0125 0.025 0\n4 0 0.025 0\n5 0.0125 0 0\n6 0.025 0 0\n7 0.025 0.025 0\n"
    << "8 0.0125 0.025 0\n$EndNodes\n$Elements\n4\n1 2 2 1 1 1 2 3\n2 2 2 1 1 1 3 4\n"
    << "3 2 2 1 1 5 6 7\n4 2 2 1 1 5 7 8\n$EndElements\n";
  return path;
}

void
refused(const std::string &what, const std::string &cell, const std::string &file,
        const std::vector<std::string> &needles)
{
  std::string message;
  try
  {
    const Scene scene = read_scene_from_string(scene_text(cell, 1, file + ", " + file), what);
    const Model model(scene);
  }
  catch (const InputError &e)
  {
    message = e.what();
  }
  catch (const std::exception &e)
  {
    message = std::string("(not an input error) ") + e.what();
  }
  bool ok = !message.empty() && message.find("(not an input error)") == std::string::npos;
  for (const auto &n : needles)
    ok = ok && message.find(n) != std::string::npos;
  check(ok, what + ": refused, naming " + needles.front() + ": " + message.substr(0, 400));
}
} // namespace

int
main(int argc, char **argv)
{
  if (argc != 3)
    return 2;
  source = argv[1];
  work = argv[2];
  std::filesystem::create_directories(work);
  const std::string fine = mesh("quarter_plate_fine.msh"), coarse = mesh("quarter_plate_coarse.msh");
  for (const unsigned int degree : {1u, 2u})
  {
    const std::string d = " degree " + std::to_string(degree);
    patch(read_scene_from_string(scene_text("wedge", degree, fine + ", " + coarse), "wedges"),
          "wedges, fine/coarse triangles," + d);
    patch(read_scene_from_string(scene_text("hexahedron", degree, mesh("quarter_plate_quads.msh") +
                                                                     ", grid"),
                                 "hexahedra"),
          "hexahedra, quadrilaterals below / grid above," + d);
  }
  const double a = patch(read_scene_from_string(scene_text("wedge", 1, fine + ", " + fine), "a"),
                         "wedges, fine triangles in both plies");
  const double b =
      patch(read_scene_from_string(scene_text("wedge", 1, reversed(fine) + ", " + fine), "b"),
            "wedges, ply 1 listed clockwise");
  check_relative("a mesh listed clockwise is turned round: the same strain energy", b, a, 1e-12);

  refused("degenerate triangle", "wedge", small_mesh("degenerate", 0.0125, 0.0125),
          {"Ply mesh files", "degenerate", "cell 1"});
  refused("vertex outside the plan", "wedge", small_mesh("outside", 0, 0.03),
          {"Ply mesh files", "outside the laminate's plan"});
  refused("quadrilaterals for wedges", "wedge", small_mesh("quad", 0, 0.025, true),
          {"Ply mesh files", "quadrilaterals", "allowed"});
  refused("non-convex quadrilateral", "hexahedron", small_mesh("inverted", 0.02, 0.002, true),
          {"Ply mesh files", "not convex"});
  refused("two halves with their seam's nodes written twice", "wedge", two_halves(),
          {"Ply mesh files", "coincident vertices", "(0.0125, 0)"});
  refused("a mesh of part of the plan", "wedge", small_mesh("part", 0, 0.02),
          {"Ply mesh files", "covers", "whole plan"});
  {
    const std::string garbage = work + "/garbage.msh";
    std::ofstream(garbage) << "this is not a mesh\n";
    refused("not a mesh", "wedge", garbage, {"Ply mesh files", "not a Gmsh mesh"});
  }
  refused("missing file", "wedge", work + "/missing.msh", {"Ply mesh files", "no readable file"});
  return finish();
}
