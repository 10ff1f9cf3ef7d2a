#include <plydem/scene/input_error.h>
#include <plydem/scene/text.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>
#include <plydem/solver/state.h>
#include <plydem/solver/ties.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace plydem
{
bool
has_ties(const Model &model)
{
  return std::any_of(model.interfaces.begin(), model.interfaces.end(),
                     [](const ModelInterface &mi) { return !mi.tie_eligible.empty(); });
}

std::string
tie_caveat(const Model &model)
{
  const bool released =
      std::any_of(model.interfaces.begin(), model.interfaces.end(),
                  [](const ModelInterface &mi) { return mi.release_stiffness > 0; });
  if (!released || model.scene.mesh.degree != 2)
    return "";
  return "'Interfaces / Intact points' = 'tie' on degree-2 plies takes nodal interface points, "
         "which delaminate more than the Gauss points the penalty form takes there by default "
         "(the 6.2 plates: 1.27-1.36 x the area; ties and penalty springs at the same nodal "
         "points agree within 6 %, doc/performance.md): compare with 'penalty' where the "
         "delaminated area matters";
}

TieSet::TieSet(const Model &m) : model(m)
{
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    const InterfacePoints &ip = mi.paired.points;
    for (unsigned int p = 0; p < mi.tie_eligible.size(); ++p)
    {
      if (!mi.tie_eligible[p])
        continue;
      Tie t{k, p, ip.slave_nodes[p], 0, {}, {}};
      for (unsigned int b = 0; b < ip.master_per_point; ++b)
        if (std::abs(ip.master_values[p * ip.master_per_point + b]) > tie_weight_floor)
        {
          t.masters[t.n_masters] = ip.master_nodes[p * ip.master_per_point + b];
          t.values[t.n_masters++] = ip.master_values[p * ip.master_per_point + b];
        }
      candidates.push_back(t);
      touched.push_back(t.slave);
      touched.insert(touched.end(), t.masters.begin(), t.masters.begin() + t.n_masters);
    }
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  tied_mass = model.mass;
}

void
TieSet::refresh(const State &state)
{
  ties.clear();
  tied_mass = model.mass;
  slave_flag.assign(empty() ? 0 : model.n_nodes, 0);
  for (const Tie &t : candidates)
  {
    const ModelInterface &mi = model.interfaces[t.interface];
    // A tied interface's points are tied for good; a debonding one's until released.
    if (mi.debonding && !state.interfaces[t.interface].points[t.point].tied)
      continue;
    ties.push_back(t);
    slave_flag[t.slave] = 1;
    for (unsigned int b = 0; b < t.n_masters; ++b)
      tied_mass[t.masters[b]] += t.values[b] * model.mass[t.slave];
  }
  kept.resize(ties.size());
  own.clear();
  for (unsigned int i = 0; i < ties.size(); ++i)
    if (node_rank.empty() || node_rank[ties[i].slave] == rank)
      own.push_back(i);
}

void
TieSet::set_rank(const std::vector<unsigned int> &ranks,
                 const unsigned int r,
                 const std::string &scene_file)
{
  node_rank = ranks;
  rank = r;
  for (const Tie &t : candidates)
    for (unsigned int b = 0; b < t.n_masters; ++b)
      if (node_rank[t.masters[b]] != node_rank[t.slave])
      {
        const double *x = &model.X[3 * std::size_t(t.slave)];
        std::ostringstream at;
        at << "(" << x[0] << ", " << x[1] << ", " << x[2] << ")";
        throw InputError(
            "bad input in " + printable(scene_file) +
            ": entry 'Interfaces / Intact points' = "
            "'tie': a point of " +
            model.interface_name(t.interface) + " at " + at.str() +
            " is tied to nodes of two MPI ranks (non-matching plies across the partition); "
            "allowed: fewer ranks, matching in-plane meshes, or 'penalty'");
      }
}

void
TieSet::carry_forces(double *f, const State &state)
{
  for (const unsigned int i : own)
  {
    const Tie &t = ties[i];
    for (unsigned int d = 0; d < 3; ++d)
    {
      const double fs = f[3 * t.slave + d];
      kept[i][d] = fs;
      kept[i][3 + d] = state.v[3 * t.slave + d];
      for (unsigned int b = 0; b < t.n_masters; ++b)
        f[3 * t.masters[b] + d] += t.values[b] * fs;
      f[3 * t.slave + d] = 0;
    }
  }
}

void
TieSet::interpolate_slaves(std::vector<double> &v) const
{
  for (const Tie &t : ties)
    for (unsigned int d = 0; d < 3; ++d)
    {
      double v_s = 0;
      for (unsigned int b = 0; b < t.n_masters; ++b)
        v_s += t.values[b] * v[3 * std::size_t(t.masters[b]) + d];
      v[3 * std::size_t(t.slave) + d] = v_s;
    }
}

void
TieSet::follow(State &state, const UpdateCoefficients &c, double &ke, double &dd) const
{
  for (const unsigned int i : own)
  {
    const Tie &t = ties[i];
    const double m = model.mass[t.slave];
    for (unsigned int d = 0; d < 3; ++d)
    {
      const std::size_t j = 3 * std::size_t(t.slave) + d;
      const double v_old = kept[i][3 + d], v_coast = state.v[j];
      // The update's terms for the slave (update_dofs), which is not a degree of
      // freedom of the tied system.
      ke -= 0.5 * m * v_old * (v_old + c.w * (v_coast - v_old));
      dd -= m * v_old * v_old;
      double v_new = 0;
      for (unsigned int b = 0; b < t.n_masters; ++b)
        v_new += t.values[b] * state.v[3 * std::size_t(t.masters[b]) + d];
      state.u[j] += c.dt * (v_new - v_coast);
      state.v[j] = v_new;
    }
  }
}

double
TieSet::kinetic_loss(const Tie &t, const State &state) const
{
  // The tie carried m_s N_b to master b, which then moves with v_b; released, the slave
  // moves with sum_b N_b v_b: the same momentum, and the kinetic energy less by
  // m_s / 2 (sum_b N_b v_b^2 - (sum_b N_b v_b)^2) (zero on matching faces).
  double lost = 0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    double mean = 0, square = 0;
    for (unsigned int b = 0; b < t.n_masters; ++b)
    {
      const double v = state.v[3 * std::size_t(t.masters[b]) + d];
      mean += t.values[b] * v;
      square += t.values[b] * v * v;
    }
    lost += 0.5 * model.mass[t.slave] * (square - mean * mean);
  }
  return lost;
}

