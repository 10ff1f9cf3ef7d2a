#include <plydem/fracture/crack_insertion.h>
#include <plydem/interface/crack_faces.h>
#include <plydem/material/hoffman.h>
#include <plydem/material/orthotropic.h>
#include <plydem/solver/model.h>
#include <plydem/solver/rebuild.h>
#include <plydem/solver/state.h>

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace plydem
{
namespace
{
using Vec3 = std::array<double, 3>;

/// A facet's normal is within this angle of the fibre plane (matrix) or of the fibre
/// axis (fibre): grid facets of 0 and 90 degree plies are exactly so; a facet at an
/// angle between the two never cracks (doc/theory.md §8d).
const double facet_angle_tolerance = std::sin(5 * M_PI / 180);

/// A facet with a neighbour on the other side.
struct Facet
{
  unsigned int cell_a, face_a, cell_b;
  CrackKind kind;
  /// Unit, reference configuration, from cell a to cell b: of the material plane the
  /// facet stands for (material_plane_normal), which its criterion takes.
  Vec3 normal;
  double area;
};

/// Face @p f of cell @p c of @p m in the reference configuration: its unit normal out of
/// the cell (towards the cell on its other side), area and centre.
struct FaceGeometry
{
  Vec3 normal, centre;
  double area;
};

FaceGeometry
face_geometry(const PlyMesh &m, const unsigned int c, const unsigned int f)
{
  const unsigned int vpc = m.vertices_per_cell;
  const auto X = [&](unsigned int a) { return &m.vertices[3 * std::size_t(m.cell_vertices[std::size_t(c) * vpc + a])]; };
  const auto &local = face_vertices(vpc, f);
  Vec3 cell_centre{};
  FaceGeometry g{};
  g.normal = twice_area_vector(m, c, f);
  const double twice = std::sqrt(g.normal[0] * g.normal[0] + g.normal[1] * g.normal[1] +
                                 g.normal[2] * g.normal[2]);
  for (const unsigned int a : local)
    for (unsigned int d = 0; d < 3; ++d)
      g.centre[d] += X(a)[d] / local.size();
  for (unsigned int a = 0; a < vpc; ++a)
    for (unsigned int d = 0; d < 3; ++d)
      cell_centre[d] += X(a)[d] / vpc;
  double out = 0;
  for (unsigned int d = 0; d < 3; ++d)
    out += g.normal[d] * (g.centre[d] - cell_centre[d]);
  for (auto &x : g.normal)
    x *= (out < 0 ? -1 : 1) / twice;
  g.area = 0.5 * twice;
  return g;
}

/**
 * The normal of the material plane that a facet of @p kind with unit normal @p n stands
 * for: @p n without its component along the fibres (a matrix crack lies in a plane of
 * the fibres), or the fibre axis (a fibre break is normal to them). A facet a few
 * degrees off that plane (an unstructured or distorted mesh) then cracks at the
 * plane's strength, not at the higher normal traction its tilt would give it.
 */
Vec3
material_plane_normal(const Vec3 &n, const Vec3 &fibre, const CrackKind kind)
{
  const double along = n[0] * fibre[0] + n[1] * fibre[1] + n[2] * fibre[2];
  Vec3 m = kind == CrackKind::fibre
               ? Vec3{{along < 0 ? -fibre[0] : fibre[0], along < 0 ? -fibre[1] : fibre[1],
                       along < 0 ? -fibre[2] : fibre[2]}}
               : Vec3{{n[0] - along * fibre[0], n[1] - along * fibre[1], n[2] - along * fibre[2]}};
  const double length = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  for (double &x : m)
    x /= length;
  return m;
}

/**
 * The facet between face @p fa of cell @p ca and cell @p cb of mesh @p m, of a ply with
 * fibres along @p fibre; false when it is neither parallel nor normal to the fibres.
 */
bool
classify_facet(const PlyMesh &m, const Vec3 &fibre, const unsigned int ca, const unsigned int fa,
               const unsigned int cb, Facet &facet)
{
  const FaceGeometry g = face_geometry(m, ca, fa);
  const Vec3 &n = g.normal;
  const double along = std::abs(n[0] * fibre[0] + n[1] * fibre[1] + n[2] * fibre[2]);
  const bool matrix = along <= facet_angle_tolerance;
  if (!matrix && along < std::cos(std::asin(facet_angle_tolerance)))
    return false;
  const CrackKind kind = matrix ? CrackKind::matrix : CrackKind::fibre;
  facet = {ca, fa, cb, kind, material_plane_normal(n, fibre, kind), g.area};
  return true;
}

/// sigma . n for a symmetric tensor in components 11 22 33 23 13 12.
Vec3
traction_of(const std::array<double, 6> &s, const Vec3 &n)
{
  return {{s[0] * n[0] + s[5] * n[1] + s[4] * n[2], s[5] * n[0] + s[1] * n[1] + s[3] * n[2],
           s[4] * n[0] + s[3] * n[1] + s[2] * n[2]}};
}
} // namespace

struct CrackInsertion::PlyFacets
{
  std::vector<Facet> facets;
  /// Per cell: it has a facet that may crack (the Hoffman gate skips the others).
  std::vector<char> has_facet;
  /// Per cell geometry: the volume means of the shape-function gradients, [g][a][j].
  std::vector<double> mean_gradient;
};

namespace
{
/// The volume means of dN_a/dX_j of every geometry of @p b.
std::vector<double>
mean_gradients(const ElementBlock &b)
{
  const unsigned int na = b.nodes_per_cell, nq = b.n_qp, ng = b.jxw.size() / nq;
  std::vector<double> g(std::size_t(ng) * na * 3, 0.0);
  for (unsigned int k = 0; k < ng; ++k)
  {
    double volume = 0;
    for (unsigned int q = 0; q < nq; ++q)
      volume += b.jxw[k * nq + q];
    for (unsigned int a = 0; a < na; ++a)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int q = 0; q < nq; ++q)
          g[(std::size_t(k) * na + a) * 3 + j] +=
              b.gradients[((std::size_t(k) * na + a) * 3 + j) * nq + q] * b.jxw[k * nq + q] / volume;
  }
  return g;
}

/**
 * The 2nd Piola-Kirchhoff stress of cell @p c (laminate frame, components 11 22 33 23 13
 * 12) from its mean displacement gradient H = sum_a u_a (x) mean(dN_a/dX): the exact
 * volume mean of the small-strain stress of the cell, at the cost of one point (the
 * mean of the quadratic part of E differs by the square of the gradient's variation);
 * less the cell's mean plastic strain.
 */
std::array<double, 6>
mean_cell_stress(const ElementBlock &b, const std::vector<double> &mean_gradient,
                 const PlasticState *plastic, const unsigned int c, const double *u)
{
  const unsigned int na = b.nodes_per_cell;
  const double *g = &mean_gradient[std::size_t(b.cell_geometry[c]) * na * 3];
  double H[3][3] = {};
  for (unsigned int a = 0; a < na; ++a)
  {
    const double *ua = &u[3 * std::size_t(b.cell_nodes[std::size_t(c) * na + a])];
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        H[i][j] += ua[i] * g[3 * a + j];
  }
  double E[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      E[i][j] = 0.5 * (H[i][j] + H[j][i] + H[0][i] * H[0][j] + H[1][i] * H[1][j] + H[2][i] * H[2][j]);
  double e[6] = {E[0][0], E[1][1], E[2][2], 2 * E[1][2], 2 * E[0][2], 2 * E[0][1]};
  if (plastic && plastic->yielded[c])
  {
    const double *W = &b.jxw[std::size_t(b.cell_geometry[c]) * b.n_qp];
    double volume = 0;
    for (unsigned int q = 0; q < b.n_qp; ++q)
      volume += W[q];
    for (unsigned int q = 0; q < b.n_qp; ++q)
      for (unsigned int I = 0; I < 6; ++I)
        e[I] -= plastic->plastic_strain[6 * (std::size_t(c) * b.n_qp + q) + I] * W[q] / volume;
  }
  std::array<double, 6> s{};
  for (unsigned int I = 0; I < 6; ++I)
    for (unsigned int J = 0; J < 6; ++J)
      s[I] += b.C[6 * I + J] * e[J];
  return s;
}
} // namespace

CrackInsertion::CrackInsertion(const Model &model)
{
  const FractureSpec &f = model.scene.fracture;
  hoffman.resize(model.plies.size());
  for (const auto &ply : model.plies)
    if (f.on(ply->index) && f.imminence > 0)
      hoffman[ply->index] = std::make_unique<HoffmanModel>(
          make_hoffman_model(ply_stiffness(ply->material), ply->material.strengths, ply->angle, 0,
                             1e-12, 50, 1, ply->material.name.c_str()));
  build_facets(model);
}

CrackInsertion::~CrackInsertion() = default;

void
CrackInsertion::build_facets(const Model &model)
{
  facets.clear();
  facets.resize(model.plies.size());
  facets_of = &model;
  for (const auto &ply : model.plies)
    if (model.scene.fracture.on(ply->index))
      facets[ply->index] = ply_facets(model, *ply);
}

std::unique_ptr<CrackInsertion::PlyFacets>
CrackInsertion::ply_facets(const Model &model, const Ply &ply)
{
  auto pf = std::make_unique<PlyFacets>();
  // Facets cracked already (either side): a crack front inside the ply leaves their
  // vertices shared, so they look like any other interior face.
  std::set<std::pair<unsigned int, unsigned int>> cracked;
  for (const CrackSet &set : model.topology.cracks)
    if (set.ply == ply.index)
      for (const FacePair &f : set.faces)
      {
        cracked.insert({f.cell_a, f.face_a});
        cracked.insert({f.cell_b, f.face_b});
      }
  const PlyMesh &m = ply.mesh;
  const unsigned int vpc = m.vertices_per_cell, nf = vpc == 8 ? 6 : 5;
  const Vec3 fibre = {{std::cos(ply.angle), std::sin(ply.angle), 0}};
  pf->has_facet.assign(m.n_cells(), 0);
  // Every face by its sorted vertices; equal neighbours in the sorted list are the two
  // sides of an interior face (a face whose vertices a crack has doubled has none).
  struct Side
  {
    std::array<unsigned int, 4> key;
    unsigned int cell, face;
  };
  std::vector<Side> sides;
  sides.reserve(std::size_t(m.n_cells()) * nf);
  for (unsigned int c = 0; c < m.n_cells(); ++c)
    for (unsigned int f = 0; f < nf; ++f)
    {
      Side s{{{~0u, ~0u, ~0u, ~0u}}, c, f};
      const auto &local = face_vertices(vpc, f);
      for (unsigned int i = 0; i < local.size(); ++i)
        s.key[i] = m.cell_vertices[std::size_t(c) * vpc + local[i]];
      sort_corners(s.key, local.size());
      sides.push_back(s);
    }
  std::sort(sides.begin(), sides.end(), [](const Side &a, const Side &b)
            { return std::tie(a.key, a.cell) < std::tie(b.key, b.cell); });
  std::vector<std::pair<unsigned int, unsigned int>> pairs; // (side a, side b)
  for (std::size_t k = 0; k + 1 < sides.size(); ++k)
    if (sides[k].key == sides[k + 1].key)
      pairs.push_back({k, k + 1});
  // In the order of cell a, face a (deterministic whatever the sort did with ties).
  std::sort(pairs.begin(), pairs.end(), [&](const auto &x, const auto &y)
            { return std::tie(sides[x.first].cell, sides[x.first].face) <
                     std::tie(sides[y.first].cell, sides[y.first].face); });
  for (const auto &[ia, ib] : pairs)
  {
    const Side &a = sides[ia], &b = sides[ib];
    if (cracked.count({a.cell, a.face}) || cracked.count({b.cell, b.face}))
      continue;
    Facet facet;
    if (!classify_facet(m, fibre, a.cell, a.face, b.cell, facet))
      continue;
    pf->facets.push_back(facet);
    pf->has_facet[a.cell] = pf->has_facet[b.cell] = 1;
  }
  pf->mean_gradient = mean_gradients(ply.block);
  return pf;
}

std::array<std::size_t, 2>
CrackInsertion::facet_counts(const Model &model, const Ply &ply)
{
  std::array<std::size_t, 2> n{{0, 0}};
  const auto pf = ply_facets(model, ply);
  for (const Facet &f : pf->facets)
    ++n[f.kind == CrackKind::matrix ? 0 : 1];
  return n;
}

bool
strip_leaves_out(const Ply &ply, const CrackKind kind, const std::array<bool, 2> &one_cell)
{
  // The crack's in-plane normal: across the fibres for a matrix crack, along them for a
  // fibre break.
  const double c = std::cos(ply.angle), s = std::sin(ply.angle);
  const double nx = kind == CrackKind::matrix ? -s : c, ny = kind == CrackKind::matrix ? c : s;
  const double within = std::cos(5 * M_PI / 180);
  return (one_cell[0] && std::abs(nx) > within) || (one_cell[1] && std::abs(ny) > within);
}

std::string
uncrackable_ply(const Ply &ply,
                const std::array<std::size_t, 2> &counts,
                const std::array<bool, 2> &one_cell)
{
  const bool no_matrix = counts[0] == 0 && !strip_leaves_out(ply, CrackKind::matrix, one_cell),
             no_fibre = counts[1] == 0 && !strip_leaves_out(ply, CrackKind::fibre, one_cell);
  if (!no_matrix && !no_fibre)
    return "";
  std::ostringstream s;
  s << "ply " << ply.index + 1 << " (" << ply.angle * 180 / M_PI << "°) has fracture on but "
    << (counts[0] + counts[1] == 0 ? "no facet that can crack"
        : counts[0] == 0           ? "no facet along its fibres (no matrix crack can form)"
                                   : "no facet across its fibres (no fibre can break)")
    << ": cracks open only on cell faces within 5° of the fibre plane or normal to the fibres, "
       "and its mesh has "
    << (counts[0] + counts[1] == 0 ? "none" : "none of that kind")
    << " (the laminate grid has both for 0° and 90° plies only; mesh the ply along its fibres, "
       "e.g. with 'Mesh / In-plane mesh = fibre-aligned')";
  return s.str();
}

bool
CrackInsertion::due(const State &state) const
{
  return !state.cracks.empty() && state.n_steps >= state.crack_check.next_step;
}

namespace
{
/**
 * The step of the next check: from how sqrt(index) of the most loaded facet has grown
 * over the last checks (its rate and, over three checks, the change of the rate, which
 * a load that speeds up has) the step at which it would reach 1 is estimated, and the
 * next check comes at half the way there; never more than twice the last interval
 * later (so the estimate is renewed as the load changes), at least the next step and at
 * most `Check interval` steps on. A facet then passes its strength by about half a
 * check's load increase at most, however long the interval.
 */
void
schedule_next_check(State &state, const double root, const unsigned int interval)
{
  auto &c = state.crack_check;
  const double since = double(state.n_steps - c.last_step);
  double wait = 1; // a rate needs two checks
  double rate = -1;
  if (c.last_root >= 0 && since > 0)
  {
    rate = (root - c.last_root) / since;
    wait = std::min(double(interval), 2 * since);
    if (rate > 0)
    {
      double to_failure = (1 - root) / rate;
      if (c.last_rate > 0 && rate > c.last_rate)
      {
        // Constant acceleration a: root + rate s + a s^2 / 2 = 1.
        const double a = (rate - c.last_rate) / since;
        to_failure = (std::sqrt(rate * rate + 2 * a * (1 - root)) - rate) / a;
      }
      wait = std::min(wait, 0.5 * to_failure);
    }
  }
  c.last_rate = rate;
  c.last_root = root;
  c.last_step = state.n_steps;
  c.next_step = state.n_steps + static_cast<unsigned long>(std::max(1.0, wait));
}
} // namespace

std::vector<CrackedFacet>
CrackInsertion::check(const Model &model, State &state, const Scope *scope)
{
  if (facets_of != &model)
    build_facets(model);
  const FractureSpec &spec = model.scene.fracture;
  std::vector<CrackedFacet> result;
  double largest = 0; // the largest index of a facet that stays closed
  for (const auto &ply : model.plies)
  {
    if (!spec.on(ply->index))
      continue;
    const ElementBlock &b = ply->block;
    const PlyFacets &pf = *facets[ply->index];
    const PlasticState *plastic = state.plastic_of(ply->index);
    // The cells whose facets are checked: all, or (Imminence > 0) those where the
    // largest Hoffman index at a point reaches it (paper section 5).
    // (Worked out when first asked: on several ranks a rank asks of its own cells and
    // their neighbours only.)
    std::vector<signed char> candidate(b.n_cells, spec.imminence > 0 ? -1 : 1);
    const auto is_candidate = [&](const unsigned int c)
    {
      if (candidate[c] < 0)
      {
        candidate[c] = 0;
        for (unsigned int q = 0; q < b.n_qp && !candidate[c] && pf.has_facet[c]; ++q)
        {
          std::array<double, 6> strain, stress;
          point_strain_stress(b, plastic, c, q, state.u.data(), strain, stress);
          const std::array<double, 6> s = to_ply_frame(stress, ply->angle);
          candidate[c] = hoffman_index(*hoffman[ply->index], s.data()) >= spec.imminence;
        }
      }
      return candidate[c] != 0;
    };
    // The mean stress of the cells next to a candidate.
    std::vector<std::array<double, 6>> mean(b.n_cells);
    std::vector<char> have(b.n_cells, 0);
    const auto mean_stress = [&](unsigned int c) -> const std::array<double, 6> &
    {
      if (!have[c])
      {
        mean[c] = mean_cell_stress(b, pf.mean_gradient, plastic, c, state.u.data());
        have[c] = 1;
      }
      return mean[c];
    };
    const FacetStrength strength[2] = {facet_strength(spec, ply->material, CrackKind::matrix),
                                       facet_strength(spec, ply->material, CrackKind::fibre)};
    for (const Facet &f : pf.facets)
    {
      if (scope && !scope->mine(ply->index, f.cell_a))
        continue;
      if (!is_candidate(f.cell_a) && !is_candidate(f.cell_b))
        continue;
      const auto &sa = mean_stress(f.cell_a), &sb = mean_stress(f.cell_b);
      std::array<double, 6> s;
      for (unsigned int i = 0; i < 6; ++i)
        s[i] = 0.5 * (sa[i] + sb[i]);
      const Vec3 t = traction_of(s, f.normal);
      const double crit =
          facet_index(strength[static_cast<unsigned int>(f.kind)], t.data(), f.normal.data());
      // A stress held at the strength by plasticity sits there to the return mapping's
      // tolerance.
      if (crit >= 1 - 1e-9)
        result.push_back({ply->index, f.cell_a, f.face_a, f.kind, f.area});
      else
        largest = std::max(largest, crit);
    }
  }
  if (scope)
    scope->join(result, largest);
  schedule_next_check(state, std::sqrt(largest), spec.check_interval);
  std::sort(result.begin(), result.end(), [](const CrackedFacet &x, const CrackedFacet &y)
            { return std::tie(x.ply, x.cell, x.face) < std::tie(y.ply, y.cell, y.face); });
  return result;
}

namespace
{
/// The crack set of @p topology for (ply, kind, corners), appended if new.
CrackSet &
crack_set_of(Topology &topology, const unsigned int ply, const CrackKind kind,
             const unsigned int corners)
{
  for (CrackSet &s : topology.cracks)
    if (s.ply == ply && s.kind == kind && s.corners == corners)
      return s;
  topology.cracks.push_back({ply, kind, corners, {}});
  return topology.cracks.back();
}

/**
 * Starts the points of the crack faces of @p ply that have just come apart at the
 * traction of their facet: a point whose twins a rebuild has made (a new facet, or one
 * of an earlier crack front whose vertex has now been doubled) and that has not started
 * yet (offset zero). Its traction t = sigma n comes from the mean stress of the facet's
 * two cells; the offset o of the local gap g = R^T d - o is -t / K component by
 * component in the point's frame, so that at zero jump the law gives t; a traction
 * beyond the onset surface (the check came late) is scaled back onto it. A point whose
 * corner is still shared stays at rest (offset zero: no force, no energy). Returns the
 * energy of the springs started.
 */
double
start_crack_points(const Model &model, State &state, const unsigned int ply, CrackRecord &record)
{
  const Ply &p = *model.plies[ply];
  const std::vector<double> gradients = mean_gradients(p.block);
  const PlasticState *plastic = state.plastic_of(ply);
  double energy = 0;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    if (!mi.is_crack() || mi.paired.below != ply)
      continue;
    const CrackSet &set = model.topology.cracks[mi.crack_set];
    const FacetStrength strength = facet_strength(model.scene.fracture, p.material, set.kind);
    const Vec3 fibre = {{std::cos(p.angle), std::sin(p.angle), 0}};
    InterfaceState &is = state.interfaces[k];
    InterfacePoints &ip = is.pairing;
    const CohesiveParameters &c = mi.cohesive;
    const unsigned int corners = mi.paired.corners_per_face, nm = ip.master_per_point;
    for (unsigned int f = 0; f < set.faces.size(); ++f)
    {
      const FacePair &fp = set.faces[f];
      std::array<double, 6> sigma;
      const auto sa = mean_cell_stress(p.block, gradients, plastic, fp.cell_a, state.u.data());
      const auto sb = mean_cell_stress(p.block, gradients, plastic, fp.cell_b, state.u.data());
      for (unsigned int i = 0; i < 6; ++i)
        sigma[i] = 0.5 * (sa[i] + sb[i]);
      const FaceGeometry face = face_geometry(p.mesh, fp.cell_a, fp.face_a);
      const Vec3 normal = material_plane_normal(face.normal, fibre, set.kind);
      const Vec3 t = traction_of(sigma, normal);
      const double index = facet_index(strength, t.data(), normal.data());
      const double scale = index > 1 ? 1 / std::sqrt(index) : 1.0;
      bool started = false;
      for (unsigned int q = f * corners; q < (f + 1) * corners; ++q)
      {
        const double *o = &ip.offset[3 * q];
        unsigned int twin = ~0u;
        for (unsigned int b = 0; b < nm; ++b)
          if (ip.master_values[q * nm + b] == 1)
            twin = ip.master_nodes[q * nm + b];
        if (twin == ip.slave_nodes[q] || o[0] != 0 || o[1] != 0 || o[2] != 0)
          continue; // still joined, or started before
        const InterfacePointState st = interface_point_state(ip, c, is.points[q], q, state.u.data());
        const double *axes[3] = {st.normal, st.tangent1, st.tangent2};
        const double K[3] = {c.stiffness_normal, c.stiffness_shear, c.stiffness_shear};
        CohesiveState &cs = is.points[q];
        cs = CohesiveState();
        double stored = 0;
        for (unsigned int i = 0; i < 3; ++i)
        {
          double ti = scale * (t[0] * axes[i][0] + t[1] * axes[i][1] + t[2] * axes[i][2]);
          // With kinematic contact the impulses carry a pressure from the first step: the
          // springs start with the tension alone.
          if (i == 0 && mi.kinematic_contact)
            ti = std::max(ti, 0.0);
          const double g = ti / K[i];
          ip.offset[3 * q + i] = st.gap[i] - g; // st.gap: the jump's own (round-off) gap
          cs.last_gap[i] = g;
          stored += 0.5 * ti * g;
        }
        cs.last_shear_traction[0] = -ip.offset[3 * q + 1] * K[1];
        cs.last_shear_traction[1] = -ip.offset[3 * q + 2] * K[2];
        energy += ip.weight[q] * stored;
        started = true;
      }
      if (!started)
        continue;
      record.overshoot = std::max(record.overshoot, 1 / scale - 1);
      if (record.first_time < 0)
      {
        const double tn = scale * (t[0] * normal[0] + t[1] * normal[1] + t[2] * normal[2]);
        const double tt2 = scale * scale * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) - tn * tn;
        record.first_time = state.time;
        record.first_traction = {{tn, std::sqrt(std::max(0.0, tt2))}};
        record.first_position = face.centre;
      }
    }
  }
  return energy;
}
} // namespace

