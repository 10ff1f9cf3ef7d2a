#pragma once
/**
 * @file
 * The laminate's bending stiffness by classical lamination theory and the engineering
 * estimates of impact that rest on it (doc/theory.md §8g): Davies & Zhang's threshold
 * load for delamination of a quasi-isotropic plate and Olsson's effective stiffness D*.
 */
#include <plydem/scene/scene.h>

namespace plydem
{
/// The bending stiffnesses D_ij (N m) of a laminate, in Voigt order 11, 22, 12 (D11,
/// D22, D12) and the shear terms D66, D16, D26.
struct BendingStiffness
{
  double D11 = 0, D22 = 0, D12 = 0, D66 = 0, D16 = 0, D26 = 0;

  /// Olsson's effective stiffness of an orthotropic plate under a point load (Olsson,
  /// Compos. A 31 (2000) 879): D* = sqrt(D11 D22 (eta + 1) / 2), eta = (D12 + 2 D66) /
  /// sqrt(D11 D22); D for an isotropic plate.
  double
  effective() const;
};

/// D of @p scene's plies about the laminate's mid-plane: D = sum_k Qbar_k (z_k^3 -
/// z_{k-1}^3) / 3, Qbar the plane-stress stiffness of ply k (sigma_33 = 0) rotated by its
/// angle.
BendingStiffness
bending_stiffness(const Scene &scene);

/// Davies & Zhang's threshold load for delamination of a quasi-isotropic plate under a
/// small central impactor (Compos. Struct. 1995; Davies & Olsson, Aeronaut. J. 2004):
/// P_c = pi sqrt(32 D* G_IIc / 9), with @p G_IIc (J/m^2) the interface's mode II
/// fracture energy (N).
double
delamination_threshold(const BendingStiffness &D, double G_IIc);
} // namespace plydem
