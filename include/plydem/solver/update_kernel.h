#pragma once
/**
 * @file
 * The central-difference update of the nodes' velocities and displacements (paper eq. 6
 * with a lumped mass and semi-implicit mass-proportional damping, doc/theory.md §6),
 * with the kinetic energy and damping power it needs. No deal.II: compiled for the host
 * CPU with the other kernels.
 */
#include <cstddef>

namespace plydem
{
/// The coefficients of one step's update.
struct UpdateCoefficients
{
  double h;      ///< (dt^{n-1/2} + dt^{n+1/2}) / 2, the velocity update's step
  double dt;     ///< dt^{n+1/2}, the displacement update's step
  double damp_a; ///< 1 - c h / 2
  double damp_b; ///< 1 / (1 + c h / 2)
  double w;      ///< dt^{n-1/2} / h, the kinetic energy's weight of the new velocity
};

/// What one update adds up.
struct UpdateSums
{
  /// sum m v_old (v_old + w (v_new - v_old)), twice the kinetic energy at t^n.
  double kinetic2 = 0;
  /// sum m v_old^2 (the damping power over c).
  double damping = 0;
};

/**
 * Degrees of freedom [@p b, @p e) (3 per node, @p mass per node):
 *   v_new = (damp_a v - h f / m) damp_b,  u += dt v_new,
 * with @p f the internal minus external forces. Returns the sums over the dofs.
 */
UpdateSums
update_dofs(const UpdateCoefficients &c,
            const double *mass,
            const double *f,
            double *v,
            double *u,
            std::size_t b,
            std::size_t e);
} // namespace plydem
