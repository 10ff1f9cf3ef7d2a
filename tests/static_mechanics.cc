// Static checks of the internal-force kernel on whole models: the patch test on
// distorted meshes of every cell type and degree, objectivity under a 90 degree rigid
// rotation, and the E1 / E2 response of 0 and 90 degree plies.
#include "test_tools.h"

#include <array>

using namespace plydem;
using namespace plydem::test;

namespace
{
std::string
scene_text(const std::string &cell,
           unsigned int degree,
           const std::string &layup,
           double distortion,
           const std::string &law = "tied",
           const bool reduced = false)
{
  return "subsection Laminate\n set Length x = 0.003\n set Length y = 0.002\n set Layup = " +
         layup +
         "\n set Ply thickness = 0.5e-3\nend\n"
         "subsection Mesh\n set Cell type = " +
         cell + "\n set Polynomial degree = " + std::to_string(degree) +
         "\n set Cells in x = 3\n set Cells in y = 3\n set Cells per ply thickness = 2\n set "
         "Random distortion = " +
         std::to_string(distortion) + (reduced ? "\n set Integration = reduced" : "") +
         "\nend\nsubsection Interfaces\n set Law = " + law + "\nend\n";
}

/// u = A X at every node.
void
set_affine(const Model &m, std::vector<double> &u, const double A[3][3])
{
  for (unsigned int n = 0; n < m.n_nodes; ++n)
    for (unsigned int i = 0; i < 3; ++i)
    {
      u[3 * n + i] = 0;
      for (unsigned int j = 0; j < 3; ++j)
        u[3 * n + i] += A[i][j] * m.X[3 * n + j];
    }
}

void
patch_test(const std::string &cell, unsigned int degree, const bool reduced = false)
{
  // One ply at 30 degrees so that the stiffness is fully populated in-plane.
  const Scene scene = read_scene_from_string(scene_text(cell, degree, "30", 0.25, "tied", reduced), "patch");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 1e-9);
  const double A[3][3] = {
      {1.0e-3, 2.0e-4, -3.0e-4}, {-1.5e-4, -6.0e-4, 2.5e-4}, {4.0e-4, 1.0e-4, 8.0e-4}};
  set_affine(model, state.u, A);
  std::vector<double> f(state.u.size());
  double se, ie;
  {
    const ForceTotals ft = solver.compute_forces(state, f);
    se = ft.strain;
    ie = ft.interface;
  }
  (void)se;
  (void)ie;

  // Exact stress: E = (H + H^T + H^T H) / 2 with H = A.
  const std::array<double, 6> e = affine_strain(A);
  const auto &b = model.plies[0]->block;
  double S[6], smax = 0;
  for (unsigned int I = 0; I < 6; ++I)
  {
    S[I] = 0;
    for (unsigned int J = 0; J < 6; ++J)
      S[I] += b.C[6 * I + J] * e[J];
    smax = std::max(smax, std::abs(S[I]));
  }
  double err = 0;
  for (unsigned int c = 0; c < b.n_cells; ++c)
    for (unsigned int q = 0; q < b.n_qp; ++q)
    {
      std::array<double, 6> es, ss;
      point_strain_stress(b, nullptr, c, q, state.u.data(), es, ss);
      for (unsigned int I = 0; I < 6; ++I)
        err = std::max(err, std::abs(ss[I] - S[I]) / smax);
    }
  // Equilibrium: interior nodes carry no force under a uniform stress.
  double fmax = 0, finterior = 0;
  const double tol = 1e-9;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
  {
    const double *x = position(model, n);
    const bool interior = x[0] > tol && x[0] < 0.003 - tol && x[1] > tol && x[1] < 0.002 - tol &&
                          x[2] > tol && x[2] < 0.5e-3 - tol;
    for (unsigned int i = 0; i < 3; ++i)
    {
      fmax = std::max(fmax, std::abs(f[3 * n + i]));
      if (interior)
        finterior = std::max(finterior, std::abs(f[3 * n + i]));
    }
  }
  const std::string what = "patch test, " + cell + " degree " + std::to_string(degree) +
                           (reduced ? " one-point" : "") + ", " +
                           std::to_string(model.plies[0]->n_geometries()) + " distinct cells";
  check_below(what + ": max stress deviation / max stress", err, 1e-10);
  check_below(what + ": max interior nodal force / max nodal force", finterior / fmax, 1e-10);
}