double
TieSet::release_at_onset(State &state, const UpdateCoefficients &c)
{
  double energy = 0;
  released_points.clear();
  for (const unsigned int i : own)
  {
    const Tie &t = ties[i];
    const ModelInterface &mi = model.interfaces[t.interface];
    if (!mi.debonding)
      continue;
    // The tie's force on the slave over the step just taken, and its traction.
    const double m = model.mass[t.slave];
    double lambda[3];
    for (unsigned int d = 0; d < 3; ++d)
      lambda[d] =
          m * (state.v[3 * t.slave + d] / c.damp_b - c.damp_a * kept[i][3 + d]) / c.h + kept[i][d];
    InterfaceState &is = state.interfaces[t.interface];
    InterfacePoints &ip = is.pairing;
    const CohesiveParameters &law = mi.cohesive;
    // The criterion is at most |t|^2 / min(sigma_N, sigma_T)^2: most points are far
    // from it, and need no frame.
    const double w = ip.weight[t.point];
    const double bound = std::min(law.strength_normal, law.strength_shear) * w;
    if (lambda[0] * lambda[0] + lambda[1] * lambda[1] + lambda[2] * lambda[2] < bound * bound)
      continue;
    const InterfacePointState st =
        interface_point_state(ip, law, is.points[t.point], t.point, state.u.data());
    const double *axes[3] = {st.normal, st.tangent1, st.tangent2};
    double tl[3];
    for (unsigned int a = 0; a < 3; ++a)
      tl[a] = (axes[a][0] * lambda[0] + axes[a][1] * lambda[1] + axes[a][2] * lambda[2]) / w;
    const double tn = std::max(tl[0], 0.0) / law.strength_normal;
    const double tt2 = (tl[1] * tl[1] + tl[2] * tl[2]) / (law.strength_shear * law.strength_shear);
    const double index = tn * tn + tt2;
    if (!(index >= 1))
      continue;
    const double scale = 1 / std::sqrt(index);
    const double K = mi.release_stiffness;
    CohesiveState &cs = is.points[t.point];
    cs = CohesiveState();
    double stored = 0;
    for (unsigned int a = 0; a < 3; ++a)
    {
      // With kinematic contact the faces' pressure is the contact's from the start: the
      // springs take the normal traction only where it pulls.
      const double ta = a == 0 && mi.kinematic_contact ? scale * std::max(tl[0], 0.0) : scale * tl[a];
      const double g = ta / K;
      ip.offset[3 * t.point + a] = st.gap[a] - g;
      cs.last_gap[a] = g;
      stored += 0.5 * ta * g;
    }
    cs.last_shear_traction[0] = scale * tl[1];
    cs.last_shear_traction[1] = scale * tl[2];
    ip.separated = true;
    energy += w * stored - kinetic_loss(t, state);
    released_points.emplace_back(t.interface, t.point);
  }
  if (!released_points.empty() && node_rank.empty())
    refresh(state);
  return energy;
}
} // namespace plydem
