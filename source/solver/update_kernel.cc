#include <plydem/solver/update_kernel.h>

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
  std::size_t i = b;
  // A share may begin or end inside a node: its dofs one at a time.
  const auto single = [&](const std::size_t k)
  {
    const double m = mass[k / 3];
    double dd = 0;
    s.kinetic2 += m * update_one(c, 1 / m, f[k], v[k], u[k], dd);
    s.damping += m * dd;
  };
  for (; i < e && i % 3 != 0; ++i)
    single(i);
  // Whole nodes: one inverse of the mass for the three, and the energies per node.
  double ke = 0, dd = 0;
  for (; i + 3 <= e; i += 3)
  {
    const double m = mass[i / 3], inv_m = 1 / m;
    double node_dd = 0;
    double node_ke = update_one(c, inv_m, f[i], v[i], u[i], node_dd);
    node_ke += update_one(c, inv_m, f[i + 1], v[i + 1], u[i + 1], node_dd);
    node_ke += update_one(c, inv_m, f[i + 2], v[i + 2], u[i + 2], node_dd);
    ke += m * node_ke;
    dd += m * node_dd;
  }
  s.kinetic2 += ke;
  s.damping += dd;
  for (; i < e; ++i)
    single(i);
  return s;
}
} // namespace plydem
