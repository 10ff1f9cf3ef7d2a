#pragma once
/**
 * @file
 * Orthotropic linear elasticity in the ply frame and its rotation to the laminate
 * frame. Pure functions, no deal.II.
 *
 * Voigt order everywhere in plydem: 11, 22, 33, 23, 13, 12, with engineering shear
 * strains (gamma_ij = 2 E_ij), so that sigma_I = C_IJ eps_J.
 */
#include <plydem/material/hoffman.h>

#include <array>
#include <string>

namespace plydem
{
/// A 6x6 matrix in Voigt notation, row-major.
using Voigt66 = std::array<double, 36>;

/// Orthotropic elastic constants in the ply frame (1 fibre, 2 in-plane transverse,
/// 3 through the thickness). SI units: Pa and kg/m^3.
struct OrthotropicMaterial
{
  std::string name;
  double E1 = 0, E2 = 0, E3 = 0;
  double G12 = 0, G13 = 0, G23 = 0;
  double nu12 = 0, nu13 = 0, nu23 = 0;
  double density = 0;
  /// Hoffman strengths (Pa); not set: the ply stays elastic.
  HoffmanStrengths strengths;
  /// Where the numbers come from (shown by --check and in the summary).
  std::string source;
};

/// Largest modulus accepted (Pa): a thousand times diamond's; beyond it the stiffness
/// and the element eigenvalues overflow.
constexpr double max_modulus = 1e15;
/// Smallest determinant 1 - nu12 nu21 - nu23 nu32 - nu13 nu31 - 2 nu21 nu32 nu13 of the
/// normalised compliance accepted: an isotropic nu = 0.4999995 has it.
constexpr double min_compliance_determinant = 1e-6;

/**
 * Throws ExcMessage unless @p material is thermodynamically admissible: moduli in
 * (0, max_modulus], density > 0, and a positive definite compliance, i.e.
 * |nu12| < sqrt(E1/E2), |nu13| < sqrt(E1/E3), |nu23| < sqrt(E2/E3) and the determinant
 * above at least min_compliance_determinant. The message names each constant with
 * @p entry_prefix before it ("User material / " gives "entry 'User material / nu23'").
 */
void
check_admissible(const OrthotropicMaterial &material, const std::string &entry_prefix = "");

/// Stiffness in the ply frame, the inverse of the orthotropic compliance.
/// Throws (ExcMessage, check_admissible()) when the constants are not admissible.
Voigt66
ply_stiffness(const OrthotropicMaterial &material);

/// Stiffness rotated by the ply angle theta (radians) about the laminate z axis:
/// C_ijkl = R_ai R_bj R_ck R_dl C'_abcd with R the rows of the ply axes.
Voigt66
rotate_about_z(const Voigt66 &ply_frame_stiffness, double theta);

/// Rotates a symmetric tensor given in Voigt form with tensor shear components
/// (11, 22, 33, 23, 13, 12) from the laminate to the ply frame.
std::array<double, 6>
to_ply_frame(const std::array<double, 6> &laminate_tensor, double theta);

/// Largest dilatational wave speed sqrt(max eig(C)/rho) bound used in reports.
double
max_wave_speed(const Voigt66 &stiffness, double density);
} // namespace plydem
