// The interface laws at one point: pure mode I and II traction-separation curves and
// their dissipated energy (G_Ic, G_IIc), unloading and reloading along the damaged
// branch, proportional mixed-mode paths against the energy the law implies, contact in
// compression without damage, Coulomb friction (stick, slide at mu p, reversal), the
// contact penalty of damaged and debonded points (Released contact fraction) and the
// record of the contact kinks' excess work.
// Data: the AS4/PEEK interface of DCB-B (doc/benchmarks.md).
#include "test_tools.h"

#include <plydem/interface/cohesive_law.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

using namespace plydem;
using namespace plydem::test;

namespace
{
CohesiveParameters
parameters(CohesiveParameters::Law law)
{
  CohesiveParameters p;
  p.law = law;
  p.strength_normal = 80e6;
  p.strength_shear = 100e6;
  p.G_Ic = 969;
  p.G_IIc = 1719;
  p.stiffness_normal = 1e15; // 1e6 N/mm^3
  p.stiffness_shear = 1e15;
  p.friction = 0.3;
  p.eta = 2.284;
  p.finalise();
  return p;
}

const char *
name(const CohesiveParameters &p)
{
  return p.law == CohesiveParameters::Law::mi_crisfield ? "Mi-Crisfield" : "Benzeggagh-Kenane";
}

/// Work of the traction along the straight path from gap a to gap b in n steps
/// (trapezoid; exact for the piecewise-linear laws up to the steps at the kinks).
double
work(const CohesiveParameters &p,
     CohesiveState &s,
     const double a[3],
     const double b[3],
     unsigned int n,
     double *peak = nullptr)
{
  double w = 0, g_prev[3] = {a[0], a[1], a[2]}, t_prev[3];
  {
    CohesiveState probe = s;
    const auto r = cohesive_traction(p, a, probe);
    for (int i = 0; i < 3; ++i)
      t_prev[i] = r.traction[i];
  }
  for (unsigned int k = 1; k <= n; ++k)
  {
    double g[3];
    for (int i = 0; i < 3; ++i)
      g[i] = a[i] + (b[i] - a[i]) * double(k) / n;
    const auto r = cohesive_traction(p, g, s);
    for (int i = 0; i < 3; ++i)
    {
      w += 0.5 * (r.traction[i] + t_prev[i]) * (g[i] - g_prev[i]);
      t_prev[i] = r.traction[i];
      g_prev[i] = g[i];
    }
    if (peak)
      *peak = std::max(*peak, std::hypot(std::hypot(r.traction[0], r.traction[1]), r.traction[2]));
  }
  return w;
}
/// What audit() finds along a path.
struct Audit
{
  double worst_step = 0; ///< largest |work - recorded| of a step / the scale of the path
  double work = 0;       ///< sum of the steps' work
  double recorded = 0;   ///< change of stored + released + frictional over the path
  bool debonded = false;
};

/// Steps a point through the gaps of @p path and compares, step by step, the work the
/// central-difference step does on it, ½ (t_old + t_new) . (g_new - g_old), with the
/// change of stored energy plus released fracture energy plus frictional work.
Audit
audit(const CohesiveParameters &p, const std::vector<std::array<double, 3>> &path)
{
  Audit a;
  CohesiveState s;
  auto r = cohesive_traction(p, path[0].data(), s);
  const double start = r.stored_energy + s.dissipated + s.friction_work;
  double recorded = start, scale = 0;
  std::vector<double> mismatch;
  for (std::size_t k = 1; k < path.size(); ++k)
  {
    const auto next = cohesive_traction(p, path[k].data(), s);
    double w = 0;
    for (int i = 0; i < 3; ++i)
      w += 0.5 * (r.traction[i] + next.traction[i]) * (path[k][i] - path[k - 1][i]);
    const double now = next.stored_energy + s.dissipated + s.friction_work;
    mismatch.push_back(std::abs(w - (now - recorded)));
    a.work += w;
    recorded = now;
    r = next;
    scale = std::max({scale, std::abs(a.work), now});
  }
  for (const double m : mismatch)
    a.worst_step = std::max(a.worst_step, m / scale);
  a.recorded = recorded - start;
  a.debonded = s.debonded;
  return a;
}

/// A dynamic-looking path: @p base plus a shear that reverses every @p half steps with
/// an amplitude growing linearly to @p shear, over @p cycles, with a deterministic
/// jitter of a fifth of a step in the shear and of a fifth of base[0] in the normal gap.
std::vector<std::array<double, 3>>
reversing_path(const double base[3], double shear, unsigned int cycles, unsigned int half)
{
  std::vector<std::array<double, 3>> path;
  unsigned int seed = 12345;
  auto jitter = [&]
  {
    seed = 1103515245u * seed + 12345u;
    return (double((seed >> 8) % 1000) / 1000 - 0.5) * 0.2;
  };
  const unsigned int n = 2 * cycles * half;
  for (unsigned int k = 0; k <= n; ++k)
  {
    const double amplitude = shear * double(k) / n;
    const double phase = std::sin(M_PI * double(k) / half);
    const double step = shear / half;
    // The normal gap keeps the sign of base[0]: no step across g_N = 0 (checked apart).
    path.push_back(
        {{base[0] * (1 + 0.3 * std::cos(0.37 * k) + jitter()), amplitude * phase + jitter() * step,
          0.4 * amplitude * std::cos(M_PI * double(k) / (1.7 * half)) + jitter() * step}});
  }
  return path;
}

/// Non-proportional, reversing and compressive paths in coarse steps: the records must
/// add up to the work of every step (to round-off), which a record with the mean square
/// of the gaps, or a frictional work at the end traction only, does not.
void
check_energy_identity(const CohesiveParameters &p, const std::string &n)
{
  // Opening kept positive (no step across g_N = 0), shear reversing to 3 x its final gap.
  const double open[3] = {0.5 * p.g0_normal, 0, 0};
  const Audit a = audit(p, reversing_path(open, 3 * p.gmax_shear, 6, 12));
  check(a.debonded, n + ", reversing mixed-mode path: debonded");
  check_below(n + ", reversing mixed-mode path in 144 steps: largest step mismatch of work and "
                  "stored + released + frictional / energy of the path",
              a.worst_step, 1e-12);
  check_relative(n + ", reversing mixed-mode path: work = stored + released + frictional (J/m^2)",
                 a.recorded, a.work, 1e-12);
  // In compression (pressure varying by +-30 %): shear damage, debonding, then Coulomb
  // friction with the cone growing and shrinking while the point slides back and forth.
  const double pressed[3] = {-2 * p.g0_normal, 0, 0};
  const Audit c = audit(p, reversing_path(pressed, 4 * p.gmax_shear, 8, 10));
  check(c.debonded, n + ", compressive reversing path: debonded");
  check_below(n + ", compressive reversing path with friction in 160 steps: largest step "
                  "mismatch / energy of the path",
              c.worst_step, 1e-12);
  check_relative(n + ", compressive reversing path: work = stored + released + frictional (J/m^2)",
                 c.recorded, c.work, 1e-12);
  // The one step the records cannot follow: across g_N = 0 between the damaged opening
  // stiffness k_a and the contact penalty k_b, whose trapezoid differs from the change
  // of stored energy by ½ (k_a - k_b) g_a g_b (doc/theory.md §4b).
  CohesiveState s;
  const double damaged[3] = {0, 0.8 * p.gmax_shear, 0};
  const double back[3] = {0, 0.5 * p.g0_shear, 0};
  work(p, s, damaged, damaged, 1);
  const double ga[3] = {0.5 * p.g0_normal, 0.5 * p.g0_shear, 0},
               gb[3] = {-0.5 * p.g0_normal, 0.5 * p.g0_shear, 0};
  work(p, s, back, ga, 1);
  const double before = cohesive_traction(p, ga, s).stored_energy;
  const double ka = cohesive_traction(p, ga, s).traction[0] / ga[0];
  const double ta = ka * ga[0], tb = cohesive_traction(p, gb, s).traction[0];
  const double after = cohesive_traction(p, gb, s).stored_energy;
  const double kb = tb / gb[0];
  const double w = 0.5 * (ta + tb) * (gb[0] - ga[0]);
  check_relative(n + ", a step across g_N = 0: work - stored change = ½ (k_a - k_b) g_a g_b",
                 w - (after - before), 0.5 * (ka - kb) * ga[0] * gb[0], 1e-9);
}
/// A point that touches and parts again: the normal gap swings across zero with a
/// shear that reverses, in coarse steps, from intact through damage to debonded. The
/// records minus the steps' work is the energy the contact kinks create, as the law
/// reports it (CohesiveResponse::contact_error), to round-off.
void
check_kink_record(const CohesiveParameters &p, const std::string &n)
{
  CohesiveState s;
  std::array<double, 3> g_old{{0, 0, 0}};
  auto r = cohesive_traction(p, g_old.data(), s);
  double work = 0, kinks = 0, scale = 0;
  const double start = r.stored_energy;
  for (unsigned int k = 1; k <= 400; ++k)
  {
    const std::array<double, 3> g{{1.3 * p.g0_normal * std::sin(0.9 * k),
                                   4 * p.gmax_shear * (k / 400.0) * std::sin(0.23 * k), 0}};
    const auto next = cohesive_traction(p, g.data(), s);
    for (int i = 0; i < 3; ++i)
      work += 0.5 * (r.traction[i] + next.traction[i]) * (g[i] - g_old[i]);
    kinks += next.contact_error;
    scale = std::max({scale, std::abs(work), next.stored_energy + s.dissipated});
    r = next;
    g_old = g;
  }
  check(s.debonded, n + ", swinging across g_N = 0: debonded");
  check(kinks != 0, n + ", swinging across g_N = 0: the kinks do work");
  const double recorded = r.stored_energy + s.dissipated + s.friction_work - start;
  check_below(n + ", swinging across g_N = 0 in 400 steps: |records - work - energy the kinks "
                  "create| / energy of the path",
              std::abs(recorded - work - kinks) / scale, 1e-12);
}

/// The contact penalty from alpha_N (intact) to f alpha_N (debonded), and the step
/// between opening and contact stiffness at most f alpha_N on the way.
void
check_released_contact(CohesiveParameters p, const std::string &n)
{
  p.released_fraction = 0.125;
  p.finalise();
  const double press[3] = {-0.1 * p.g0_normal, 0, 0};
  CohesiveState intact;
  check_relative(n + ", f = 1/8: an intact point presses with alpha_N (Pa)",
                 cohesive_traction(p, press, intact).traction[0], p.contact_normal * press[0],
                 1e-15);
  // Damage in shear under a slight opening, then a step to either side of g_N = 0.
  CohesiveState s;
  const double sheared[3] = {0.01 * p.g0_normal, 0.5 * (p.g0_shear + p.gmax_shear), 0};
  cohesive_traction(p, sheared, s);
  check(s.damage_driver > 0 && !s.debonded, n + ", f = 1/8: damaged, not debonded");
  const double d = damage_of(p, s);
  CohesiveState a = s, b = s;
  const double open[3] = {1e-3 * p.g0_normal, sheared[1], 0}, shut[3] = {-1e-3 * p.g0_normal, sheared[1], 0};
  const double k_open = cohesive_traction(p, open, a).traction[0] / open[0];
  const double k_shut = cohesive_traction(p, shut, b).traction[0] / shut[0];
  check_relative(n + ", f = 1/8: a damaged point presses with alpha_N (1 - S_N (1 - f)) (Pa/m)",
                 k_shut, p.contact_normal * (1 - d * (1 - p.released_fraction)), 1e-12);
  check_below(n + ", f = 1/8: opening and contact stiffness of a damaged point differ by at most "
                  "f alpha_N (ratio)",
              std::abs(k_shut - k_open) / (p.released_fraction * p.contact_normal), 1 + 1e-12);
  CohesiveState gone;
  const double far[3] = {2 * p.gmax_normal, 2 * p.gmax_shear, 0};
  cohesive_traction(p, far, gone);
  check(gone.debonded, n + ", f = 1/8: debonded");
  check_relative(n + ", f = 1/8: a debonded point presses with f alpha_N (Pa)",
                 cohesive_traction(p, press, gone).traction[0], p.released_normal * press[0], 1e-15);
  check_energy_identity(p, n + " (f = 1/8)");
  check_kink_record(p, n + " (f = 1/8)");
}
} // namespace

