#pragma once
// Small helpers shared by the numerical tests: checks that print what they compare,
// and scene construction from parameter-file text.
#include <plydem/scene/parameters.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace plydem::test
{
inline int failures = 0;

/// Records a check; prints PASS/FAIL with the numbers.
inline void
check(const bool ok, const std::string &what)
{
  std::printf("%s: %s\n", ok ? "PASS" : "FAIL", what.c_str());
  std::fflush(stdout);
  if (!ok)
    ++failures;
}

/// |value - expected| <= tolerance * |expected|.
inline void
check_relative(const std::string &what,
               const double value,
               const double expected,
               const double tolerance)
{
  const double err = std::abs(value - expected) / std::abs(expected);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: %.8g vs %.8g, relative error %.3g (tolerance %.3g)",
                what.c_str(), value, expected, err, tolerance);
  check(err <= tolerance, buf);
}

inline void
check_below(const std::string &what, const double value, const double limit)
{
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: %.6g (limit %.3g)", what.c_str(), value, limit);
  check(value <= limit, buf);
}

inline int
finish()
{
  std::printf("%s: %d check(s) failed\n", failures ? "FAILED" : "OK", failures);
  return failures ? 1 : 0;
}

template <typename... Args>
inline std::string
fmt(const char *format, const Args... args)
{
  char buf[512];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

/// The whole text of a file (a scene); exits when it cannot be read.
inline std::string
read_text(const char *path)
{
  std::ifstream in(path);
  if (!in)
  {
    std::printf("cannot read %s\n", path);
    std::exit(1);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// What a free body keeps: total mass, kinetic energy, linear and angular momentum
/// (about the origin, current positions) of a model's nodes.
struct Moments
{
  double mass = 0, kinetic = 0;
  std::array<double, 3> momentum{}, angular{};
};

inline Moments
moments(const Model &m, const State &s)
{
  Moments r;
  for (unsigned int n = 0; n < m.n_nodes; ++n)
  {
    const double mi = m.mass[n];
    const double *v = &s.v[3 * n];
    double x[3];
    for (unsigned int d = 0; d < 3; ++d)
      x[d] = m.X[3 * n + d] + s.u[3 * n + d];
    r.mass += mi;
    for (unsigned int d = 0; d < 3; ++d)
    {
      r.momentum[d] += mi * v[d];
      r.kinetic += 0.5 * mi * v[d] * v[d];
    }
    r.angular[0] += mi * (x[1] * v[2] - x[2] * v[1]);
    r.angular[1] += mi * (x[2] * v[0] - x[0] * v[2]);
    r.angular[2] += mi * (x[0] * v[1] - x[1] * v[0]);
  }
  return r;
}

/// The Green-Lagrange strain of u = A X, E = (A + A^T + A^T A) / 2, in Voigt order
/// 11 22 33 23 13 12 with engineering shears (what the element kernel reports).
inline std::array<double, 6>
affine_strain(const double A[3][3])
{
  double E[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      E[i][j] =
          0.5 * (A[i][j] + A[j][i] + A[0][i] * A[0][j] + A[1][i] * A[1][j] + A[2][i] * A[2][j]);
  return {{E[0][0], E[1][1], E[2][2], 2 * E[1][2], 2 * E[0][2], 2 * E[0][1]}};
}

/// Node's reference position.
inline const double *
position(const Model &m, unsigned int n)
{
  return &m.X[3 * n];
}
/// The scene text of two debonded plies of AS4/PEEK (10 x 2 mm, 1 mm each) whose
/// interface has an initial crack over its whole area and Coulomb friction 0.3 (the
/// sliding tests), with the mesh subsection @p mesh; the loads are the caller's.
inline std::string
debonded_plies(const std::string &mesh)
{
  return "subsection Laminate\n set Length x = 0.01\n set Length y = 2e-3\n set Layup = 0/0\n"
         " set Ply thickness = 1e-3\n set Material = AS4/PEEK\nend\n"
         "subsection Mesh\n" +
         mesh +
         "end\n"
         "subsection Interfaces\n set Law = mi-crisfield\n set Normal strength = 80e6\n"
         " set Shear strength = 100e6\n set Mode I fracture energy = 969\n"
         " set Mode II fracture energy = 1719\n set Normal stiffness = 1e14\n"
         " set Tangential stiffness = 1e14\n set Friction coefficient = 0.3\n"
         " set Initial crack = 1\nend\n";
}
} // namespace plydem::test
