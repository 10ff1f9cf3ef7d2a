#pragma once
/**
 * @file
 * One-point hexahedra (`Mesh / Integration = reduced`): the hourglass vectors and the
 * hourglass stiffness of one trilinear cell (doc/theory.md §2c). Plain data, Eigen
 * only.
 *
 * The one-point cell sees the displacement through its uniform gradient b_j = (1/V)
 * int grad N_j dV (8-vectors, j = x, y, z; Flanagan & Belytschko 1981, which keeps the
 * patch test on any shape); the four hourglass patterns h_1..h_4 (xi eta, eta zeta, xi zeta,
 * xi eta zeta at the nodes, +-1) are invisible to it. Flanagan & Belytschko's hourglass
 * vectors gamma_a = (h_a - sum_j (h_a . X_j) b_j) / 8 pick out the hourglass amplitudes
 * q_ia = gamma_a . u_i: zero for every linear field (rigid motions included), q = delta
 * on the patterns of a parallelepiped. Their stiffness is the assumed-strain one of
 * Wilson's incompatible-mode hexahedron (Wilson, Taylor, Doherty & Ghaboussi 1973;
 * Taylor, Beresford & Wilson 1976): the 2x2x2 Gauss stiffness of the trilinear field
 * plus the nine modes (1 - xi^2), (1 - eta^2), (1 - zeta^2), the modes condensed out,
 * projected on the patterns: K_hg = H^T (K_uu - K_ua K_aa^-1 K_au) H. On a
 * parallelepiped the one-point cell plus this stiffness is that element exactly, which
 * bends without shear locking for any orthotropic C.
 */
#include <array>

namespace plydem
{
/// Number of hourglass patterns of a trilinear hexahedron.
constexpr unsigned int n_hourglass_modes = 4;

/// The hourglass data of one cell geometry and material.
struct HourglassCell
{
  /// gamma[alpha * 8 + a]: hourglass vector alpha at node a.
  std::array<double, n_hourglass_modes * 8> gamma;
  /// The 12 x 12 stiffness of the amplitudes q (index 3 alpha + i, i the component).
  std::array<double, 144> K;
};

/// What the kernel needs of one one-point cell: its uniform gradient, its volume and
/// its hourglass control.
struct OnePointCell
{
  /// gradient[3 a + j] = (1/V) int dN_a/dX_j dV.
  std::array<double, 24> gradient;
  double volume;
  HourglassCell hourglass;
};

/**
 * The uniform gradient, volume, hourglass vectors and hourglass stiffness of the
 * trilinear hexahedron with vertices @p X (3 per vertex, deal.II's lexicographic order:
 * x fastest, then y, then z) and the laminate-frame stiffness @p C (Voigt 11 22 33 23 13
 * 12, engineering shear, 36 entries). Throws std::runtime_error for a cell whose
 * Jacobian is not positive at a Gauss point (inverted or degenerate).
 */
OnePointCell
hourglass_cell(const double *X, const double *C);

/// The 24 x 24 stiffness Gamma K_hg Gamma^T of the hourglass control on the nodal dofs
/// (dof 3 a + i), which the one-point stiffness V B0^T C B0 leaves out; for the stable
/// step.
std::array<double, 576>
hourglass_stiffness(const HourglassCell &h);
} // namespace plydem