std::unique_ptr<Model>
CrackInsertion::insert(const Model &model_in, State &state, const std::vector<CrackedFacet> &all,
                       const std::function<double(const Model &)> &time_step)
{
  std::unique_ptr<Model> current;
  const Model *model = &model_in;
  // The state is moved ply by ply and taken over only when every ply has been rebuilt
  // and the new step is known: a failure leaves the caller's model and state as they were.
  State working = state;
  for (unsigned int ply = 0; ply < model_in.plies.size(); ++ply)
  {
    std::set<std::pair<unsigned int, unsigned int>> cracked, fresh;
    for (const CrackSet &set : model->topology.cracks)
      if (set.ply == ply)
        for (const FacePair &fp : set.faces)
        {
          cracked.insert({fp.cell_a, fp.face_a});
          cracked.insert({fp.cell_b, fp.face_b});
        }
    double fresh_area = 0;
    for (const CrackedFacet &f : all)
      if (f.ply == ply && !cracked.count({f.cell, f.face}) && fresh.insert({f.cell, f.face}).second)
        fresh_area += f.area;
    if (fresh.empty())
      continue;
    // Every cracked facet of the ply is cut again, so that a vertex between an earlier
    // crack front and a new facet is doubled now; the new facets are appended.
    std::vector<std::pair<unsigned int, unsigned int>> faces(fresh.begin(), fresh.end());
    for (const CrackSet &set : model->topology.cracks)
      if (set.ply == ply)
        for (const FacePair &fp : set.faces)
          faces.push_back({fp.cell_a, fp.face_a});
    const SeparatedMesh sep = separate_faces(model->plies[ply]->mesh, faces);
    Topology t = model->topology;
    t.meshes[ply] = sep.mesh;
    std::map<std::pair<unsigned int, unsigned int>, CrackKind> kind;
    for (const CrackedFacet &f : all)
      if (f.ply == ply)
        kind[{f.cell, f.face}] = f.kind;
    unsigned long appended = 0;
    for (const FacePair &fp : sep.faces)
      if (fresh.count({fp.cell_a, fp.face_a}))
      {
        crack_set_of(t, ply, kind.at({fp.cell_a, fp.face_a}),
                     corners_of_face(sep.mesh.vertices_per_cell, fp.face_a))
            .faces.push_back(fp);
        ++appended;
      }
    auto after = std::make_unique<Model>(model->scene, t, *model, ply);
    PlyChange change;
    change.ply = ply;
    change.mesh = sep.mesh;
    State moved = transfer_state(*model, working, *after, change, working.dt);
    CrackRecord &record = moved.cracks.at(ply);
    const double e = start_crack_points(*after, moved, ply, record);
    record.insertion += e;
    record.facets += appended;
    record.area += fresh_area;
    moved.energies.crack_insertion += e;
    // The springs hold it from now on (the next step computes it again).
    moved.energies.interface += e;
    ++moved.n_rebuilds;
    working = std::move(moved);
    current = std::move(after);
    model = current.get();
  }
  if (!current)
    return current;
  working.dt = time_step(*current);
  // The load runs ahead of a new crack: check again at the next step.
  working.crack_check.last_root = working.crack_check.last_rate = -1;
  working.crack_check.next_step = working.n_steps + 1;
  state = std::move(working);
  // Only the cracked plies' facets change (cells keep their numbers elsewhere).
  facets_of = current.get();
  for (unsigned int ply = 0; ply < current->plies.size(); ++ply)
    if (std::any_of(all.begin(), all.end(), [ply](const CrackedFacet &f) { return f.ply == ply; }))
      facets[ply] = ply_facets(*current, *current->plies[ply]);
  return current;
}

