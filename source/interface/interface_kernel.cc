#include <plydem/interface/interface_kernel.h>

#include <cmath>

namespace plydem
{
namespace
{
/// Jump, frame and traction at point p; templated on the point's node counts (0:
/// read them at run time).
template <int NS, int NM>
inline double
evaluate(const InterfacePoints &ip,
         const TiedLaw &law,
         const unsigned int p,
         const double *__restrict u,
         InterfacePointState &st)
{
  const int ns = NS > 0 ? NS : static_cast<int>(ip.slave_per_point);
  const int nm = NM > 0 ? NM : static_cast<int>(ip.master_per_point);
  const unsigned int *sn = &ip.slave_nodes[static_cast<std::size_t>(p) * ns];
  const double *sv = &ip.slave_values[static_cast<std::size_t>(p) * ns];
  const std::size_t o = static_cast<std::size_t>(p) * nm;
  const unsigned int *mn = &ip.master_nodes[o];
  const double *mv = &ip.master_values[o];
  const double *dr = &ip.master_dr[o];
  const double *ds = &ip.master_ds[o];
  double g[3] = {0, 0, 0}, ar[3], as[3];
  for (int i = 0; i < 3; ++i)
  {
    ar[i] = ip.tangent_r[3 * p + i];
    as[i] = ip.tangent_s[3 * p + i];
  }
  for (int b = 0; b < nm; ++b)
    for (int i = 0; i < 3; ++i)
    {
      const double ub = u[3 * mn[b] + i];
      g[i] += mv[b] * ub;
      ar[i] += dr[b] * ub;
      as[i] += ds[b] * ub;
    }
  // Nodal quadrature: the slave point is a node, its shape value is 1.
  for (int a = 0; a < ns; ++a)
    for (int i = 0; i < 3; ++i)
      g[i] -= (NS == 1 ? 1.0 : sv[a]) * u[3 * sn[a] + i];
  double n[3] = {ar[1] * as[2] - ar[2] * as[1], ar[2] * as[0] - ar[0] * as[2],
                 ar[0] * as[1] - ar[1] * as[0]};
  const double nn = ip.normal_sign / std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const double nar = 1 / std::sqrt(ar[0] * ar[0] + ar[1] * ar[1] + ar[2] * ar[2]);
  for (int i = 0; i < 3; ++i)
  {
    n[i] *= nn;
    ar[i] *= nar;
  }
  const double t2[3] = {n[1] * ar[2] - n[2] * ar[1], n[2] * ar[0] - n[0] * ar[2],
                        n[0] * ar[1] - n[1] * ar[0]};
  st.gap[0] = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
  st.gap[1] = g[0] * ar[0] + g[1] * ar[1] + g[2] * ar[2];
  st.gap[2] = g[0] * t2[0] + g[1] * t2[1] + g[2] * t2[2];
  const double energy = law.traction(st.gap, st.traction);
  for (int i = 0; i < 3; ++i)
  {
    st.normal[i] = n[i];
    st.tangent1[i] = ar[i];
    st.tangent2[i] = t2[i];
  }
  return energy;
}

template <int NS, int NM>
double
forces(const InterfacePoints &ip,
       const TiedLaw &law,
       const unsigned int begin,
       const unsigned int end,
       const double *u,
       double *__restrict force)
{
  const int ns = NS > 0 ? NS : static_cast<int>(ip.slave_per_point);
  const int nm = NM > 0 ? NM : static_cast<int>(ip.master_per_point);
  double energy = 0;
  for (unsigned int p = begin; p < end; ++p)
  {
    InterfacePointState st;
    const double w = ip.weight[p];
    energy += w * evaluate<NS, NM>(ip, law, p, u, st);
    double t[3];
    for (int i = 0; i < 3; ++i)
      t[i] = w * (st.traction[0] * st.normal[i] + st.traction[1] * st.tangent1[i] +
                  st.traction[2] * st.tangent2[i]);
    // The traction pulls the slave side towards the master side and vice versa;
    // force holds internal minus contact forces.
    for (int a = 0; a < ns; ++a)
    {
      double *fs = force + 3 * ip.slave_nodes[static_cast<std::size_t>(p) * ns + a];
      const double v = NS == 1 ? 1.0 : ip.slave_values[static_cast<std::size_t>(p) * ns + a];
      for (int i = 0; i < 3; ++i)
        fs[i] -= v * t[i];
    }
    for (int b = 0; b < nm; ++b)
    {
      double *fm = force + 3 * ip.master_nodes[static_cast<std::size_t>(p) * nm + b];
      const double v = ip.master_values[static_cast<std::size_t>(p) * nm + b];
      for (int i = 0; i < 3; ++i)
        fm[i] += v * t[i];
    }
  }
  return energy;
}
} // namespace

double
add_interface_forces(const InterfacePoints &ip,
                     const TiedLaw &law,
                     const unsigned int begin,
                     const unsigned int end,
                     const double *u,
                     double *force)
{
  const unsigned int key = 100 * ip.slave_per_point + ip.master_per_point;
  switch (key)
  {
    case 104: // nodal quadrature, quadrilateral master faces of degree 1
      return forces<1, 4>(ip, law, begin, end, u, force);
    case 103:
      return forces<1, 3>(ip, law, begin, end, u, force);
    case 109:
      return forces<1, 9>(ip, law, begin, end, u, force);
    case 404: // Gauss quadrature
      return forces<4, 4>(ip, law, begin, end, u, force);
    case 303:
      return forces<3, 3>(ip, law, begin, end, u, force);
    case 909:
      return forces<9, 9>(ip, law, begin, end, u, force);
    default:
      return forces<0, 0>(ip, law, begin, end, u, force);
  }
}

InterfacePointState
interface_point_state(const InterfacePoints &ip,
                      const TiedLaw &law,
                      const unsigned int p,
                      const double *u)
{
  InterfacePointState st;
  evaluate<0, 0>(ip, law, p, u, st);
  return st;
}
} // namespace plydem
