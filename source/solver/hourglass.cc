#include <plydem/solver/hourglass.h>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace plydem
{
namespace
{
/// Sign of node a's natural coordinate d (deal.II's lexicographic vertex order).
inline double
sign(const unsigned int a, const unsigned int d)
{
  return (a >> d) & 1u ? 1.0 : -1.0;
}

/// The hourglass pattern alpha at node a: xi eta, eta zeta, xi zeta, xi eta zeta.
inline double
pattern(const unsigned int alpha, const unsigned int a)
{
  switch (alpha)
  {
    case 0:
      return sign(a, 0) * sign(a, 1);
    case 1:
      return sign(a, 1) * sign(a, 2);
    case 2:
      return sign(a, 0) * sign(a, 2);
    default:
      return sign(a, 0) * sign(a, 1) * sign(a, 2);
  }
}

using Mat3 = Eigen::Matrix3d;
using Voigt = Eigen::Matrix<double, 6, 6>;

/// dN_a/dxi_d of the trilinear shape functions at natural point @p xi.
Eigen::Matrix<double, 8, 3>
natural_gradients(const double xi[3])
{
  Eigen::Matrix<double, 8, 3> g;
  for (unsigned int a = 0; a < 8; ++a)
    for (unsigned int d = 0; d < 3; ++d)
    {
      double v = sign(a, d) / 8;
      for (unsigned int e = 0; e < 3; ++e)
        if (e != d)
          v *= 1 + sign(a, e) * xi[e];
      g(a, d) = v;
    }
  return g;
}

/// J_ij = dX_i / dxi_j at natural point @p xi.
Mat3
jacobian(const double *X, const Eigen::Matrix<double, 8, 3> &g)
{
  Mat3 J = Mat3::Zero();
  for (unsigned int a = 0; a < 8; ++a)
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        J(i, j) += X[3 * a + i] * g(a, j);
  return J;
}

/// The small-strain rows (Voigt 11 22 33 23 13 12, engineering shear) of a field with
/// spatial gradient @p d (3 entries) in component i, added into column @p col of B.
template <class Matrix>
void
add_strain_rows(Matrix &B, const unsigned int col, const unsigned int i, const Eigen::Vector3d &d)
{
  // Row of e_11, e_22, e_33 for component i; shear rows 23, 13, 12.
  B(i, col) += d(i);
  if (i == 0)
  {
    B(4, col) += d(2);
    B(5, col) += d(1);
  }
  else if (i == 1)
  {
    B(3, col) += d(2);
    B(5, col) += d(0);
  }
  else
  {
    B(3, col) += d(1);
    B(4, col) += d(0);
  }
}
} // namespace

OnePointCell
hourglass_cell(const double *X, const double *C_voigt)
{
  Voigt C;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      C(i, j) = C_voigt[6 * i + j];
  const double centre[3] = {0, 0, 0};
  const Eigen::Matrix<double, 8, 3> g0 = natural_gradients(centre);
  const Mat3 J0 = jacobian(X, g0);
  if (!(J0.determinant() > 0))
    throw std::runtime_error("a hexahedron with a non-positive Jacobian at its centre");
  const Mat3 J0it = J0.inverse().transpose();
  const double p = 1 / std::sqrt(3.0);
  // Flanagan & Belytschko's uniform gradient b_a = (1/V) int dN_a/dX dV (exact on
  // 2 x 2 x 2 points), the one-point cell's gradient, and the hourglass vectors.
  Eigen::Matrix<double, 8, 3> b = Eigen::Matrix<double, 8, 3>::Zero();
  double volume = 0;
  for (unsigned int k = 0; k < 8; ++k)
  {
    const double xi[3] = {sign(k, 0) * p, sign(k, 1) * p, sign(k, 2) * p};
    const Eigen::Matrix<double, 8, 3> g = natural_gradients(xi);
    const Mat3 J = jacobian(X, g);
    const double det = J.determinant();
    if (!(det > 0))
      throw std::runtime_error("a hexahedron with a non-positive Jacobian at a Gauss point");
    const Mat3 Jit = J.inverse().transpose();
    for (unsigned int a = 0; a < 8; ++a)
      b.row(a) += det * (Jit * g.row(a).transpose()).transpose();
    volume += det;
  }
  b /= volume;
  OnePointCell cell;
  cell.volume = volume;
  for (unsigned int a = 0; a < 8; ++a)
    for (unsigned int j = 0; j < 3; ++j)
      cell.gradient[3 * a + j] = b(a, j);
  HourglassCell &h = cell.hourglass;
  for (unsigned int alpha = 0; alpha < n_hourglass_modes; ++alpha)
  {
    Eigen::Vector3d hx = Eigen::Vector3d::Zero(); // h . X_j
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int j = 0; j < 3; ++j)
        hx(j) += pattern(alpha, a) * X[3 * a + j];
    for (unsigned int a = 0; a < 8; ++a)
      h.gamma[alpha * 8 + a] = (pattern(alpha, a) - b.row(a).dot(hx)) / 8;
  }
  // The incompatible-mode element on 2 x 2 x 2 Gauss points: 24 nodal dofs, 9 modes.
  Eigen::Matrix<double, 24, 24> Kuu = Eigen::Matrix<double, 24, 24>::Zero();
  Eigen::Matrix<double, 24, 9> Kua = Eigen::Matrix<double, 24, 9>::Zero();
  Eigen::Matrix<double, 9, 9> Kaa = Eigen::Matrix<double, 9, 9>::Zero();
  for (unsigned int k = 0; k < 8; ++k)
  {
    const double xi[3] = {sign(k, 0) * p, sign(k, 1) * p, sign(k, 2) * p};
    const Eigen::Matrix<double, 8, 3> g = natural_gradients(xi);
    const Mat3 J = jacobian(X, g);
    const double det = J.determinant();
    const Mat3 Jit = J.inverse().transpose();
    Eigen::Matrix<double, 6, 24> Bu = Eigen::Matrix<double, 6, 24>::Zero();
    Eigen::Matrix<double, 6, 9> Ba = Eigen::Matrix<double, 6, 9>::Zero();
    for (unsigned int a = 0; a < 8; ++a)
    {
      const Eigen::Vector3d d = Jit * g.row(a).transpose();
      for (unsigned int i = 0; i < 3; ++i)
        add_strain_rows(Bu, 3 * a + i, i, d);
    }
    // Mode m: 1 - xi_m^2, its natural gradient -2 xi_m e_m mapped with the centre
    // Jacobian (Taylor, Beresford & Wilson), so that the modes stay out of constant
    // strain states on any shape.
    for (unsigned int m = 0; m < 3; ++m)
    {
      Eigen::Vector3d dn = Eigen::Vector3d::Zero();
      dn(m) = -2 * xi[m];
      const Eigen::Vector3d d = J0it * dn;
      for (unsigned int i = 0; i < 3; ++i)
        add_strain_rows(Ba, 3 * m + i, i, d);
    }
    Kuu += Bu.transpose() * C * Bu * det;
    Kua += Bu.transpose() * C * Ba * det;
    Kaa += Ba.transpose() * C * Ba * det;
  }
  const Eigen::Matrix<double, 24, 24> K = Kuu - Kua * Kaa.ldlt().solve(Kua.transpose());
  // H: the patterns in each component, columns 3 alpha + i.
  Eigen::Matrix<double, 24, 12> H = Eigen::Matrix<double, 24, 12>::Zero();
  for (unsigned int alpha = 0; alpha < n_hourglass_modes; ++alpha)
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int i = 0; i < 3; ++i)
        H(3 * a + i, 3 * alpha + i) = pattern(alpha, a);
  const Eigen::Matrix<double, 12, 12> Khg = H.transpose() * K * H;
  for (unsigned int r = 0; r < 12; ++r)
    for (unsigned int c = 0; c < 12; ++c)
      h.K[12 * r + c] = 0.5 * (Khg(r, c) + Khg(c, r));
  return cell;
}

std::array<double, 576>
hourglass_stiffness(const HourglassCell &h)
{
  Eigen::Matrix<double, 24, 12> Gamma = Eigen::Matrix<double, 24, 12>::Zero();
  for (unsigned int alpha = 0; alpha < n_hourglass_modes; ++alpha)
    for (unsigned int a = 0; a < 8; ++a)
      for (unsigned int i = 0; i < 3; ++i)
        Gamma(3 * a + i, 3 * alpha + i) = h.gamma[alpha * 8 + a];
  const Eigen::Map<const Eigen::Matrix<double, 12, 12, Eigen::RowMajor>> Khg(h.K.data());
  const Eigen::Matrix<double, 24, 24> K = Gamma * Khg * Gamma.transpose();
  std::array<double, 576> out;
  for (unsigned int r = 0; r < 24; ++r)
    for (unsigned int c = 0; c < 24; ++c)
      out[24 * r + c] = K(r, c);
  return out;
}
} // namespace plydem