void
rigid_rotation(const std::string &cell, unsigned int degree, const bool reduced = false)
{
  // Two tied plies: neither the plies nor the interface may store energy.
  const Scene scene = read_scene_from_string(scene_text(cell, degree, "0/45", 0.2, "tied", reduced), "rotation");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 1e-9);
  // 90 degrees about (1, 1, 1) / sqrt(3): R = n n^T + [n]x (sin = 1, cos = 0).
  const double k = 1 / std::sqrt(3.0);
  const double R[3][3] = {
      {k * k, k * k - k, k * k + k}, {k * k + k, k * k, k * k - k}, {k * k - k, k * k + k, k * k}};
  double A[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      A[i][j] = R[i][j] - (i == j);
  set_affine(model, state.u, A);
  std::vector<double> f(state.u.size());
  double se, ie;
  {
    const ForceTotals ft = solver.compute_forces(state, f);
    se = ft.strain;
    ie = ft.interface;
  }
  (void)se;
  (void)ie;
  // Reference: the strain energy of a 0.1 % stretch along the fibres of the same volume.
  const double volume = 0.003 * 0.002 * 1e-3;
  const double e_ref = 0.5 * model.plies[0]->block.C[0] * 1e-6 * volume;
  const std::string what =
      "90 degree rigid rotation, " + cell + " degree " + std::to_string(degree) +
      (reduced ? " one-point" : "");
  check_below(what + ": strain energy / energy of a 0.1 % stretch", se / e_ref, 1e-12);
  check_below(what + ": interface energy / energy of a 0.1 % stretch", ie / e_ref, 1e-12);
  double fmax = 0;
  for (const double x : f)
    fmax = std::max(fmax, std::abs(x));
  // A 0.1 % stretch gives nodal forces of order C11 1e-3 area.
  check_below(what + ": max nodal force / (C11 1e-3 cell face)",
              fmax / (model.plies[0]->block.C[0] * 1e-3 * 1e-7), 1e-9);
}

void
ply_rotation(const double angle,
             const double expected_modulus,
             const double nu_a,
             const double nu_b)
{
  // Uniaxial stress along x: u = eps (x, -nu_a y, -nu_b z) is in equilibrium with free
  // lateral faces; the force on the face x = L gives the modulus.
  const Scene scene =
      read_scene_from_string(scene_text("hexahedron", 1, std::to_string(angle), 0.0), "rotation");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 1e-9);
  const double eps = 1e-7;
  const double A[3][3] = {{eps, 0, 0}, {0, -nu_a * eps, 0}, {0, 0, -nu_b * eps}};
  set_affine(model, state.u, A);
  std::vector<double> f(state.u.size());
  double se, ie;
  {
    const ForceTotals ft = solver.compute_forces(state, f);
    se = ft.strain;
    ie = ft.interface;
  }
  (void)se;
  (void)ie;
  double force = 0, lateral = 0;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
  {
    if (position(model, n)[0] > 0.003 - 1e-9)
      force += f[3 * n];
    lateral = std::max({lateral, std::abs(f[3 * n + 1]), std::abs(f[3 * n + 2])});
  }
  const double area = 0.002 * 0.5e-3;
  check_relative(fmt("%g degree ply under uniaxial stress: modulus (Pa)", angle),
                 force / area / eps, expected_modulus, 1e-5);
  check_below(fmt("%g degree ply: largest lateral nodal force / axial force", angle),
              lateral / force, 1e-5);
}
} // namespace

int
main()
{
  for (const std::string cell : {"hexahedron", "wedge"})
    for (unsigned int degree = 1; degree <= 2; ++degree)
    {
      patch_test(cell, degree);
      rigid_rotation(cell, degree);
    }
  // One-point hexahedra with hourglass control (on distorted cells: the hourglass
  // vectors are orthogonal to every linear field, so the patch is exact).
  patch_test("hexahedron", 1, true);
  rigid_rotation("hexahedron", 1, true);
  // T300/976: E1 139.3 GPa, E2 9.7 GPa, nu12 = nu13 = 0.3, nu23 = 0.4.
  const double E1 = 139.3e9, E2 = 9.7e9;
  ply_rotation(0, E1, 0.3, 0.3);
  ply_rotation(90, E2, 0.3 * E2 / E1, 0.4);
  return finish();
}
