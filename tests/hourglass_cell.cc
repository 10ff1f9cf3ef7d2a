// The hourglass control of one-point hexahedra (doc/theory.md §2c), cell by cell:
// - on a distorted cell the hourglass amplitudes of every linear field (rigid motions,
//   constant strains) vanish: no hourglass force in a patch test or a rigid rotation;
// - on a parallelepiped the hourglass vectors pick out the patterns (gamma . h = delta);
// - a rectangular cell in pure bending (u_x = kappa x z at the nodes, nu = 0) holds the
//   exact bending energy E kappa^2 a b c^3 / 24, where the fully integrated trilinear
//   cell locks (its parasitic shear adds G a^2 / (E c^2) of it: 8 times, a = 4 c);
// - the hourglass stiffness is symmetric and positive semi-definite, and positive on the
//   twelve hourglass amplitudes of a cube.
#include <plydem/solver/hourglass.h>

#include <Eigen/Dense>

#include "test_tools.h"

using namespace plydem;
using namespace plydem::test;

namespace
{
/// Isotropic Voigt stiffness (engineering shear).
std::array<double, 36>
isotropic(const double E, const double nu)
{
  std::array<double, 36> C{};
  const double l = E * nu / ((1 + nu) * (1 - 2 * nu)), m = E / (2 * (1 + nu));
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
      C[6 * i + j] = l;
    C[6 * i + i] = l + 2 * m;
    C[6 * (i + 3) + i + 3] = m;
  }
  return C;
}

/// Vertices of the box [0, a] x [0, b] x [0, c] in deal.II's lexicographic order, each
/// moved by @p jitter times a fixed pseudo-random offset.
std::array<double, 24>
box(const double a, const double b, const double c, const double jitter = 0)
{
  std::array<double, 24> X;
  const double d[8][3] = {{0.11, -0.07, 0.05}, {-0.09, 0.13, -0.04}, {0.06, 0.08, 0.12},
                          {-0.12, -0.05, 0.07}, {0.04, 0.1, -0.11}, {0.13, -0.12, 0.03},
                          {-0.06, 0.02, -0.08}, {0.08, -0.1, 0.1}};
  for (unsigned int v = 0; v < 8; ++v)
  {
    X[3 * v] = (v & 1 ? a : 0) + jitter * a * d[v][0];
    X[3 * v + 1] = (v & 2 ? b : 0) + jitter * b * d[v][1];
    X[3 * v + 2] = (v & 4 ? c : 0) + jitter * c * d[v][2];
  }
  return X;
}

/// Hourglass amplitudes of the nodal field @p u (3 per node).
std::array<double, 12>
amplitudes(const HourglassCell &h, const double *u)
{
  std::array<double, 12> q{};
  for (unsigned int alpha = 0; alpha < n_hourglass_modes; ++alpha)
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int i = 0; i < 3; ++i)
        q[3 * alpha + i] += h.gamma[alpha * 8 + a] * u[3 * a + i];
  return q;
}

double
energy(const HourglassCell &h, const std::array<double, 12> &q)
{
  double e = 0;
  for (unsigned int r = 0; r < 12; ++r)
    for (unsigned int c = 0; c < 12; ++c)
      e += 0.5 * q[r] * h.K[12 * r + c] * q[c];
  return e;
}

void
linear_fields()
{
  const auto X = box(2e-3, 1e-3, 0.5e-3, 1.0);
  const HourglassCell h = hourglass_cell(X.data(), isotropic(70e9, 0.3).data()).hourglass;
  // A rigid rotation (finite: 0.3 rad about an oblique axis) plus a translation, and a
  // general affine field.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d A;
  A << 1e-3, -2e-4, 5e-4, 3e-4, -7e-4, 1e-4, -4e-4, 6e-4, 2e-3;
  double worst = 0;
  for (const Eigen::Matrix3d &M : {Eigen::Matrix3d(R - Eigen::Matrix3d::Identity()), A})
  {
    std::array<double, 24> u;
    for (unsigned int a = 0; a < 8; ++a)
    {
      const Eigen::Vector3d x(X[3 * a], X[3 * a + 1], X[3 * a + 2]);
      const Eigen::Vector3d v = M * x + Eigen::Vector3d(1e-4, -2e-4, 3e-4);
      for (unsigned int i = 0; i < 3; ++i)
        u[3 * a + i] = v(i);
    }
    for (const double q : amplitudes(h, u.data()))
      worst = std::max(worst, std::abs(q));
  }
  // Round-off of amplitudes of fields of size ~1e-3 m.
  check_below("distorted cell: largest hourglass amplitude of a rigid rotation or an affine field (m)",
              worst, 1e-17);
}

