#include <plydem/interface/interface_kernel.h>

#include <cmath>

namespace plydem
{
namespace
{
/// n = a x b / |a x b|; returns |a x b|.
[[gnu::always_inline]] inline double
unit_normal(const double a[3], const double b[3], double n[3])
{
  n[0] = a[1] * b[2] - a[2] * b[1];
  n[1] = a[2] * b[0] - a[0] * b[2];
  n[2] = a[0] * b[1] - a[1] * b[0];
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const double s = 1 / length;
  for (int i = 0; i < 3; ++i)
    n[i] *= s;
  return length;
}

[[gnu::always_inline]] inline double
dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// c = a x b.
[[gnu::always_inline]] inline void
cross(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/// What the frame of a debonding point is made of, kept for its virtual work.
struct FrameGeometry
{
  double d[3];             ///< separation x_m - x_s (global)
  double ar[3], as[3];     ///< current master tangents
  double nm[3], nm_length; ///< master unit normal, |a_r x a_s|
  double br[3], bs[3];     ///< current slave tangents (mid-surface frame)
  double ns[3], ns_length; ///< slave unit normal, |b_r x b_s|
  double sum_length;       ///< |n_m + n_s| (mid-surface frame)
  double q_length;         ///< |a_r - (a_r . n) n|
};

/// Derivatives of the point's energy with respect to the face tangents through the
/// frame: dU = F_ar . da_r + F_as . da_s + F_br . db_r + F_bs . db_s at fixed d.
struct FrameForces
{
  double ar[3], as[3], br[3], bs[3];
};

/**
 * The frame R = [n t1 t2] turns with the faces, so the energy U(g), g = R^T d - o,
 * changes with the face tangents even at fixed separation d: dU = t . dR^T d. Forces
 * t R alone leave this out; they are then conservative only for an isotropic law
 * (t parallel to R^T d), and contact or friction with a tangential separation, or a
 * mode-dependent damage in compression, pump energy in and out as the faces rotate
 * (doc/theory.md §4b, "consistent frame forces"). With dt2 = dn x t1 + n x dt1,
 *   t . dR^T d = dn . (t_N d + t_2 t1 x d) + dt1 . (t_1 d + t_2 d x n),
 * and dn, dt1 follow from n = sign (n_m + n_s) / |n_m + n_s|, n_m = a_r x a_s / |.|,
 * t1 = q / |q|, q = a_r - (a_r . n) n.
 */
[[gnu::always_inline]] inline void
frame_forces(const FrameGeometry &g,
             const double t[3],
             const double n[3],
             const double t1[3],
             const double sign,
             const bool mid_surface,
             FrameForces &f)
{
  double a[3], b[3], c[3];
  cross(t1, g.d, a);
  cross(g.d, n, b);
  for (int i = 0; i < 3; ++i)
  {
    a[i] = t[0] * g.d[i] + t[2] * a[i]; // coefficient of dn
    b[i] = t[1] * g.d[i] + t[2] * b[i]; // coefficient of dt1
  }
  // dt1 = (I - t1 t1) dq / |q|, dq = da_r - (da_r . n) n - (a_r . dn) n - (a_r . n) dn.
  const double bt = dot(b, t1);
  for (int i = 0; i < 3; ++i)
    b[i] = (b[i] - bt * t1[i]) / g.q_length;
  const double bn = dot(b, n), an_r = dot(g.ar, n);
  for (int i = 0; i < 3; ++i)
  {
    f.ar[i] = b[i] - bn * n[i];
    a[i] -= bn * g.ar[i] + an_r * b[i];
  }
  // dn = sign (I - n n) d(n_m + n_s) / |n_m + n_s| (without the slave face: n = sign n_m).
  const double an = dot(a, n), scale = sign / (mid_surface ? g.sum_length : 1.0);
  for (int i = 0; i < 3; ++i)
    a[i] = scale * (a[i] - (mid_surface ? an * n[i] : 0.0));
  // dn_m = (I - n_m n_m) (da_r x a_s + a_r x da_s) / |a_r x a_s|, likewise n_s.
  const double am = dot(a, g.nm);
  for (int i = 0; i < 3; ++i)
    c[i] = (a[i] - am * g.nm[i]) / g.nm_length;
  double e[3];
  cross(g.as, c, e);
  for (int i = 0; i < 3; ++i)
    f.ar[i] += e[i];
  cross(c, g.ar, f.as);
  if (!mid_surface)
    return;
  const double as_ = dot(a, g.ns);
  for (int i = 0; i < 3; ++i)
    c[i] = (a[i] - as_ * g.ns[i]) / g.ns_length;
  cross(g.bs, c, f.br);
  cross(c, g.br, f.bs);
}

/// Adds the slave face's unit normal at point p to @p n (the mid-surface frame) and
/// keeps the slave tangents in @p frame; returns |b_r x b_s|.
[[gnu::always_inline]] inline double
add_slave_normal(const InterfacePoints &ip,
                 const unsigned int p,
                 const double *__restrict u,
                 double n[3],
                 FrameGeometry &frame)
{
  const unsigned int nf = ip.slave_face_per_point;
  const std::size_t of = static_cast<std::size_t>(p) * nf;
  double *br = frame.br, *bs = frame.bs;
  for (int i = 0; i < 3; ++i)
  {
    br[i] = ip.slave_tangent_r[3 * p + i];
    bs[i] = ip.slave_tangent_s[3 * p + i];
  }
  for (unsigned int c = 0; c < nf; ++c)
    for (int i = 0; i < 3; ++i)
    {
      const double uc = u[3 * ip.slave_face_nodes[of + c] + i];
      br[i] += ip.slave_face_dr[of + c] * uc;
      bs[i] += ip.slave_face_ds[of + c] * uc;
    }
  const double length = unit_normal(br, bs, frame.ns);
  for (int i = 0; i < 3; ++i)
    n[i] += frame.ns[i];
  return length;
}

/// Jump, frame and traction at point p; templated on the point's node counts (0:
/// read them at run time). Debonding laws (Law::tracks_faces) also get what the frame
/// is made of in @p frame, for its virtual work.
/// The displacement jump g = sum_b N_b u_b - sum_a N_a u_a (+ g0) and the current
/// master tangents a_r, a_s at point p.
template <int NS, int NM>
[[gnu::always_inline]] inline void
jump_and_tangents(const InterfacePoints &ip, const unsigned int p, const double *__restrict u,
                  double g[3], double ar[3], double as[3])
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
  for (int i = 0; i < 3; ++i)
  {
    g[i] = 0;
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
  // The current separation x_m - x_s (g0 = 0 and o = 0 everywhere on plies that were
  // paired flat and never re-paired: the loads are skipped).
  if (ip.separated)
    for (int i = 0; i < 3; ++i)
      g[i] += ip.g0[3 * p + i];
}

/// Whether the slave point has slid more than a tenth of the partner face from the
/// partner point: x_s - x_m = a_r dr + a_s ds in the least-squares sense (the metric of
/// the tangents). A tenth: the partner point stays near the closest point, and a point
/// on a face edge (every nodal point) does not flip between neighbours.
[[gnu::always_inline]] inline bool
off_partner(const double g[3], const double ar[3], const double as[3])
{
  const double grr = dot(ar, ar), grs = dot(ar, as), gss = dot(as, as);
  const double hr = -dot(g, ar), hs = -dot(g, as);
  const double det = grr * gss - grs * grs;
  constexpr double drift = 0.1;
  return std::abs(gss * hr - grs * hs) > drift * det || std::abs(grr * hs - grs * hr) > drift * det;
}

// Forced inline: the force loop is the hot path of tied interfaces (measured: 2.6 x
// slower as a call).
template <int NS, int NM, class Law>
[[gnu::always_inline]] inline double
evaluate(const InterfacePoints &ip,
         Law &law,
         const unsigned int p,
         const double *__restrict u,
         InterfacePointState &st,
         FrameGeometry &frame)
{
  double g[3], ar[3], as[3];
  jump_and_tangents<NS, NM>(ip, p, u, g, ar, as);
  double n[3];
  const double nm_length = unit_normal(ar, as, n);
  if constexpr (Law::tracks_faces)
  {
    frame.nm_length = nm_length;
    for (int i = 0; i < 3; ++i)
    {
      frame.d[i] = g[i];
      frame.ar[i] = ar[i];
      frame.as[i] = as[i];
      frame.nm[i] = n[i];
    }
  }
  if (ip.slave_face_per_point > 0)
  {
    // Mid-surface normal: the mean of the master's and the slave face's unit normals.
    frame.ns_length = add_slave_normal(ip, p, u, n, frame);
    frame.sum_length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double nn = 1 / frame.sum_length;
    for (int i = 0; i < 3; ++i)
      n[i] *= nn;
  }
  for (int i = 0; i < 3; ++i)
    n[i] *= ip.normal_sign;
  // t1: the master tangent a_r in the plane normal to n (already normal to n_m).
  if (ip.slave_face_per_point > 0)
  {
    const double an = dot(ar, n);
    for (int i = 0; i < 3; ++i)
      ar[i] -= an * n[i];
  }
  const double q_length = std::sqrt(dot(ar, ar));
  frame.q_length = q_length;
  const double nar = 1 / q_length;
  for (int i = 0; i < 3; ++i)
    ar[i] *= nar;
  double t2[3];
  cross(n, ar, t2);
  st.gap[0] = dot(g, n);
  st.gap[1] = dot(g, ar);
  st.gap[2] = dot(g, t2);
  if (ip.separated)
    for (int i = 0; i < 3; ++i)
      st.gap[i] -= ip.offset[3 * p + i];
  const double energy = law(p, st.gap, st.traction);
  for (int i = 0; i < 3; ++i)
  {
    st.normal[i] = n[i];
    st.tangent1[i] = ar[i];
    st.tangent2[i] = t2[i];
  }
  return energy;
}

/// Adds the virtual work of the frame's rotation (frame_forces) at point p, times its
/// weight @p w, to the nodes of the faces that make the frame.
template <int NM>
[[gnu::always_inline]] inline void
add_frame_forces(const InterfacePoints &ip,
                 const unsigned int p,
                 const double w,
                 const FrameGeometry &frame,
                 const InterfacePointState &st,
                 double *__restrict force)
{
  const bool mid_surface = ip.slave_face_per_point > 0;
  FrameForces f;
  frame_forces(frame, st.traction, st.normal, st.tangent1, ip.normal_sign, mid_surface, f);
  const int nm = NM > 0 ? NM : static_cast<int>(ip.master_per_point);
  const std::size_t o = static_cast<std::size_t>(p) * nm;
  for (int b = 0; b < nm; ++b)
  {
    double *fm = force + 3 * ip.master_nodes[o + b];
    const double dr = w * ip.master_dr[o + b], ds = w * ip.master_ds[o + b];
    for (int i = 0; i < 3; ++i)
      fm[i] += dr * f.ar[i] + ds * f.as[i];
  }
  if (!mid_surface)
    return;
  const unsigned int nf = ip.slave_face_per_point;
  const std::size_t of = static_cast<std::size_t>(p) * nf;
  for (unsigned int c = 0; c < nf; ++c)
  {
    double *fs = force + 3 * ip.slave_face_nodes[of + c];
    const double dr = w * ip.slave_face_dr[of + c], ds = w * ip.slave_face_ds[of + c];
    for (int i = 0; i < 3; ++i)
      fs[i] += dr * f.br[i] + ds * f.bs[i];
  }
}

template <int NS, int NM, class Law>
double
forces(const InterfacePoints &ip,
       Law &law,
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
    FrameGeometry frame{};
    const double w = ip.weight[p];
    energy += w * evaluate<NS, NM>(ip, law, p, u, st, frame);
    if constexpr (Law::tracks_faces)
    {
      law.track(p, frame);
      add_frame_forces<NM>(ip, p, w, frame, st, force);
    }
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
/// Dispatch on the node counts of the points.
template <class Law>
double
dispatch(const InterfacePoints &ip,
         Law &law,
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

/// The tie as a point law.
struct Tie
{
  static constexpr bool tracks_faces = false;
  const TiedLaw &law;
  double
  operator()(unsigned int, const double gap[3], double t[3]) const
  {
    return law.traction(gap, t);
  }
};

/// A debonding law with its per-point history; sums what it releases.
struct Debonding
{
  static constexpr bool tracks_faces = true;
  const CohesiveParameters &parameters;
  CohesiveState *state; ///< the history of point p is state[p - first]
  unsigned int first;
  const double *weight;
  InterfaceTotals &totals;
  double
  operator()(unsigned int p, const double gap[3], double t[3])
  {
    CohesiveState &s = state[p - first];
    if (s.past_edge)
    {
      // Slid past the edge of the other ply: nothing to touch (and no traction to
      // start the frictional work from when it comes back).
      t[0] = t[1] = t[2] = 0;
      s.last_shear_traction[0] = s.last_shear_traction[1] = 0;
      return 0;
    }
    double stored;
    if (below_onset(s, gap, t, stored))
      return stored;
    const double fracture = s.dissipated, friction = s.friction_work;
    const CohesiveResponse r = cohesive_traction(parameters, gap, s);
    for (int i = 0; i < 3; ++i)
      t[i] = r.traction[i];
    totals.fracture += weight[p] * (s.dissipated - fracture);
    totals.friction += weight[p] * (s.friction_work - friction);
    return r.stored_energy;
  }
  /**
   * The fast path of the intact majority: a point that has never damaged and whose gap
   * lies inside the onset ellipse (<g_N>/g0_N)^2 + (g_T/g0_T)^2 < 1 (eq. 12's kappa < 0
   * for Mi-Crisfield; for Benzeggagh-Kenane the same ellipse is the mixed-mode onset
   * dm <= dm0 of Camanho and Davila) carries the linear penalty traction, eqs. 18-19
   * with no damage, and its history changes only by the gap and shear traction of the
   * call: cohesive_traction() would give the same traction, bit for bit (the stored
   * energy to round-off), at a fraction of the cost (no square roots, no damage
   * functions). A margin of 1e-9 leaves the
   * points at the ellipse to the full law, whose square roots round otherwise.
   */
  [[gnu::always_inline]] bool
  below_onset(CohesiveState &s, const double gap[3], double t[3], double &stored) const
  {
    if (s.debonded || s.damage_driver > 0)
      return false;
    // The ellipse times g0_N^2 g0_T^2: products only.
    const double gp = gap[0] > 0 ? gap[0] : 0.0, gt2 = gap[1] * gap[1] + gap[2] * gap[2];
    const double n2 = parameters.g0_normal * parameters.g0_normal,
                 t2 = parameters.g0_shear * parameters.g0_shear;
    if (gp * gp * t2 + gt2 * n2 >= (1 - 1e-9) * n2 * t2)
      return false;
    t[0] = gap[0] > 0 ? parameters.stiffness_normal * gap[0] : parameters.contact_normal * gap[0];
    t[1] = parameters.stiffness_shear * gap[1];
    t[2] = parameters.stiffness_shear * gap[2];
    for (int i = 0; i < 3; ++i)
      s.last_gap[i] = gap[i];
    s.last_shear_traction[0] = t[1];
    s.last_shear_traction[1] = t[2];
    const double gm = gap[0] < 0 ? -gap[0] : 0.0;
    stored = 0.5 * parameters.contact_normal * gm * gm +
             0.5 * (parameters.stiffness_normal * gp * gp + parameters.stiffness_shear * gt2);
    return true;
  }

  /// Flags a fully debonded point that slid away from its partner point (the slide
  /// is checked only for debonded points: the others do not re-pair).
  [[gnu::always_inline]] void
  track(unsigned int p, const FrameGeometry &frame)
  {
    CohesiveState &s = state[p - first];
    if (!s.debonded || s.repair)
      return;
    // A point past the edge is flagged every step: it re-pairs when it slides back.
    if (s.past_edge || off_partner(frame.d, frame.ar, frame.as))
    {
      s.repair = true;
      ++totals.leaving;
    }
  }
};
} // namespace

double
add_interface_forces(const InterfacePoints &ip,
                     const TiedLaw &law,
                     const unsigned int begin,
                     const unsigned int end,
                     const double *u,
                     double *force)
{
  Tie tie{law};
  return dispatch(ip, tie, begin, end, u, force);
}

InterfaceTotals
add_debonding_interface_forces(const InterfacePoints &ip,
                               const CohesiveParameters &parameters,
                               CohesiveState *state,
                               const unsigned int begin,
                               const unsigned int end,
                               const double *u,
                               double *force)
{
  InterfaceTotals totals;
  Debonding law{parameters, state, 0, ip.weight.data(), totals};
  totals.stored = dispatch(ip, law, begin, end, u, force);
  return totals;
}

InterfacePointState
interface_point_state(const InterfacePoints &ip,
                      const TiedLaw &law,
                      const unsigned int p,
                      const double *u)
{
  InterfacePointState st;
  FrameGeometry frame{};
  Tie tie{law};
  evaluate<0, 0>(ip, tie, p, u, st, frame);
  return st;
}

InterfacePointState
interface_point_state(const InterfacePoints &ip,
                      const CohesiveParameters &parameters,
                      CohesiveState state,
                      const unsigned int p,
                      const double *u)
{
  // Evaluated on a copy of the history: output does not advance it.
  InterfacePointState st;
  InterfaceTotals totals;
  FrameGeometry frame{};
  Debonding law{parameters, &state, p, ip.weight.data(), totals};
  evaluate<0, 0>(ip, law, p, u, st, frame);
  return st;
}
} // namespace plydem
