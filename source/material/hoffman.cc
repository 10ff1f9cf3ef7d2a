#include <plydem/material/hoffman.h>

#include <deal.II/base/exceptions.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <string>

namespace plydem
{
namespace
{
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Mat6
as_matrix(const std::array<double, 36> &a)
{
  Mat6 m;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      m(i, j) = a[6 * i + j];
  return m;
}

std::array<double, 36>
as_array(const Mat6 &m)
{
  std::array<double, 36> a;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      a[6 * i + j] = m(i, j);
  return a;
}

/// A = (S + d_lambda P)^-1 of the normal 3 x 3 blocks, by cofactors.
inline void
normal_block_inverse(const double (&Sn)[3][3], const double (&Pn)[3][3], const double d_lambda,
                     double (&A)[3][3])
{
  double M[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      M[i][j] = Sn[i][j] + d_lambda * Pn[i][j];
  A[0][0] = M[1][1] * M[2][2] - M[1][2] * M[2][1];
  A[0][1] = M[0][2] * M[2][1] - M[0][1] * M[2][2];
  A[0][2] = M[0][1] * M[1][2] - M[0][2] * M[1][1];
  A[1][1] = M[0][0] * M[2][2] - M[0][2] * M[2][0];
  A[1][2] = M[0][2] * M[1][0] - M[0][0] * M[1][2];
  A[2][2] = M[0][0] * M[1][1] - M[0][1] * M[1][0];
  const double det = M[0][0] * A[0][0] + M[0][1] * (M[1][2] * M[2][0] - M[1][0] * M[2][2]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  A[1][0] = A[0][1];
  A[2][0] = A[0][2];
  A[2][1] = A[1][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      A[i][j] /= det;
}

/**
 * Single return from sigma_trial at fixed strength scale s; false if Newton fails.
 * In the ply frame the compliance S and the Hoffman matrix P are block diagonal (a
 * 3 x 3 normal block and three uncoupled shears), so A = (S + d_lambda P)^-1 of
 * eqs. 27 and 29 takes one 3 x 3 inverse and three divisions.
 */
bool
return_fixed_scale(const HoffmanModel &m,
                   const Vec6 &sigma_trial,
                   const double s,
                   Vec6 &sigma,
                   double &d_lambda,
                   unsigned int &iterations)
{
  const double s2 = s * s;
  double Pn[3][3], Sn[3][3], pn[3], en[3], Ps[3], Ss[3], es[3];
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      Pn[i][j] = m.P[6 * i + j] / s2;
      Sn[i][j] = m.S[6 * i + j];
    }
    pn[i] = m.p[i] / s;
    Ps[i] = m.P[6 * (i + 3) + i + 3] / s2;
    Ss[i] = m.S[6 * (i + 3) + i + 3];
  }
  // Elastic trial strain eps_trial = S sigma_trial.
  for (int i = 0; i < 3; ++i)
  {
    en[i] = 0;
    for (int j = 0; j < 3; ++j)
      en[i] += Sn[i][j] * sigma_trial(j);
    es[i] = Ss[i] * sigma_trial(i + 3);
  }
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  d_lambda = 0;
  for (unsigned int k = 0; k < m.max_iterations; ++k)
  {
    ++iterations;
    // A_n = (S_n + d_lambda P_n)^-1 (symmetric positive definite).
    double A[3][3];
    normal_block_inverse(Sn, Pn, d_lambda, A);
    // sigma = A (eps_trial - d_lambda p), eq. 27.
    double sn[3], ss[3], a_s[3];
    for (int i = 0; i < 3; ++i)
    {
      sn[i] = 0;
      for (int j = 0; j < 3; ++j)
        sn[i] += A[i][j] * (en[j] - d_lambda * pn[j]);
      a_s[i] = 1 / (Ss[i] + d_lambda * Ps[i]);
      ss[i] = a_s[i] * es[i];
    }
    double quadratic = 0, linear = 0, nn[3], ns[3];
    for (int i = 0; i < 3; ++i)
    {
      double r = 0;
      for (int j = 0; j < 3; ++j)
        r += Pn[i][j] * sn[j];
      nn[i] = r + pn[i];
      ns[i] = Ps[i] * ss[i];
      quadratic += 0.5 * (sn[i] * r + ss[i] * ns[i]);
      linear += pn[i] * sn[i];
    }
    for (int i = 0; i < 3; ++i)
    {
      sigma(i) = sn[i];
      sigma(i + 3) = ss[i];
    }
    const double phi = quadratic + linear - 1;
    // Relative to the size of the terms: far out on the open Hoffman surface the
    // quadratic and linear parts are large and cancel, and round-off grows with them.
    if (std::abs(phi) <= m.tolerance * (1 + std::abs(quadratic) + std::abs(linear)))
      return true;
    if (phi > 0)
      lo = d_lambda;
    else
      hi = d_lambda;
    // dPhi/d d_lambda = -n^T A n with n = P sigma + p, eq. 29.
    double dphi = 0;
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
        dphi -= nn[i] * A[i][j] * nn[j];
      dphi -= ns[i] * a_s[i] * ns[i];
    }
    double next = d_lambda - phi / dphi; // eq. 28
    // Keep Newton inside the bracket [lo, hi]; Phi decreases with d_lambda.
    if (!std::isfinite(next) || next <= lo || next >= hi)
      next = std::isfinite(hi) ? 0.5 * (lo + hi)
                               : (lo > 0 ? 2 * lo : 1e-30 + 2 * std::abs(phi / dphi));
    d_lambda = next;
  }
  return false;
}

/// Return with hardening: fixed point on the strength scale s = 1 + h kappa.
bool
return_once(const HoffmanModel &m,
            const Vec6 &sigma_trial,
            const double kappa,
            Vec6 &sigma,
            Vec6 &d_eps_p,
            double &d_kappa,
            unsigned int &iterations)
{
  d_kappa = 0;
  for (unsigned int outer = 0; outer < 100; ++outer)
  {
    const double s = 1 + m.hardening * (kappa + d_kappa);
    double d_lambda;
    if (!return_fixed_scale(m, sigma_trial, s, sigma, d_lambda, iterations))
      return false;
    Vec6 p;
    for (unsigned int i = 0; i < 6; ++i)
      p(i) = m.p[i] / s;
    d_eps_p = d_lambda * (as_matrix(m.P) / (s * s) * sigma + p); // eq. 26
    const double norm2 = d_eps_p.head<3>().squaredNorm() + 0.5 * d_eps_p.tail<3>().squaredNorm();
    const double dk = std::sqrt(2.0 / 3.0 * norm2);
    if (m.hardening == 0 || std::abs(dk - d_kappa) <= 1e-14 * (1e-30 + dk))
    {
      d_kappa = dk;
      return true;
    }
    d_kappa = dk;
  }
  return false;
}
} // namespace

HoffmanModel
make_hoffman_model(const std::array<double, 36> &ply_C,
                   const HoffmanStrengths &st,
                   const double angle,
                   const double hardening,
                   const double tolerance,
                   const unsigned int max_iterations,
                   const unsigned int max_substeps,
                   const char *material_name)
{
  using dealii::ExcMessage;
  const std::string name = material_name;
  for (const double v : {st.Xt, st.Xc, st.Yt, st.Yc, st.Zt, st.Zc, st.S12, st.S13, st.S23})
    AssertThrow(v > 0, ExcMessage("material '" + name +
                                  "': Hoffman plasticity needs all nine strengths Xt, Xc, Yt, Yc, "
                                  "Zt, Zc, S12, S13, S23 > 0"));
  HoffmanModel m;
  m.angle = angle;
  m.hardening = hardening;
  m.tolerance = tolerance;
  m.max_iterations = max_iterations;
  m.max_substeps = max_substeps;
  const double X = 1 / (st.Xt * st.Xc), Y = 1 / (st.Yt * st.Yc), Z = 1 / (st.Zt * st.Zc);
  // Hoffman's C1..C3 on (s2-s3)^2, (s3-s1)^2, (s1-s2)^2; the paper's alpha_23, alpha_13,
  // alpha_12 of eq. 24 with sigma_bar = 1.
  const double C1 = 0.5 * (Y + Z - X), C2 = 0.5 * (Z + X - Y), C3 = 0.5 * (X + Y - Z);
  Mat6 P = Mat6::Zero();
  P(0, 0) = 2 * (C2 + C3);
  P(1, 1) = 2 * (C1 + C3);
  P(2, 2) = 2 * (C1 + C2);
  P(0, 1) = P(1, 0) = -2 * C3;
  P(0, 2) = P(2, 0) = -2 * C2;
  P(1, 2) = P(2, 1) = -2 * C1;
  // Shear: 1/2 P_ii t^2 = t^2 / S^2 (eq. 22: 6 alpha_44 with alpha_44 = 1 / (3 S12^2)).
  P(3, 3) = 2 / (st.S23 * st.S23);
  P(4, 4) = 2 / (st.S13 * st.S13);
  P(5, 5) = 2 / (st.S12 * st.S12);
  Eigen::SelfAdjointEigenSolver<Mat6> es(P, Eigen::EigenvaluesOnly);
  AssertThrow(es.eigenvalues().minCoeff() >= -1e-12 * es.eigenvalues().maxCoeff(),
              ExcMessage("material '" + name +
                         "': these strengths give a Hoffman criterion whose quadratic part is not "
                         "positive semi-definite (an open, non-convex yield surface)"));
  m.P = as_array(P);
  m.p = {{1 / st.Xt - 1 / st.Xc, 1 / st.Yt - 1 / st.Yc, 1 / st.Zt - 1 / st.Zc, 0, 0, 0}};
  m.C = ply_C;
  m.S = as_array(as_matrix(ply_C).inverse());

  // Laminate-frame coefficients: with sigma' = T sigma, P_g = T^T P T, p_g = T^T p.
  Mat6 T;
  for (unsigned int j = 0; j < 6; ++j)
  {
    double e[6] = {0, 0, 0, 0, 0, 0}, r[6];
    e[j] = 1;
    rotate_stress_z(e, angle, r);
    for (unsigned int i = 0; i < 6; ++i)
      T(i, j) = r[i];
  }
  m.P_global = as_array(T.transpose() * P * T);
  // Monoclinic like the stiffness (the element kernel skips these products).
  for (const unsigned int I : {0u, 1u, 2u, 5u})
    for (const unsigned int J : {3u, 4u})
      m.P_global[6 * I + J] = m.P_global[6 * J + I] = 0;
  Vec6 p;
  for (unsigned int i = 0; i < 6; ++i)
    p(i) = m.p[i];
  const Vec6 pg = T.transpose() * p;
  for (unsigned int i = 0; i < 6; ++i)
    m.p_global[i] = pg(i);
  return m;
}

double
hoffman_index(const HoffmanModel &m, const double sigma[6], const double s)
{
  double quadratic, linear;
  hoffman_terms(m, sigma, quadratic, linear);
  return quadratic / (s * s) + linear / s;
}

void
hoffman_terms(const HoffmanModel &m, const double sigma[6], double &quadratic, double &linear)
{
  quadratic = linear = 0;
  for (unsigned int i = 0; i < 6; ++i)
  {
    double r = 0;
    for (unsigned int j = 0; j < 6; ++j)
      r += m.P[6 * i + j] * sigma[j];
    quadratic += 0.5 * sigma[i] * r;
    linear += m.p[i] * sigma[i];
  }
}

ReturnStatus
hoffman_return(const HoffmanModel &m,
               const double sigma_start[6],
               const double sigma_trial[6],
               const double kappa,
               double sigma[6],
               double d_eps_p[6],
               double &d_kappa)
{
  ReturnStatus status;
  d_kappa = 0;
  for (unsigned int i = 0; i < 6; ++i)
  {
    sigma[i] = sigma_trial[i];
    d_eps_p[i] = 0;
  }
  if (hoffman_index(m, sigma_trial, 1 + m.hardening * kappa) <= 1 + m.tolerance)
    return status;
  status.code = ReturnStatus::plastic;
  Vec6 start = Vec6::Zero(), increment;
  for (unsigned int i = 0; i < 6; ++i)
    increment(i) = sigma_trial[i];
  // Substepping: n equal parts of the elastic trial increment C d eps, each returned.
  // The first try (n = 1) is the full backward Euler step from the trial stress and
  // needs no start.
  for (unsigned int n = 1; n <= m.max_substeps; n *= 2)
  {
    if (n == 2)
    {
      // The start of the increment: the given one, or where the radial path from the
      // unstressed state to the trial stress meets the current surface (admissible).
      double a2, a1, t = 1;
      hoffman_terms(m, sigma_trial, a2, a1);
      const double sc = 1 + m.hardening * kappa;
      a2 /= sc * sc;
      a1 /= sc;
      // a2 t^2 + a1 t - 1 = 0 for the scale t in (0, 1] of the trial stress.
      if (!sigma_start)
        t = std::min(
            1.0, std::max(0.0, a2 > 0 ? (-a1 + std::sqrt(a1 * a1 + 4 * a2)) / (2 * a2) : 1 / a1));
      for (unsigned int i = 0; i < 6; ++i)
      {
        start(i) = sigma_start ? sigma_start[i] : t * sigma_trial[i];
        increment(i) = sigma_trial[i] - start(i);
      }
    }
    status.substeps = n;
    Vec6 s = start, dep_total = Vec6::Zero();
    double k = kappa;
    bool ok = true;
    for (unsigned int j = 0; j < n && ok; ++j)
    {
      const Vec6 trial = s + increment / n;
      double F[6];
      for (unsigned int i = 0; i < 6; ++i)
        F[i] = trial(i);
      if (hoffman_index(m, F, 1 + m.hardening * k) <= 1 + m.tolerance)
      {
        s = trial;
        continue;
      }
      Vec6 sig, dep;
      double dk;
      ok = return_once(m, trial, k, sig, dep, dk, status.iterations);
      if (ok)
      {
        s = sig;
        dep_total += dep;
        k += dk;
      }
    }
    if (ok)
    {
      for (unsigned int i = 0; i < 6; ++i)
      {
        sigma[i] = s(i);
        d_eps_p[i] = dep_total(i);
      }
      d_kappa = k - kappa;
      return status;
    }
  }
  status.code = ReturnStatus::failed;
  return status;
}

void
rotate_stress_z(const double in[6], const double angle, double out[6])
{
  const double c = std::cos(angle), s = std::sin(angle);
  const double s11 = in[0], s22 = in[1], s33 = in[2], s23 = in[3], s13 = in[4], s12 = in[5];
  out[0] = c * c * s11 + s * s * s22 + 2 * c * s * s12;
  out[1] = s * s * s11 + c * c * s22 - 2 * c * s * s12;
  out[2] = s33;
  out[3] = -s * s13 + c * s23;
  out[4] = c * s13 + s * s23;
  out[5] = -c * s * s11 + c * s * s22 + (c * c - s * s) * s12;
}

void
rotate_strain_z(const double in[6], const double angle, double out[6])
{
  // Engineering to tensor shears, rotate as a tensor, back.
  const double t[6] = {in[0], in[1], in[2], 0.5 * in[3], 0.5 * in[4], 0.5 * in[5]};
  rotate_stress_z(t, angle, out);
  out[3] *= 2;
  out[4] *= 2;
  out[5] *= 2;
}

ReturnStatus
hoffman_update(const HoffmanModel &m,
               double stress[6],
               double plastic_strain[6],
               double &kappa,
               double &dissipation_density)
{
  double trial[6], sigma[6], dep[6], dep_global[6];
  rotate_stress_z(stress, m.angle, trial);
  // The stress of the previous step is not stored: substeps start on the radial path.
  double dk;
  const ReturnStatus status = hoffman_return(m, nullptr, trial, kappa, sigma, dep, dk);
  if (status.code == ReturnStatus::elastic)
    return status;
  rotate_stress_z(sigma, -m.angle, stress);
  rotate_strain_z(dep, -m.angle, dep_global);
  for (unsigned int i = 0; i < 6; ++i)
  {
    plastic_strain[i] += dep_global[i];
    dissipation_density += sigma[i] * dep[i];
  }
  kappa += dk;
  return status;
}
} // namespace plydem