void
patterns()
{
  const auto X = box(2e-3, 1e-3, 0.5e-3);
  const HourglassCell h = hourglass_cell(X.data(), isotropic(70e9, 0.3).data()).hourglass;
  double worst = 0;
  for (unsigned int alpha = 0; alpha < n_hourglass_modes; ++alpha)
    for (unsigned int beta = 0; beta < n_hourglass_modes; ++beta)
    {
      double d = 0;
      for (unsigned int a = 0; a < 8; ++a)
      {
        const double s[3] = {a & 1 ? 1.0 : -1.0, a & 2 ? 1.0 : -1.0, a & 4 ? 1.0 : -1.0};
        const double hb[4] = {s[0] * s[1], s[1] * s[2], s[0] * s[2], s[0] * s[1] * s[2]};
        d += h.gamma[alpha * 8 + a] * hb[beta];
      }
      worst = std::max(worst, std::abs(d - (alpha == beta)));
    }
  check_below("box: |gamma_a . h_b - delta_ab|", worst, 1e-14);

  Eigen::Matrix<double, 12, 12> K;
  for (unsigned int r = 0; r < 12; ++r)
    for (unsigned int c = 0; c < 12; ++c)
      K(r, c) = h.K[12 * r + c];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(K);
  check_below("box: asymmetry of K_hg / its largest entry", (K - K.transpose()).norm() / K.norm(),
              1e-15);
  // Every pattern strains the cell in the incompatible-mode element: no zero-energy mode
  // is left to the one-point cell.
  check(es.eigenvalues().minCoeff() > 1e-6 * es.eigenvalues().maxCoeff(),
        fmt("box: K_hg positive definite on the twelve amplitudes (smallest / largest "
            "eigenvalue %.3g)",
            es.eigenvalues().minCoeff() / es.eigenvalues().maxCoeff()));
}

/// The fully integrated trilinear cell's energy of the nodal field u (2 x 2 x 2 Gauss).
double
full_energy(const std::array<double, 24> &X, const std::array<double, 36> &C, const double *u)
{
  const double p = 1 / std::sqrt(3.0);
  double e = 0;
  for (unsigned int k = 0; k < 8; ++k)
  {
    const double xi[3] = {k & 1 ? p : -p, k & 2 ? p : -p, k & 4 ? p : -p};
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero(), H = Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 8, 3> g;
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int d = 0; d < 3; ++d)
      {
        double v = ((a >> d) & 1 ? 1.0 : -1.0) / 8;
        for (unsigned int f = 0; f < 3; ++f)
          if (f != d)
            v *= 1 + ((a >> f) & 1 ? 1.0 : -1.0) * xi[f];
        g(a, d) = v;
      }
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          J(i, j) += X[3 * a + i] * g(a, j);
    const Eigen::Matrix3d Jit = J.inverse().transpose();
    for (unsigned int a = 0; a < 8; ++a)
    {
      const Eigen::Vector3d d = Jit * g.row(a).transpose();
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          H(i, j) += u[3 * a + i] * d(j);
    }
    const double eps[6] = {H(0, 0), H(1, 1), H(2, 2), H(1, 2) + H(2, 1), H(0, 2) + H(2, 0),
                           H(0, 1) + H(1, 0)};
    for (unsigned int I = 0; I < 6; ++I)
      for (unsigned int L = 0; L < 6; ++L)
        e += 0.5 * eps[I] * C[6 * I + L] * eps[L] * J.determinant();
  }
  return e;
}

void
pure_bending()
{
  const double a = 2e-3, b = 1e-3, c = 0.5e-3, E = 70e9, kappa = 1;
  const auto X = box(a, b, c);
  const auto C = isotropic(E, 0);
  const HourglassCell h = hourglass_cell(X.data(), C.data()).hourglass;
  // u_x = kappa (x - a/2) (z - c/2): pure bending about y; with nu = 0 the exact field
  // adds u_z = -kappa (x - a/2)^2 / 2, which the incompatible modes hold.
  std::array<double, 24> u{};
  for (unsigned int v = 0; v < 8; ++v)
    u[3 * v] = kappa * (X[3 * v] - a / 2) * (X[3 * v + 2] - c / 2);
  const double exact = 0.5 * E * kappa * kappa * a * b * c * c * c / 12;
  check_relative("rectangular cell in pure bending: hourglass energy / exact", energy(h, amplitudes(h, u.data())),
                 exact, 1e-12);
  // The locking the one-point cell avoids: the full cell's parasitic shear
  // gamma_xz = kappa (x - a/2) adds G a^2 / (E c^2) of the bending energy.
  const double full = full_energy(X, C, u.data());
  check_relative("the fully integrated cell's energy (locks): / exact (1 + G a^2 / (E c^2))",
                 full / exact, 1 + 0.5 * a * a / (c * c), 1e-12);
}
} // namespace

int
main()
{
  linear_fields();
  patterns();
  pure_bending();
  return finish();
}