int
main()
{
  for (const auto law :
       {CohesiveParameters::Law::mi_crisfield, CohesiveParameters::Law::benzeggagh_kenane})
  {
    const CohesiveParameters p = parameters(law);
    const std::string n = name(p);
    check_kink_record(p, n);
    check_released_contact(p, n);
    // Pure modes: open to 1.2 x the final gap in 2e5 steps, the onset gap on a step.
    for (int mode = 0; mode < 2; ++mode)
    {
      const double g0 = mode == 0 ? p.g0_normal : p.g0_shear,
                   gmax = mode == 0 ? p.gmax_normal : p.gmax_shear;
      const double strength = mode == 0 ? p.strength_normal : p.strength_shear;
      const double G = mode == 0 ? p.G_Ic : p.G_IIc;
      const unsigned int steps = 200000;
      const double end = 1.2 * gmax;
      CohesiveState s;
      const double a[3] = {0, 0, 0}, b[3] = {mode == 0 ? end : 0, mode == 1 ? end : 0, 0};
      double peak = 0;
      const double w = work(p, s, a, b, steps, &peak);
      const std::string m = mode == 0 ? "mode I" : "mode II";
      check_below(n + ", pure " + m + ": peak traction over the path / strength - 1",
                  peak / strength - 1, 1e-12);
      {
        CohesiveState fresh;
        const double at_onset[3] = {mode == 0 ? g0 : 0, mode == 1 ? g0 : 0, 0};
        check_relative(n + ", pure " + m + ": traction at the onset gap = strength (Pa)",
                       cohesive_traction(p, at_onset, fresh).traction[mode], strength, 1e-12);
      }
      check_relative(n + ", pure " + m + ": work to separation = G_c (J/m^2)", w, G, 1e-6);
      // The recorded release is first order in the step (secant drop at the end gap).
      check_relative(n + ", pure " + m + ": recorded fracture energy (J/m^2)", s.dissipated, G,
                     1e-4);
      check(s.debonded, n + ", pure " + m + ": debonded beyond the final gap");
      // The softening branch: sigma_bar (gmax - g) / (gmax - g0), then unload to the origin
      // and reload on the damaged secant.
      CohesiveState u;
      const double g1 = 0.5 * (g0 + gmax), g2 = 0.75 * (g0 + gmax) - 0.25 * g0;
      double gap[3] = {0, 0, 0};
      const double b1[3] = {mode == 0 ? g1 : 0, mode == 1 ? g1 : 0, 0};
      work(p, u, a, b1, 20000);
      const double t1 = cohesive_traction(p, b1, u).traction[mode];
      check_relative(n + ", " + m + ": softening branch at the mid gap (Pa)", t1,
                     strength * (gmax - g1) / (gmax - g0), 1e-12);
      const double damage = u.damage_driver;
      gap[mode] = 0.5 * g1;
      const double t_half = cohesive_traction(p, gap, u).traction[mode];
      check_relative(n + ", " + m +
                         ": unloading to half the gap halves the traction (secant to the origin)",
                     t_half, 0.5 * t1, 1e-12);
      gap[mode] = g1;
      const double t_back = cohesive_traction(p, gap, u).traction[mode];
      check(std::abs(t_back - t1) <= 1e-12 * t1 && u.damage_driver == damage,
            n + ", " + m + ": reloading to the same gap gives the same traction, no new damage");
      gap[mode] = g2;
      const double t2 = cohesive_traction(p, gap, u).traction[mode];
      check_relative(n + ", " + m + ": beyond it, the original softening branch again (Pa)", t2,
                     strength * (gmax - g2) / (gmax - g0), 1e-12);
    }
    // Proportional mixed-mode openings g_T = r g_N to full debonding.
    for (const double r : {0.3, 1.0, 3.0})
    {
      CohesiveState s;
      const double reach = 1.5 * std::max(p.gmax_normal, p.gmax_shear);
      const double a[3] = {0, 0, 0},
                   b[3] = {reach / std::hypot(1.0, r), r * reach / std::hypot(1.0, r), 0};
      const double w = work(p, s, a, b, 400000);
      // 1e-6: the trapezoid is exact on the linear pieces; the kinks cost O(step^2).
      check_relative(n + fmt(", proportional path g_T/g_N = %g: work = fracture energy the law "
                             "implies (J/m^2)",
                             r),
                     w, proportional_fracture_energy(p, r), 1e-6);
      check(s.debonded, n + fmt(", proportional path %g: debonded", r));
    }
    check_energy_identity(p, n);
    // Compression: the contact penalty, no damage, nothing dissipated.
    {
      CohesiveState s;
      const double g[3] = {-5 * p.g0_normal, 0, 0};
      const auto r = cohesive_traction(p, g, s);
      check_relative(n + ", compression: contact penalty traction (Pa)", r.traction[0],
                     p.contact_normal * g[0], 1e-14);
      check(s.damage_driver == 0 && s.dissipated == 0 && !s.debonded,
            n + ", compression: no damage");
    }
    // Friction: debond in mode II, press with p = 50 MPa, slide back and forth.
    {
      CohesiveState s;
      const double a[3] = {0, 0, 0}, b[3] = {0, 1.1 * p.gmax_shear, 0};
      work(p, s, a, b, 5000);
      check(s.debonded, n + ", friction: debonded in mode II");
      const double pressure = 50e6, gn = -pressure / p.contact_normal,
                   limit = p.friction * pressure;
      const double g_fail = s.slip[0];
      double g[3] = {gn, g_fail, 0};
      double t = cohesive_traction(p, g, s).traction[1];
      // Stick: below mu p the traction is alpha_T times the displacement since failure.
      g[1] = g_fail + 0.5 * limit / p.contact_shear;
      t = cohesive_traction(p, g, s).traction[1];
      check_relative(n + ", friction: stick below mu p (Pa)", t, 0.5 * limit, 1e-9);
      // Slide at exactly mu p, in small steps: the frictional work of a step is the
      // trapezoid of the traction over its slip, mu p x slip once it slides.
      const double from[3] = {gn, g[1], 0}, to[3] = {gn, g_fail + 10 * limit / p.contact_shear, 0};
      work(p, s, from, to, 9500);
      g[1] = to[1];
      t = cohesive_traction(p, g, s).traction[1];
      check_relative(n + ", friction: sliding at mu p (Pa)", t, limit, 1e-12);
      const double w_slide = s.friction_work;
      // 1e-6: the step that goes from stick to sliding counts half its slip at the
      // traction it starts from.
      check_relative(n + ", friction: work of sliding mu p x slip (J/m^2)", w_slide,
                     limit * 9 * limit / p.contact_shear, 1e-6);
      // Reversal: elastic unloading first, then sliding the other way at -mu p.
      g[1] -= 1.0 * limit / p.contact_shear;
      t = cohesive_traction(p, g, s).traction[1];
      check_below(n + ", friction: reversal by mu p / alpha_T unloads elastically to zero traction "
                      "(|t| / mu p)",
                  std::abs(t) / limit, 1e-9);
      g[1] -= 5 * limit / p.contact_shear;
      t = cohesive_traction(p, g, s).traction[1];
      check_relative(n + ", friction: sliding back at -mu p (Pa)", t, -limit, 1e-12);
      check(s.friction_work > w_slide, n + ", friction: sliding back adds frictional work");
      // No pressure, no friction.
      g[0] = 0.1 * p.gmax_normal;
      t = cohesive_traction(p, g, s).traction[1];
      check(t == 0 && cohesive_traction(p, g, s).traction[0] == 0,
            n + ", friction: open debonded point carries nothing");
    }
  }
  return finish();
}
