#pragma once
/**
 * @file
 * Hoffman anisotropic plasticity (paper section 5, eqs. 20-29) as pure per-point
 * functions: coefficients from the nine strengths, the criterion, and the backward
 * Euler return mapping with Newton-Raphson on the plastic multiplier. No deal.II, no
 * Eigen in this header, so the element kernel can call it.
 *
 * Voigt order 11 22 33 23 13 12: stresses with tensor components, strains with
 * engineering shears, so that sigma . eps is the work density and the flow rule
 * d eps_p = d lambda dPhi/dsigma holds component by component.
 *
 * With the reference stress of eq. 20 scaled out (sigma_bar = 1),
 *   Phi(sigma) = 1/2 sigma^T P sigma + p^T sigma - 1,
 * which is Hoffman's (1967) F(sigma) - 1 with
 *   P: C1 (s2-s3)^2 + C2 (s3-s1)^2 + C3 (s1-s2)^2 + C7 t23^2 + C8 t13^2 + C9 t12^2 (times 2),
 *   p = (1/Xt - 1/Xc, 1/Yt - 1/Yc, 1/Zt - 1/Zc, 0, 0, 0)   (eqs. 22-24).
 * Uniaxial stress reaches exactly Xt and -Xc (and likewise Y, Z), pure shear S_ij.
 *
 * Hardening (optional, linear isotropic): every strength is multiplied by
 * s = 1 + h kappa, kappa the equivalent plastic strain, sqrt(2/3 eps_p : eps_p) in
 * increments; the surface grows homothetically about the stress origin.
 */
#include <array>

namespace plydem
{
/// The nine strengths, positive magnitudes (Pa). All zero: no plasticity.
struct HoffmanStrengths
{
  double Xt = 0, Xc = 0, Yt = 0, Yc = 0, Zt = 0, Zc = 0, S12 = 0, S13 = 0, S23 = 0;
  bool
  set() const
  {
    return Xt > 0;
  }
};

/// Everything a point update needs, precomputed per ply.
struct HoffmanModel
{
  std::array<double, 36> P{};        ///< ply frame, Voigt (Pa^-2)
  std::array<double, 6> p{};         ///< ply frame (Pa^-1)
  std::array<double, 36> P_global{}; ///< rotated to the laminate frame, for the cheap check
  std::array<double, 6> p_global{};
  std::array<double, 36> C{}, S{}; ///< ply-frame stiffness and compliance
  double angle = 0;                ///< ply angle (rad)
  double hardening = 0;            ///< h in s = 1 + h kappa
  double tolerance =
      1e-12; ///< on |Phi| / (1 + |quadratic part| + |linear part|) (Phi is dimensionless)
  unsigned int max_iterations = 50;
  unsigned int max_substeps = 64;
};

/// Builds the model; throws (ExcMessage naming @p material_name) when a strength is
/// missing or the quadratic part of the criterion is not positive semi-definite.
HoffmanModel
make_hoffman_model(const std::array<double, 36> &ply_stiffness,
                   const HoffmanStrengths &strengths,
                   double angle,
                   double hardening,
                   double tolerance,
                   unsigned int max_iterations,
                   unsigned int max_substeps,
                   const char *material_name);

/// Hoffman index F = Phi + 1 at @p sigma (ply frame) with strengths scaled by @p s:
/// 1/2 sigma P sigma / s^2 + p sigma / s. F = 1 on the yield surface.
double
hoffman_index(const HoffmanModel &model, const double sigma[6], double s = 1);

/// The quadratic and the linear part of the index at scale 1: 1/2 sigma P sigma, p sigma.
void
hoffman_terms(const HoffmanModel &model, const double sigma[6], double &quadratic, double &linear);

/// Outcome of a return mapping.
struct ReturnStatus
{
  enum Code
  {
    elastic,
    plastic,
    failed
  } code = elastic;
  unsigned int iterations = 0; ///< Newton iterations, summed over substeps
  unsigned int substeps = 1;
};

/**
 * Backward Euler return mapping in the ply frame. From an admissible @p sigma_start
 * (F <= 1) and the elastic trial stress @p sigma_trial = sigma_start + C d eps,
 * returns the stress @p sigma on the surface (eq. 27), the plastic strain increment
 * @p d_eps_p = d lambda (P sigma + p) (eq. 26) and the increment of kappa. Newton on
 * d lambda (eqs. 28-29), safeguarded by bisection; if it does not converge the strain
 * increment is split into 2, 4, ... max_substeps parts. Below yield the trial stress is
 * returned unchanged with status elastic. @p sigma_start may be null: substeps then
 * start where the radial path from the unstressed state to the trial stress meets the
 * current surface (it is only computed when a substep is needed).
 */
ReturnStatus
hoffman_return(const HoffmanModel &model,
               const double sigma_start[6],
               const double sigma_trial[6],
               double kappa,
               double sigma[6],
               double d_eps_p[6],
               double &d_kappa);

/// Rotation about z of a Voigt stress (tensor shears) by @p angle: laminate to ply
/// frame for +angle, back for -angle.
void
rotate_stress_z(const double in[6], double angle, double out[6]);
/// The same for an engineering-shear strain.
void
rotate_strain_z(const double in[6], double angle, double out[6]);

/**
 * The point update the element kernel calls once the cheap check found yielding:
 * @p stress holds the laminate-frame trial stress C (E - E_p) on entry and the returned
 * stress on exit; @p plastic_strain (laminate frame, engineering shear) and @p kappa
 * are updated; returns the status and adds sigma . d eps_p to @p dissipation_density.
 */
ReturnStatus
hoffman_update(const HoffmanModel &model,
               double stress[6],
               double plastic_strain[6],
               double &kappa,
               double &dissipation_density);
} // namespace plydem
