#include <plydem/material/orthotropic.h>

#include <deal.II/base/exceptions.h>

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <tuple>

namespace plydem
{
namespace
{
// Voigt index of the symmetric pair (i, j).
constexpr unsigned int voigt[3][3] = {{0, 5, 4}, {5, 1, 3}, {4, 3, 2}};
} // namespace

void
check_admissible(const OrthotropicMaterial &m, const std::string &prefix)
{
  using dealii::ExcMessage;
  auto entry = [&](const std::string &name, const double value)
  {
    std::ostringstream s;
    s << (prefix.empty() ? "material '" + m.name + "': " + name : "entry '" + prefix + name + "'")
      << " = " << value;
    return s.str();
  };
  const std::pair<const char *, double> moduli[6] = {
      {"E1", m.E1}, {"E2", m.E2}, {"E3", m.E3}, {"G12", m.G12}, {"G13", m.G13}, {"G23", m.G23}};
  for (const auto &[name, value] : moduli)
  {
    std::ostringstream s;
    s << entry(name, value) << " Pa; allowed: a modulus > 0 and <= " << max_modulus << " Pa";
    AssertThrow(value > 0 && value <= max_modulus, ExcMessage(s.str()));
  }
  AssertThrow(m.density > 0 && std::isfinite(m.density),
              ExcMessage(entry("Density", m.density) + " kg/m^3; allowed: > 0"));
  // The compliance scaled to a unit diagonal: its off-diagonal terms are
  // -nu_ij sqrt(E_j / E_i), and it is positive definite when each is below 1 in
  // magnitude and its determinant is positive.
  const double n12 = m.nu12 * std::sqrt(m.E2 / m.E1), n13 = m.nu13 * std::sqrt(m.E3 / m.E1),
               n23 = m.nu23 * std::sqrt(m.E3 / m.E2);
  const std::tuple<const char *, double, double, const char *> pairs[3] = {
      {"nu12", m.nu12, n12, "sqrt(E1/E2)"},
      {"nu13", m.nu13, n13, "sqrt(E1/E3)"},
      {"nu23", m.nu23, n23, "sqrt(E2/E3)"}};
  for (const auto &[name, nu, n, bound] : pairs)
  {
    std::ostringstream s;
    s << entry(name, nu) << ": allowed: |" << name << "| < " << bound << " = " << nu / n
      << " (a positive definite compliance)";
    AssertThrow(std::abs(n) < 1, ExcMessage(s.str()));
  }
  const double det = 1 - n12 * n12 - n13 * n13 - n23 * n23 - 2 * n12 * n13 * n23;
  std::ostringstream s;
  s << (prefix.empty() ? "material '" + m.name + "': nu12, nu13, nu23"
                       : "entries '" + prefix + "nu12', 'nu13', 'nu23'")
    << " = " << m.nu12 << ", " << m.nu13 << ", " << m.nu23
    << " give 1 - nu12 nu21 - nu23 nu32 - nu13 nu31 - 2 nu21 nu32 nu13 = " << det
    << "; allowed: >= " << min_compliance_determinant << " (a positive definite compliance)";
  AssertThrow(det >= min_compliance_determinant, ExcMessage(s.str()));
}

Voigt66
ply_stiffness(const OrthotropicMaterial &m)
{
  using dealii::ExcMessage;
  check_admissible(m);
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
  S(0, 0) = 1 / m.E1;
  S(1, 1) = 1 / m.E2;
  S(2, 2) = 1 / m.E3;
  S(0, 1) = S(1, 0) = -m.nu12 / m.E1;
  S(0, 2) = S(2, 0) = -m.nu13 / m.E1;
  S(1, 2) = S(2, 1) = -m.nu23 / m.E2;
  S(3, 3) = 1 / m.G23;
  S(4, 4) = 1 / m.G13;
  S(5, 5) = 1 / m.G12;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(S);
  AssertThrow(llt.info() == Eigen::Success,
              ExcMessage("material '" + m.name +
                         "': the Poisson ratios give a compliance that is not positive definite "
                         "(require 1 - nu12 nu21 - nu23 nu32 - nu13 nu31 - 2 nu21 nu32 nu13 > 0)"));
  const Eigen::Matrix<double, 6, 6> C = S.inverse();
  Voigt66 out;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      out[6 * i + j] = 0.5 * (C(i, j) + C(j, i));
  return out;
}

Voigt66
rotate_about_z(const Voigt66 &Cp, const double theta)
{
  const double c = std::cos(theta), s = std::sin(theta);
  // Rows are the ply axes in laminate coordinates: e1 = (c, s, 0), e2 = (-s, c, 0).
  const double R[3][3] = {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
  double Ct[3][3][3][3];
  for (unsigned int a = 0; a < 3; ++a)
    for (unsigned int b = 0; b < 3; ++b)
      for (unsigned int cc = 0; cc < 3; ++cc)
        for (unsigned int d = 0; d < 3; ++d)
          Ct[a][b][cc][d] = Cp[6 * voigt[a][b] + voigt[cc][d]];
  Voigt66 out{};
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = i; j < 3; ++j)
      for (unsigned int k = 0; k < 3; ++k)
        for (unsigned int l = k; l < 3; ++l)
        {
          double v = 0;
          for (unsigned int a = 0; a < 3; ++a)
            for (unsigned int b = 0; b < 3; ++b)
              for (unsigned int cc = 0; cc < 3; ++cc)
                for (unsigned int d = 0; d < 3; ++d)
                  v += R[a][i] * R[b][j] * R[cc][k] * R[d][l] * Ct[a][b][cc][d];
          out[6 * voigt[i][j] + voigt[k][l]] = v;
        }
  return out;
}

std::array<double, 6>
to_ply_frame(const std::array<double, 6> &t, const double theta)
{
  const double c = std::cos(theta), s = std::sin(theta);
  const double R[3][3] = {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
  double T[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      T[i][j] = t[voigt[i][j]];
  std::array<double, 6> out{};
  for (unsigned int a = 0; a < 3; ++a)
    for (unsigned int b = a; b < 3; ++b)
    {
      double v = 0;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          v += R[a][i] * R[b][j] * T[i][j];
      out[voigt[a][b]] = v;
    }
  return out;
}

double
max_wave_speed(const Voigt66 &C, const double density)
{
  Eigen::Matrix<double, 6, 6> M;
  for (unsigned int i = 0; i < 6; ++i)
    for (unsigned int j = 0; j < 6; ++j)
      M(i, j) = C[6 * i + j];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(M, Eigen::EigenvaluesOnly);
  return std::sqrt(es.eigenvalues().maxCoeff() / density);
}
} // namespace plydem
