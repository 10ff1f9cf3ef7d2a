// Hoffman plasticity at one point: the yield surface passes through every strength,
// uniaxial and pure-shear stress paths plateau exactly at the strengths (also for a
// ply at 30 degrees), the return lands on the surface with flow along dPhi/dsigma,
// large increments converge, and the elastic predictor is kept below yield.
#include "test_tools.h"

#include <plydem/material/hoffman.h>
#include <plydem/scene/materials.h>

#include <Eigen/Dense>

#include <random>

using namespace plydem;
using namespace plydem::test;

namespace
{
const OrthotropicMaterial &
t300()
{
  return material_presets()[0];
}

HoffmanModel
model(double angle_degrees, double hardening = 0)
{
  return make_hoffman_model(ply_stiffness(t300()), t300().strengths, angle_degrees * M_PI / 180,
                            hardening, 1e-12, 50, 64, "T300/976");
}

/// Laminate-frame point: plastic strain and kappa, driven by total strain.
struct Point
{
  const HoffmanModel &m;
  std::array<double, 36> C; // laminate frame
  double ep[6] = {0, 0, 0, 0, 0, 0}, kappa = 0, dissipation = 0;

  /// Stress for total strain e without committing the state.
  void
  stress(const double e[6], double s[6], bool commit)
  {
    double ep_t[6], k = kappa, d = 0;
    for (int i = 0; i < 6; ++i)
      ep_t[i] = ep[i];
    for (int i = 0; i < 6; ++i)
    {
      s[i] = 0;
      for (int j = 0; j < 6; ++j)
        s[i] += C[6 * i + j] * (e[j] - ep_t[j]);
    }
    double sp[6];
    rotate_stress_z(s, m.angle, sp);
    if (hoffman_index(m, sp, 1 + m.hardening * k) > 1 + m.tolerance)
      hoffman_update(m, s, ep_t, k, d);
    if (commit)
    {
      for (int i = 0; i < 6; ++i)
        ep[i] = ep_t[i];
      kappa = k;
      dissipation += d;
    }
  }
};

/**
 * Drives a point along the stress direction d (laminate frame): the work-conjugate
 * strain e . d grows in steps (it grows in plastic flow too, since sigma . d eps_p > 0;
 * the strain along C^-1 d does not: at Xt the Hoffman flow is mostly lateral), while
 * Newton with backtracking holds the stress components normal to d at zero. Returns
 * lambda of the final sigma = lambda d.
 */
double
drive(const HoffmanModel &m,
      const double d_in[6],
      double strain_end,
      unsigned int steps,
      double stress_scale,
      double *kappa = nullptr)
{
  Point p{m, rotate_about_z(m.C, m.angle)};
  Eigen::Matrix<double, 6, 1> d;
  for (int i = 0; i < 6; ++i)
    d(i) = d_in[i];
  const double length = d.norm();
  d /= length;
  // An orthonormal basis whose first vector is d (Householder of d).
  const Eigen::Matrix<double, 6, 6> Q =
      Eigen::HouseholderQR<Eigen::Matrix<double, 6, 1>>(d).householderQ();
  Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero(), sv;
  auto residual = [&](const Eigen::Matrix<double, 6, 1> &x, double target)
  {
    double ex[6], sx[6];
    for (int i = 0; i < 6; ++i)
      ex[i] = x(i);
    p.stress(ex, sx, false);
    Eigen::Matrix<double, 6, 1> s6, r;
    for (int i = 0; i < 6; ++i)
      s6(i) = sx[i];
    const Eigen::Matrix<double, 6, 1> proj = Q.transpose() * s6;
    // Dimensionless: strain over the final strain, stress over the strength.
    r(0) = (x.dot(d) - target) / strain_end;
    for (int i = 1; i < 6; ++i)
      r(i) = proj(i) / stress_scale;
    return r;
  };
  for (unsigned int k = 1; k <= steps; ++k)
  {
    const double target = strain_end * k / steps;
    for (int it = 0; it < 50; ++it)
    {
      const auto r = residual(e, target);
      if (r.norm() < 1e-14)
        break;
      Eigen::Matrix<double, 6, 6> J;
      for (int j = 0; j < 6; ++j)
      {
        Eigen::Matrix<double, 6, 1> xp = e, xm = e;
        const double h = 1e-7 * strain_end;
        xp(j) += h;
        xm(j) -= h;
        J.col(j) = (residual(xp, target) - residual(xm, target)) / (2 * h);
      }
      const Eigen::Matrix<double, 6, 1> step = J.partialPivLu().solve(r);
      double lambda = 1;
      while (lambda > 1e-6 && residual(e - lambda * step, target).norm() >= r.norm())
        lambda *= 0.5;
      e -= lambda * step;
    }
    double ex[6], s[6];
    for (int i = 0; i < 6; ++i)
      ex[i] = e(i);
    p.stress(ex, s, true);
    for (int i = 0; i < 6; ++i)
      sv(i) = s[i];
  }
  const Eigen::Matrix<double, 6, 1> normal = sv - sv.dot(d) * d;
  if (normal.norm() > 1e-10 * stress_scale)
    std::printf("drive: the stress normal to the path is %.3g Pa\n", normal.norm());
  if (kappa)
    *kappa = p.kappa;
  // The Voigt vector of a rotated unit stress is not of unit length.
  return sv.dot(d) / length;
}
} // namespace

