#include <plydem/interface/interface_kernel.h>

#include <cmath>

namespace plydem
{
namespace
{
/// Gap, frame and traction at point p; templated on the face size for speed.
template <int NF>
inline double
evaluate(const InterfacePoints &ip,
         const TiedLaw         &law,
         const unsigned int     p,
         const double *__restrict X,
         const double *__restrict u,
         InterfacePointState &st)
{
  const int           nf = NF > 0 ? NF : static_cast<int>(ip.nodes_per_side);
  const std::size_t   o  = static_cast<std::size_t>(p) * nf;
  const unsigned int *sn = &ip.slave_nodes[o];
  const unsigned int *mn = &ip.master_nodes[o];
  const double       *sv = &ip.slave_values[o];
  const double       *mv = &ip.master_values[o];
  const double       *d1 = &ip.slave_dt1[o];
  const double       *d2 = &ip.slave_dt2[o];
  double              g[3], a1[3], a2[3];
  for (int i = 0; i < 3; ++i)
    {
      g[i]  = -ip.g0[3 * p + i];
      a1[i] = ip.t1[3 * p + i];
      a2[i] = ip.t2[3 * p + i];
    }
  for (int a = 0; a < nf; ++a)
    for (int i = 0; i < 3; ++i)
      {
        const double us = u[3 * sn[a] + i];
        g[i] += mv[a] * (X[3 * mn[a] + i] + u[3 * mn[a] + i]) - sv[a] * (X[3 * sn[a] + i] + us);
        a1[i] += d1[a] * us;
        a2[i] += d2[a] * us;
      }
  // Current frame: n from the slave face tangents, t1 along the first tangent.
  double n[3] = {a1[1] * a2[2] - a1[2] * a2[1], a1[2] * a2[0] - a1[0] * a2[2], a1[0] * a2[1] - a1[1] * a2[0]};
  const double nn  = 1 / std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const double na1 = 1 / std::sqrt(a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2]);
  for (int i = 0; i < 3; ++i)
    {
      n[i] *= nn;
      a1[i] *= na1;
    }
  const double e2[3] = {n[1] * a1[2] - n[2] * a1[1], n[2] * a1[0] - n[0] * a1[2], n[0] * a1[1] - n[1] * a1[0]};
  st.gap[0] = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
  st.gap[1] = g[0] * a1[0] + g[1] * a1[1] + g[2] * a1[2];
  st.gap[2] = g[0] * e2[0] + g[1] * e2[1] + g[2] * e2[2];
  const double energy = law.traction(st.gap, st.traction);
  for (int i = 0; i < 3; ++i)
    {
      st.normal[i]   = n[i];
      st.tangent1[i] = a1[i];
      st.tangent2[i] = e2[i];
    }
  return energy;
}

template <int NF>
double
forces(const InterfacePoints &ip,
       const TiedLaw         &law,
       const unsigned int     begin,
       const unsigned int     end,
       const double          *X,
       const double          *u,
       double *__restrict force)
{
  const int nf     = NF > 0 ? NF : static_cast<int>(ip.nodes_per_side);
  double    energy = 0;
  for (unsigned int p = begin; p < end; ++p)
    {
      InterfacePointState st;
      const double        w = ip.weight[p];
      energy += w * evaluate<NF>(ip, law, p, X, u, st);
      double t[3];
      for (int i = 0; i < 3; ++i)
        t[i] = w * (st.traction[0] * st.normal[i] + st.traction[1] * st.tangent1[i] +
                    st.traction[2] * st.tangent2[i]);
      const std::size_t o = static_cast<std::size_t>(p) * nf;
      // The traction pulls the slave side towards the master side and vice versa;
      // force holds internal minus contact forces.
      for (int a = 0; a < nf; ++a)
        {
          double *fs = force + 3 * ip.slave_nodes[o + a];
          double *fm = force + 3 * ip.master_nodes[o + a];
          for (int i = 0; i < 3; ++i)
            {
              fs[i] -= ip.slave_values[o + a] * t[i];
              fm[i] += ip.master_values[o + a] * t[i];
            }
        }
    }
  return energy;
}
} // namespace

double
add_interface_forces(const InterfacePoints &ip,
                     const TiedLaw         &law,
                     const unsigned int     begin,
                     const unsigned int     end,
                     const double          *X,
                     const double          *u,
                     double                *force)
{
  switch (ip.nodes_per_side)
    {
      case 4:
        return forces<4>(ip, law, begin, end, X, u, force);
      case 3:
        return forces<3>(ip, law, begin, end, X, u, force);
      case 9:
        return forces<9>(ip, law, begin, end, X, u, force);
      case 6:
        return forces<6>(ip, law, begin, end, X, u, force);
      default:
        return forces<0>(ip, law, begin, end, X, u, force);
    }
}

InterfacePointState
interface_point_state(const InterfacePoints &ip, const TiedLaw &law, const unsigned int p, const double *X, const double *u)
{
  InterfacePointState st;
  evaluate<0>(ip, law, p, X, u, st);
  return st;
}
} // namespace plydem
