#include <plydem/interface/cohesive_law.h>

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cmath>

namespace plydem
{
namespace
{
double
positive(const double x)
{
  return x > 0 ? x : 0.0;
}

/**
 * Incremental Coulomb friction of a debonded point (replaces the closed form of eq. 19,
 * whose sign is wrong and which is path-independent; doc/paper-notes.md): elastic stick
 * predictor alpha_T (g_T - slip), return to the cone |t_T| <= mu <-t_N> (eq. 10), slip
 * stored. Adds the frictional work ½ (t_old + t_new) . d slip: with the stick energy
 * ½ |t|² / alpha_T this is exactly the work ½ (t_old + t_new) . d g_T of the step (the
 * trapezoid of central differences), where t_new . d slip alone would create
 * ½ (t_new - t_old) . d slip whenever the pressure, and so the cone, grows while the
 * point slides (impact).
 */
void
friction(const CohesiveParameters &p,
         const double stick,
         const double gap[3],
         const double t_normal,
         CohesiveState &s,
         double t[3],
         double &stored)
{
  double trial[2];
  for (int k = 0; k < 2; ++k)
    trial[k] = stick * (gap[1 + k] - s.slip[k]);
  const double limit = p.friction * positive(-t_normal);
  const double norm = std::hypot(trial[0], trial[1]);
  if (norm > limit)
  {
    // Slide: the traction on the cone, the slip takes up the rest.
    const double scale = norm > 0 ? limit / norm : 0.0;
    for (int k = 0; k < 2; ++k)
    {
      const double tk = scale * trial[k];
      const double new_slip = gap[1 + k] - tk / stick;
      s.friction_work += 0.5 * (tk + s.last_shear_traction[k]) * (new_slip - s.slip[k]);
      s.slip[k] = new_slip;
      trial[k] = tk;
    }
  }
  t[1] = trial[0];
  t[2] = trial[1];
  stored += 0.5 * (t[1] * t[1] + t[2] * t[2]) / stick;
}

/// The released energy of a step in which the secant stiffness E drops by E dS: the
/// product of the old and the new gap (positive parts in the normal direction, the dot
/// product of the tangential gaps), not their mean square. With the stored energy
/// ½ (1 - S) E g² this is exactly the trapezoidal work of the step,
///   ½ (t_old + t_new) (g_new - g_old) = ½ (1 - S_new) E g_new² - ½ (1 - S_old) E g_old²
///                                      + ½ E (S_new - S_old) g_old g_new,
/// while the mean square ½ (g_old² + g_new²) records ¼ E dS (g_new - g_old)² more than the
/// step does: energy created at every point that softens while its gap moves fast.
struct GapProducts
{
  double normal;     ///< E_N <g_N,old> <g_N>
  double tangential; ///< E_T g_T,old . g_T
  double contact;    ///< (alpha_N - f alpha_N) <-g_N,old> <-g_N>: the contact penalty's share
};

GapProducts
gap_products(const CohesiveParameters &p, const double gap[3], const double old[3])
{
  return {p.stiffness_normal * positive(gap[0]) * positive(old[0]),
          p.stiffness_shear * (gap[1] * old[1] + gap[2] * old[2]),
          (p.contact_normal - p.released_normal) * positive(-gap[0]) * positive(-old[0])};
}
} // namespace

void
CohesiveParameters::finalise()
{
  using dealii::ExcMessage;
  AssertThrow(
      strength_normal > 0 && strength_shear > 0 && G_Ic > 0 && G_IIc > 0 && stiffness_normal > 0,
      ExcMessage(
          "interface law: strengths, fracture energies and the penalty stiffness must be > 0"));
  if (stiffness_shear <= 0 || law == Law::benzeggagh_kenane)
    stiffness_shear = stiffness_normal;
  if (contact_normal <= 0)
    contact_normal = stiffness_normal;
  if (contact_shear <= 0)
    contact_shear = stiffness_shear;
  AssertThrow(released_fraction > 0 && released_fraction <= 1,
              ExcMessage("interface law: the released contact fraction must lie in (0, 1]"));
  released_normal = released_fraction * contact_normal;
  released_shear = released_fraction * contact_shear;
  g0_normal = strength_normal / stiffness_normal;
  g0_shear = strength_shear / stiffness_shear;
  gmax_normal = 2 * G_Ic / strength_normal; // eq. 8
  gmax_shear = 2 * G_IIc / strength_shear;  // eq. 9
  if (starts_at_onset)
  {
    gmax_normal += g0_normal;
    gmax_shear += g0_shear;
  }
  AssertThrow(
      gmax_normal > g0_normal && gmax_shear > g0_shear,
      ExcMessage(
          "interface law: the final gap 2 G_c / strength must exceed the onset gap strength / "
          "stiffness (raise the penalty stiffness or lower the strength)"));
}

namespace
{
/// Mi-Crisfield damage of the normal and shear stiffness (eqs. 12, 15-16) at the gap
/// (gn, gt); advances the history, records the release; returns the normal damage.
double
mi_crisfield_damage(const CohesiveParameters &p, const double gn, const double gt,
                    const GapProducts &mid, CohesiveState &s, double &factor_n, double &factor_t)
{
  // eq. 12 with the largest value so far: damage is irreversible.
  const double kappa = std::hypot(positive(gn) / p.g0_normal, gt / p.g0_shear) - 1;
  const double k_old = s.damage_driver;
  const double k = std::max(k_old, kappa);
  const double rn = p.gmax_normal / p.g0_normal, rt = p.gmax_shear / p.g0_shear;
  auto S = [](double kk, double ratio) { // eqs. 15-16
    return kk <= 0 ? 0.0 : std::min(1.0, kk / (1 + kk) * ratio / (ratio - 1));
  };
  const double sn = S(k, rn), st = S(k, rt);
  // Released energy: the secant stiffness drops by E dS over the step.
  s.dissipated += 0.5 * ((mid.normal + mid.contact) * (sn - S(k_old, rn)) +
                        mid.tangential * (st - S(k_old, rt)));
  s.damage_driver = k;
  factor_n = 1 - sn;
  factor_t = 1 - st;
  // Full debonding once both modes have lost their stiffness, i.e. at
  // kappa = max(r_N, r_T) - 1: the larger ratio of final to onset gap governs.
  if (sn >= 1 && st >= 1)
    s.debonded = true;
  return sn;
}

/// Benzeggagh-Kenane damage (Camanho & Davila: mixed-mode onset and final displacement
/// from the mode ratio); advances the history, records the release; returns the damage.
double
benzeggagh_kenane_damage(const CohesiveParameters &p, const double gn, const double gt,
                         const GapProducts &mid, CohesiveState &s, double &factor_n,
                         double &factor_t)
{
  const double K = p.stiffness_normal;
  const double dm = std::hypot(positive(gn), gt);
  double dm0, dmf;
  if (gn > 0)
  {
    const double beta = gt / gn, d30 = p.g0_normal, d10 = p.g0_shear;
    dm0 = d30 * d10 * std::sqrt((1 + beta * beta) / (d10 * d10 + beta * beta * d30 * d30));
    const double ratio = beta * beta / (1 + beta * beta); // G_II / G_T
    dmf = 2 / (K * dm0) * (p.G_Ic + (p.G_IIc - p.G_Ic) * std::pow(ratio, p.eta)) +
          (p.starts_at_onset ? dm0 : 0.0);
  }
  else
  {
    dm0 = p.g0_shear;
    dmf = p.gmax_shear;
  }
  const double d_new = dm <= dm0 ? 0.0 : (dm >= dmf ? 1.0 : dmf * (dm - dm0) / (dm * (dmf - dm0)));
  const double d = std::max(s.damage_driver, d_new);
  s.dissipated += 0.5 * (mid.normal + mid.tangential + mid.contact) * (d - s.damage_driver);
  s.damage_driver = d;
  factor_n = factor_t = 1 - d;
  if (d >= 1)
    s.debonded = true;
  return d;
}
} // namespace

namespace
{
/// The contact penalty at normal damage @p damage: alpha_N (1 - S_N (1 - f)).
double
contact_stiffness(const CohesiveParameters &p, const double damage)
{
  return p.contact_normal - damage * (p.contact_normal - p.released_normal);
}

/// The normal stiffness on the side of g_N = 0 where @p gap lies, at normal damage
/// @p damage: (1 - S_N) E_N opening, the contact penalty in contact.
double
side_stiffness(const CohesiveParameters &p, const double gap, const double damage)
{
  return gap > 0 ? (1 - damage) * p.stiffness_normal : contact_stiffness(p, damage);
}

/// The energy a step from @p g_old to @p g_new across g_N = 0 creates: the change of
/// stored energy minus the trapezoidal work done on the point, ½ (k_new - k_old) g_old g_new
/// (lost stepping into the stiffer side, gained stepping out of it).
double
kink_error(const CohesiveParameters &p, const double g_old, const double damage_old,
           const double g_new, const double damage_new)
{
  return 0.5 * (side_stiffness(p, g_new, damage_new) - side_stiffness(p, g_old, damage_old)) *
         g_old * g_new;
}
} // namespace

CohesiveResponse
cohesive_traction(const CohesiveParameters &p, const double gap[3], CohesiveState &s)
{
  CohesiveResponse r{};
  const double gn = gap[0], gt = std::hypot(gap[1], gap[2]);
  const double g_old = s.last_gap[0];
  const bool was_debonded = s.debonded;
  const bool crossing = gn * g_old < 0;
  const double damage_old = crossing ? damage_of(p, s) : 0.0;
  const double energy_n = p.stiffness_normal * positive(gn) * positive(gn);
  const double energy_t = p.stiffness_shear * gt * gt;
  const GapProducts mid = gap_products(p, gap, s.last_gap);
  for (int i = 0; i < 3; ++i)
    s.last_gap[i] = gap[i];
  r.mode_mixity = energy_n + energy_t > 0 ? energy_t / (energy_n + energy_t) : 0.0;
  // Contact: alpha_N (1 - S_N (1 - f)), f alpha_N once debonded.
  auto press = [&](const double damage_n)
  {
    const double alpha = contact_stiffness(p, damage_n);
    r.stored_energy += 0.5 * alpha * positive(-gn) * positive(-gn);
    return gn < 0 ? alpha * gn : 0.0;
  };

  if (!s.debonded)
  {
    double factor_n, factor_t; // 1 - damage of the normal (opening) and shear stiffness
    r.damage = p.law == CohesiveParameters::Law::mi_crisfield
                   ? mi_crisfield_damage(p, gn, gt, mid, s, factor_n, factor_t)
                   : benzeggagh_kenane_damage(p, gn, gt, mid, s, factor_n, factor_t);
    if (!s.debonded)
    {
      if (crossing)
        r.contact_error = kink_error(p, g_old, damage_old, gn, 1 - factor_n);
      const double contact = press(1 - factor_n);
      r.traction[0] = gn > 0 ? factor_n * p.stiffness_normal * gn : contact; // eq. 18
      r.traction[1] = factor_t * p.stiffness_shear * gap[1];                 // eq. 19
      r.traction[2] = factor_t * p.stiffness_shear * gap[2];
      r.stored_energy += 0.5 * (factor_n * energy_n + factor_t * energy_t);
      s.last_shear_traction[0] = r.traction[1];
      s.last_shear_traction[1] = r.traction[2];
      return r;
    }
    // Debonded now: stick starts from the tangential gap reached at failure (the role
    // of g*_Tu, eq. 17), with no stick energy, so its stiffness may be f alpha_T.
    s.slip[0] = gap[1];
    s.slip[1] = gap[2];
  }
  r.damage = 1;
  if (p.contact_by_impulses)
  {
    // The contact penalty goes at debonding, its share released as the damage's is
    // (the product of the old and new penetrations): the impulses take over.
    if (!was_debonded)
      s.dissipated += 0.5 * p.released_normal * positive(-gn) * positive(-g_old);
    s.last_shear_traction[0] = s.last_shear_traction[1] = 0;
    return r;
  }
  if (crossing)
    r.contact_error = kink_error(p, g_old, damage_old, gn, 1);
  r.traction[0] = press(1);
  friction(p, p.released_shear, gap, r.traction[0], s, r.traction, r.stored_energy);
  s.last_shear_traction[0] = r.traction[1];
  s.last_shear_traction[1] = r.traction[2];
  return r;
}

double
damage_of(const CohesiveParameters &p, const CohesiveState &s)
{
  if (s.debonded)
    return 1;
  if (p.law == CohesiveParameters::Law::benzeggagh_kenane)
    return s.damage_driver;
  const double k = s.damage_driver, r = p.gmax_normal / p.g0_normal;
  return k <= 0 ? 0.0 : std::min(1.0, k / (1 + k) * r / (r - 1));
}

double
proportional_fracture_energy(const CohesiveParameters &p, const double shear_over_normal)
{
  if (p.law == CohesiveParameters::Law::mi_crisfield)
  {
    // doc/theory.md: G = (G_Ic u^2 + G_IIc w^2) / (u^2 + w^2), u = 1 / g0_N, w = r / g0_T.
    const double u = 1 / p.g0_normal, w = shear_over_normal / p.g0_shear;
    return (p.G_Ic * u * u + p.G_IIc * w * w) / (u * u + w * w);
  }
  const double b2 = shear_over_normal * shear_over_normal;
  return p.G_Ic + (p.G_IIc - p.G_Ic) * std::pow(b2 / (1 + b2), p.eta);
}
} // namespace plydem