int
main()
{
  const auto &st = t300().strengths;
  const HoffmanModel m0 = model(0);
  // The surface passes through each strength: F(strength e_i) = 1.
  const double strengths[9] = {st.Xt, -st.Xc, st.Yt, -st.Yc, st.Zt, -st.Zc, st.S23, st.S13, st.S12};
  const int component[9] = {0, 0, 1, 1, 2, 2, 3, 4, 5};
  const char *label[9] = {"Xt", "-Xc", "Yt", "-Yc", "Zt", "-Zc", "S23", "S13", "S12"};
  for (int k = 0; k < 9; ++k)
  {
    double s[6] = {0, 0, 0, 0, 0, 0};
    s[component[k]] = strengths[k];
    check_relative(std::string("Hoffman index at sigma = ") + label[k], hoffman_index(m0, s), 1.0,
                   1e-12);
  }

  // Stress paths: uniaxial and pure shear plateau at the strength (perfect
  // plasticity), driven to three times the yield strain; at 0 and at 30 degrees.
  for (const double angle : {0.0, 30.0})
  {
    const HoffmanModel m = model(angle);
    for (int k = 0; k < 9; ++k)
    {
      double d_ply[6] = {0, 0, 0, 0, 0, 0}, d[6];
      d_ply[component[k]] = strengths[k] > 0 ? 1 : -1;
      rotate_stress_z(d_ply, -m.angle, d); // ply-frame direction in the laminate frame
      // Yield strain along the path, from the ply compliance.
      double eps_y = 0;
      for (int j = 0; j < 6; ++j)
        eps_y = std::max(eps_y, std::abs(m.S[6 * component[k] + j] * std::abs(strengths[k])));
      const double plateau = drive(m, d, 3 * eps_y, 60, std::abs(strengths[k]));
      check_relative(fmt("%g degree ply: ", angle) + label[k] + " path plateau (Pa)", plateau,
                     std::abs(strengths[k]), 1e-8);
    }
  }

  // Returns from random trial stresses 1.01 to 100 times beyond yield (ply frame).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> r(-1, 1);
  double worst_phi = 0, worst_flow = 0, worst_equation = 0;
  unsigned int max_iterations = 0, max_substeps = 0, failed = 0, cases = 0;
  for (const double factor : {1.01, 1.5, 3.0, 10.0, 30.0, 100.0})
    for (int sample = 0; sample < 200; ++sample)
    {
      double dir[6], trial[6], start[6] = {0, 0, 0, 0, 0, 0}, sigma[6], dep[6], dk;
      for (int i = 0; i < 6; ++i)
        dir[i] = r(rng) * (i < 3 ? 1.0 : 0.3);
      // Scale to the surface along dir, then beyond.
      double a2, a1;
      hoffman_terms(m0, dir, a2, a1);
      const double t = (-a1 + std::sqrt(a1 * a1 + 4 * a2)) / (2 * a2);
      for (int i = 0; i < 6; ++i)
        trial[i] = factor * t * dir[i];
      const ReturnStatus status = hoffman_return(m0, start, trial, 0, sigma, dep, dk);
      ++cases;
      if (status.code != ReturnStatus::plastic)
      {
        ++failed;
        continue;
      }
      max_iterations = std::max(max_iterations, status.iterations);
      max_substeps = std::max(max_substeps, status.substeps);
      // |Phi| relative to the size of its quadratic and linear terms.
      double quad, lin;
      hoffman_terms(m0, sigma, quad, lin);
      worst_phi =
          std::max(worst_phi, std::abs(quad + lin - 1) / (1 + std::abs(quad) + std::abs(lin)));
      // Flow along dPhi/dsigma = P sigma + p: |dep x n| / (|dep| |n|) via the Gram form.
      double n[6], nn = 0, dd = 0, dn = 0, eq = 0, tn = 0;
      for (int i = 0; i < 6; ++i)
      {
        n[i] = m0.p[i];
        for (int j = 0; j < 6; ++j)
          n[i] += m0.P[6 * i + j] * sigma[j];
      }
      for (int i = 0; i < 6; ++i)
      {
        nn += n[i] * n[i];
        dd += dep[i] * dep[i];
        dn += dep[i] * n[i];
        // Backward Euler: sigma_trial - sigma = C d eps_p (exact only without substeps).
        double c = 0;
        for (int j = 0; j < 6; ++j)
          c += m0.C[6 * i + j] * dep[j];
        eq = std::max(eq, std::abs(trial[i] - sigma[i] - c));
        tn = std::max(tn, std::abs(trial[i]));
      }
      // Both hold for a single backward Euler step (substeps add several directions).
      if (status.substeps == 1)
      {
        worst_flow = std::max(worst_flow, 1 - dn / std::sqrt(nn * dd));
        worst_equation = std::max(worst_equation, eq / tn);
      }
    }
  check(failed == 0, "returns from 1.01 to 100 times beyond yield: " + std::to_string(cases) +
                         " cases, " + std::to_string(failed) + " failed; at most " +
                         std::to_string(max_iterations) + " Newton iterations and " +
                         std::to_string(max_substeps) + " substep(s)");
  check_below("after the return |Phi| / (1 + |quadratic| + |linear part|)", worst_phi, 1e-10);
  check_below("plastic flow along dPhi/dsigma: 1 - cos(angle)", worst_flow, 1e-12);
  check_below("backward Euler equation sigma_trial - sigma = C d eps_p (relative)", worst_equation,
              1e-10);

  // Below yield the predictor is returned unchanged.
  {
    double trial[6] = {0.5 * st.Xt, 0.3 * st.Yt, 0, 0, 0, 0.2 * st.S12},
           start[6] = {0, 0, 0, 0, 0, 0}, sigma[6], dep[6], dk;
    const ReturnStatus status = hoffman_return(m0, start, trial, 0, sigma, dep, dk);
    bool same = status.code == ReturnStatus::elastic;
    for (int i = 0; i < 6; ++i)
      same = same && sigma[i] == trial[i] && dep[i] == 0;
    check(same,
          "below yield: elastic status, trial stress returned bit for bit, no plastic strain");
  }

  // Hardening: the surface grows as 1 + h kappa.
  {
    const HoffmanModel mh = model(0, 20.0);
    double d[6] = {1, 0, 0, 0, 0, 0};
    const double eps_y = st.Xt / t300().E1;
    double kappa = 0;
    const double end = drive(mh, d, 5 * eps_y, 100, st.Xt, &kappa);
    // Every strength scales with 1 + h kappa, so the uniaxial plateau is Xt (1 + h kappa).
    check_relative(fmt("hardening h = 20, kappa = %.4g: uniaxial stress / Xt", kappa), end / st.Xt,
                   1 + 20 * kappa, 1e-8);
  }
  return finish();
}