namespace
{
unsigned int
root(std::vector<unsigned int> &parent, unsigned int i)
{
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}
} // namespace

unsigned long
count_debonded(const Model &model, const State &state)
{
  unsigned long n = 0;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding)
      for (const CohesiveState &p : state.interfaces[k].points)
        n += p.debonded;
  return n;
}

Fragments
count_fragments(const Model &model, const State &state)
{
  std::vector<unsigned int> parent(model.n_nodes);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto unite = [&](unsigned int a, unsigned int b) { parent[root(parent, a)] = root(parent, b); };
  for (const auto &ply : model.plies)
  {
    const ElementBlock &b = ply->block;
    for (unsigned int c = 0; c < b.n_cells; ++c)
      for (unsigned int a = 1; a < b.nodes_per_cell; ++a)
        unite(b.cell_nodes[std::size_t(c) * b.nodes_per_cell],
              b.cell_nodes[std::size_t(c) * b.nodes_per_cell + a]);
  }
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    const InterfacePoints &ip = mi.debonding ? state.interfaces[k].pairing : mi.paired.points;
    for (unsigned int p = 0; p < ip.n_points; ++p)
    {
      if (mi.debonding && state.interfaces[k].points[p].debonded)
        continue;
      const unsigned int s = ip.slave_nodes[std::size_t(p) * ip.slave_per_point];
      for (unsigned int j = 0; j < ip.master_per_point; ++j)
        if (ip.master_values[std::size_t(p) * ip.master_per_point + j] != 0)
          unite(s, ip.master_nodes[std::size_t(p) * ip.master_per_point + j]);
    }
  }
  std::map<unsigned int, double> mass_of;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
    mass_of[root(parent, n)] += model.mass[n];
  Fragments f;
  f.count = mass_of.size();
  for (const auto &[r, m] : mass_of)
  {
    f.largest_mass = std::max(f.largest_mass, m);
    f.total_mass += m;
  }
  return f;
}
} // namespace plydem
