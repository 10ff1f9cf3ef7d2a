#include <plydem/solver/lanes.h>
#include <plydem/solver/update_kernel.h>

#include <cstring>

namespace plydem
{
namespace
{
/// One degree of freedom of inverse mass @p inv_m and force @p f; returns
/// v_old (v_old + w (v_new - v_old)), adds v_old^2 to @p dd.
inline double
update_one(const UpdateCoefficients &c,
           const double inv_m,
           const double f,
           double &v,
           double &u,
           double &dd)
{
  const double v_old = v;
  const double v_new = (c.damp_a * v_old - c.h * f * inv_m) * c.damp_b;
  dd += v_old * v_old;
  v = v_new;
  u += c.dt * v_new;
  return v_old * (v_old + c.w * (v_new - v_old));
}

PLYDEM_INLINE Double8
load8(const double *p)
{
  Double8 r;
  std::memcpy(&r, p, sizeof r);
  return r;
}

PLYDEM_INLINE void
store8(double *p, const Double8 &v)
{
  std::memcpy(p, &v, sizeof v);
}

typedef long long Index8 __attribute__((vector_size(64)));

/// Eight nodes, 24 dofs in three registers: the masses spread over the dofs (dof 3 n + i
/// of lane l in register j = (8 j + l) / 3), each update as update_one.
PLYDEM_INLINE void
update_8_nodes(const UpdateCoefficients &c,
               const double *mass,
               const double *f,
               double *v,
               double *u,
               Double8 &ke,
               Double8 &dd)
{
  const Double8 m = load8(mass), inv = 1.0 / m;
  const Index8 spread[3] = {
      {0, 0, 0, 1, 1, 1, 2, 2}, {2, 3, 3, 3, 4, 4, 4, 5}, {5, 5, 6, 6, 6, 7, 7, 7}};
  for (unsigned int j = 0; j < 3; ++j)
  {
    const Double8 mj = __builtin_shuffle(m, spread[j]), inv_j = __builtin_shuffle(inv, spread[j]);
    const Double8 v_old = load8(v + 8 * j), fj = load8(f + 8 * j);
    const Double8 v_new = (c.damp_a * v_old - c.h * fj * inv_j) * c.damp_b;
    ke += mj * (v_old * (v_old + c.w * (v_new - v_old)));
    dd += mj * (v_old * v_old);
    store8(v + 8 * j, v_new);
    store8(u + 8 * j, load8(u + 8 * j) + c.dt * v_new);
  }
}
} // namespace

UpdateSums
update_dofs(const UpdateCoefficients &c,
            const double *mass,
            const double *f,
            double *v,
            double *u,
            const std::size_t b,
            const std::size_t e)
{
  UpdateSums s;
  // Single dofs up to a multiple of 24 (whole nodes, and eight nodes from there), eight
  // nodes at a time, single dofs at the end: the same sums for the same range.
  const auto single = [&](const std::size_t k)
  {
    const double m = mass[k / 3];
    double dd = 0;
    s.kinetic2 += m * update_one(c, 1 / m, f[k], v[k], u[k], dd);
    s.damping += m * dd;
  };
  std::size_t i = b;
  for (; i < e && i % 24 != 0; ++i)
    single(i);
  Double8 ke = {}, dd = {};
  for (; i + 24 <= e; i += 24)
    update_8_nodes(c, mass + i / 3, f + i, v + i, u + i, ke, dd);
  s.kinetic2 += sum_lanes(ke);
  s.damping += sum_lanes(dd);
  for (; i < e; ++i)
    single(i);
  return s;
}
} // namespace plydem
