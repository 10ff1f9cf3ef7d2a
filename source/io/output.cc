#include <plydem/io/atomic_file.h>
#include <plydem/io/impact_measures.h>
#include <plydem/io/impactor_vtu.h>
#include <plydem/io/output.h>
#include <plydem/scene/input_error.h>
#include <plydem/scene/laminate_bending.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/partition.h>
#include <plydem/solver/released_contact.h>
#include <plydem/solver/ties.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <tuple>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace plydem
{
namespace
{
/// The kinetic energy that mass scaling's added mass carries, 1/2 sum dm |v|^2 (v at
/// the half step): what the scaling changes in the motion.
double
added_mass_kinetic(const Model &model, const State &s, const OutputShare &share = OutputShare())
{
  const std::vector<double> &dm = model.mass_scaling.added_mass;
  double e = 0;
  for (std::size_t n = 0; n < dm.size(); ++n)
    if (dm[n] > 0 && share.owns_node(static_cast<unsigned int>(n)))
    {
      const double *v = &s.v[3 * n];
      e += 0.5 * dm[n] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
  return e;
}
} // namespace

std::array<double, 3>
interface_totals(const Model &model, const State &s, const unsigned int k, const OutputShare &share)
{
  std::array<double, 3> t{{0, 0, 0}};
  const auto &w = model.interfaces[k].paired.points.weight;
  const auto &state = s.interfaces[k].points;
  for (std::size_t p = 0; p < state.size(); ++p)
  {
    if (!share.owns_point(k, static_cast<unsigned int>(p)))
      continue;
    t[0] += state[p].debonded ? w[p] : 0.0;
    t[1] += w[p] * state[p].dissipated;
    t[2] += w[p] * state[p].friction_work;
  }
  return t;
}

double
largest_damaged_cell(const Model &model, const State &state, const unsigned int k)
{
  const ModelInterface &mi = model.interfaces[k];
  if (k >= state.interfaces.size())
    return 0;
  const InterfacePoints &ip = mi.paired.points;
  // The face through each point: its slave face where the interface keeps one (the finer
  // side), else its master face (corners first, a quadrilateral's in deal.II's order).
  // Its size: sqrt(A) (sqrt(2 A) for a triangle, as interface_cell_sizes), or the
  // shorter side of its in-plane extent where that is less (a strip's face spans the
  // strip's width, along which no front runs).
  const bool slave = ip.slave_face_per_point > 0;
  const unsigned int n = slave ? ip.slave_face_per_point : ip.master_per_point;
  const bool triangle = n == 3 || n == 6;
  const auto &nodes = slave ? ip.slave_face_nodes : ip.master_nodes;
  const auto &points = state.interfaces[k].points;
  double largest = 0;
  for (std::size_t p = 0; p < points.size() && p < ip.n_points; ++p)
  {
    if (!(points[p].dissipated > 0))
      continue;
    const auto X = [&](const unsigned int c, const unsigned int d)
    { return model.X[3 * std::size_t(nodes[p * n + c]) + d]; };
    double lo[2] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()},
           hi[2] = {-lo[0], -lo[1]};
    for (unsigned int c = 0; c < n; ++c)
      for (unsigned int d = 0; d < 2; ++d)
      {
        lo[d] = std::min(lo[d], X(c, d));
        hi[d] = std::max(hi[d], X(c, d));
      }
    // Half the cross product of the diagonals (of two sides for a triangle).
    const unsigned int a0 = 0, a1 = triangle ? 1 : 3, b0 = triangle ? 0 : 1, b1 = 2;
    const double area = 0.5 * std::abs((X(a1, 0) - X(a0, 0)) * (X(b1, 1) - X(b0, 1)) -
                                       (X(a1, 1) - X(a0, 1)) * (X(b1, 0) - X(b0, 0)));
    const double h = std::sqrt(triangle ? 2 * area : area);
    largest = std::max(largest, std::min({h, hi[0] - lo[0], hi[1] - lo[1]}));
  }
  return largest;
}

bool
has_delamination(const Model &model)
{
  return std::any_of(model.interfaces.begin(), model.interfaces.end(),
                     [](const ModelInterface &mi) { return mi.debonding && !mi.is_crack(); });
}

namespace
{
/// Per ply: the area-weighted sum of its crack faces' normal opening, their largest
/// interpenetration and their area, over the points @p share owns that have a partner
/// face; and those that have none.
void
crack_opening_sums(const Model &model,
                   const State &s,
                   const OutputShare &share,
                   std::vector<CrackOpening> &result,
                   std::vector<double> &area)
{
  result.assign(model.plies.size(), CrackOpening());
  area.assign(model.plies.size(), 0.0);
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    if (!mi.is_crack())
      continue;
    const InterfacePoints &ip = s.interfaces[k].pairing;
    CrackOpening &c = result[mi.paired.below];
    for (unsigned int p = 0; p < ip.n_points; ++p)
    {
      if (!share.owns_point(k, p))
        continue;
      const CohesiveState &cs = s.interfaces[k].points[p];
      if (cs.debonded && cs.past_edge)
      {
        // No partner face: its gap to the face it left says nothing about contact.
        ++c.without_partner;
        c.area_without_partner += ip.weight[p];
        continue;
      }
      const InterfacePointState st = interface_point_state(ip, mi.cohesive, cs, p, s.u.data());
      // The faces' own normal opening: the law's gap plus the offset it started with.
      const double opening = st.gap[0] + ip.offset[3 * p];
      c.closure = std::max(c.closure, -opening);
      c.mean += ip.weight[p] * opening;
      area[mi.paired.below] += ip.weight[p];
    }
  }
}
} // namespace

std::vector<CrackOpening>
crack_opening_per_ply(const Model &model, const State &s)
{
  std::vector<CrackOpening> result;
  std::vector<double> area;
  crack_opening_sums(model, s, OutputShare(), result, area);
  for (unsigned int p = 0; p < result.size(); ++p)
    if (area[p] > 0)
      result[p].mean /= area[p];
  return result;
}

std::vector<double>
crack_release_per_ply(const Model &model, const State &s, const OutputShare &share)
{
  std::vector<double> release(model.plies.size(), 0.0);
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].is_crack())
      release[model.interfaces[k].paired.below] += interface_totals(model, s, k, share)[1];
  return release;
}

RowTotals
row_totals(const Model &model, const State &s, const OutputShare &share)
{
  RowTotals t;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      const auto i = interface_totals(model, s, k, share);
      t.sums.insert(t.sums.end(), i.begin(), i.end());
    }
  if (model.scene.fracture.any())
  {
    const std::vector<double> release = crack_release_per_ply(model, s, share);
    std::vector<CrackOpening> opening;
    std::vector<double> area;
    crack_opening_sums(model, s, share, opening, area);
    for (unsigned int p = 0; p < model.plies.size(); ++p)
    {
      t.sums.insert(t.sums.end(), {release[p], opening[p].mean, area[p]});
      t.largest.push_back(opening[p].closure);
    }
  }
  if (model.mass_scaling.step > 0)
    t.sums.push_back(added_mass_kinetic(model, s, share));
  // The displacement at the energies' time: u^n = u^{n+1} - dt v^{n+1/2}.
  const double back = s.n_steps > 0 ? s.dt_previous : 0.0;
  for (const auto &p : model.probes)
    for (unsigned int d = 0; d < 3; ++d)
      t.sums.push_back(share.owns_node(p.node) ? s.u[3 * p.node + d] - back * s.v[3 * p.node + d]
                                               : 0.0);
  return t;
}

bool
OutputShare::whole() const
{
  return !ownership || ownership->n_ranks <= 1;
}

bool
OutputShare::owns_cell(const unsigned int ply, const unsigned int cell) const
{
  return whole() || ownership->cell_rank[ply][cell] == rank;
}

bool
OutputShare::owns_node(const unsigned int node) const
{
  return whole() || ownership->node_rank[node] == rank;
}

bool
OutputShare::owns_point(const unsigned int k, const unsigned int p) const
{
  return whole() || ownership->point_rank[k][p] == rank;
}

unsigned int
OutputShare::face_rank(const Model &model, const unsigned int k, const std::size_t face) const
{
  return whole() ? 0 : plydem::face_rank(model, *ownership, k, face);
}

namespace
{
/// The file of one piece of a frame: STEM.vtu for the whole model, STEM.RANK.vtu (four
/// digits, as deal.II's parallel output names them) for one rank's share.
std::string
piece_file(const std::string &stem, const OutputShare &share, const unsigned int rank)
{
  if (share.whole())
    return stem + ".vtu";
  std::ostringstream s;
  s << stem << '.' << std::setw(4) << std::setfill('0') << rank << ".vtu";
  return s.str();
}

/// The stem of a ply's pieces in frame @p tag.
std::string
ply_stem(const Ply &ply, const std::string &tag)
{
  return (ply.continuum() ? std::string("continuum") : "ply" + std::to_string(ply.index + 1)) +
         "_" + tag;
}

/// The interfaces (@p cracks: the crack faces inside plies) a frame's interface file
/// shows.
std::vector<unsigned int>
interfaces_shown(const Model &model, const bool cracks)
{
  std::vector<unsigned int> selected;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].is_crack() == cracks)
      selected.push_back(k);
  return selected;
}

/// Faces of interface @p k.
std::size_t
n_faces_of(const Model &model, const unsigned int k)
{
  const auto &pi = model.interfaces[k].paired;
  return pi.corners_per_face > 0 ? pi.face_corners.size() / pi.corners_per_face : 0;
}
} // namespace

OutputWriter::OutputWriter(const std::string &dir, const bool clean) : directory(dir)
{
  ensure_writable_directory(directory);
  if (!clean)
    return;
  // Temporary files of a run of plydem that was killed while writing (NAME.tmpPID, NAME
  // one of the files it writes, PID a process that no longer runs).
  std::error_code ec;
  for (const auto &entry : std::filesystem::directory_iterator(directory, ec))
  {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp");
    if (at == std::string::npos || at + 4 >= name.size() ||
        name.find_first_not_of("0123456789", at + 4) != std::string::npos)
      continue;
    const std::string base = name.substr(0, at);
    const bool ours = base.rfind("ply", 0) == 0 || base.rfind("interfaces", 0) == 0 ||
                      base.rfind("continuum", 0) == 0 || base.rfind("cracks", 0) == 0 ||
                      base.rfind("impactor", 0) == 0 || base == "summary.json" ||
                      base == "checkpoint.h5";
    const long pid = std::stol(name.substr(at + 4, 9));
    if (ours && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      std::filesystem::remove(entry.path(), ec);
  }
}

std::string
OutputWriter::frame_tag(const State &state, const std::string &tag)
{
  if (!tag.empty())
    return tag;
  std::ostringstream s;
  s << std::setw(5) << std::setfill('0') << state.output.frames;
  return s.str();
}

void
OutputWriter::write_frame(const Model &model, State &state, const std::string &tag_in)
{
  const std::string tag = frame_tag(state, tag_in);
  const OutputShare whole;
  write_pieces(model, state, tag, whole);
  write_records(model, state, tag, whole);
  if (tag_in.empty())
    ++state.output.frames;
}

void
OutputWriter::write_pieces(const Model &model,
                           const State &state,
                           const std::string &tag,
                           const OutputShare &share) const
{
  write_plies(model, state, tag, share);
  if (!interfaces_shown(model, false).empty())
    write_interfaces(model, state, "interfaces_" + tag, false, share);
  // The crack faces of plies that may crack, from the first frame on (empty until the
  // first crack), so that a ParaView state opens cracks.pvd at any time.
  if (model.scene.fracture.any())
    write_interfaces(model, state, "cracks_" + tag, true, share);
}

namespace
{
/// The names of a ply piece's fields in the order DataOut writes them (the nodal
/// vectors, then the cell fields: OutputWriter::write_plies adds them so), and the
/// vectors among them.
/// The names of a piece's fields and the vectors among them (first and last
/// component, name, interpretation), as the PVTU record lists them.
using FieldNames = std::pair<
    std::vector<std::string>,
    std::vector<std::tuple<unsigned int,
                           unsigned int,
                           std::string,
                           dealii::DataComponentInterpretation::DataComponentInterpretation>>>;

FieldNames
ply_field_names(bool plastic);

/// Plasticity fields go into every ply as soon as one ply has plasticity: the pieces of
/// a PVTU record must carry the same fields.
bool
any_plastic(const Model &model)
{
  return std::any_of(model.plies.begin(), model.plies.end(),
                     [](const auto &p) { return p->hoffman != nullptr; });
}

/// The same for the faces of the ply interfaces, or (@p cracks) of the cracks.
FieldNames
interface_field_names(bool cracks);

/// Rewrites @p file as the PVD record of @p list.
void
write_pvd(const std::string &file, const std::vector<std::pair<double, std::string>> &list)
{
  AtomicFile pvd(file);
  pvd.write([&](std::ostream &o) { dealii::DataOutBase::write_pvd_record(o, list); });
  pvd.commit();
}

/// Enters @p f at @p time in @p list. A frame written again (a restart repeats the
/// frame its checkpoint was taken before, perhaps on another rank count: a .vtu where
/// there was a .pvtu) replaces its record rather than doubling it.
void
record(std::vector<std::pair<double, std::string>> &list, const double time, const std::string &f)
{
  const auto stem = [](const std::string &name) { return name.substr(0, name.rfind('.')); };
  list.erase(std::remove_if(list.begin(), list.end(),
                            [&](const auto &r) { return stem(r.second) == stem(f); }),
             list.end());
  list.emplace_back(time, f);
}
} // namespace

void
OutputWriter::write_records(const Model &model,
                            State &state,
                            const std::string &tag,
                            const OutputShare &share) const
{
  using namespace dealii;
  auto &records = state.output;
  std::vector<std::string> pieces;
  const unsigned int n_ranks = share.whole() ? 1 : share.ownership->n_ranks;
  for (const auto &ply : model.plies)
  {
    // The ranks that own cells of the ply (one that owns none writes no piece).
    std::vector<char> has(n_ranks, n_ranks == 1 && ply->block.n_cells > 0);
    for (unsigned int c = 0; n_ranks > 1 && c < ply->block.n_cells; ++c)
      has[share.ownership->cell_rank[ply->index][c]] = 1;
    for (unsigned int r = 0; r < n_ranks; ++r)
      if (has[r])
        pieces.push_back(piece_file(ply_stem(*ply, tag), share, r));
  }
  const auto [names, vectors] = ply_field_names(any_plastic(model));
  DataOutBase::VtkFlags flags;
  flags.compression_level = DataOutBase::VtkFlags::best_speed;
  {
    AtomicFile pvtu(directory + "/plies_" + tag + ".pvtu");
    pvtu.write([&](std::ostream &o)
               { DataOutBase::write_pvtu_record(o, pieces, names, vectors, flags); });
    pvtu.commit();
  }
  record(records.ply_records, state.time, "plies_" + tag + ".pvtu");
  write_pvd(directory + "/plies.pvd", records.ply_records);
  for (const bool cracks : {false, true})
  {
    const std::vector<unsigned int> shown = interfaces_shown(model, cracks);
    if (cracks ? !model.scene.fracture.any() : shown.empty())
      continue;
    const std::string stem = (cracks ? "cracks_" : "interfaces_") + tag;
    auto &list = cracks ? records.crack_records : records.interface_records;
    if (n_ranks == 1)
      record(list, state.time, stem + ".vtu");
    else
    {
      std::vector<char> has(n_ranks, 0);
      for (const unsigned int k : shown)
        for (std::size_t f = 0; f < n_faces_of(model, k); ++f)
          has[share.face_rank(model, k, f)] = 1;
      std::vector<std::string> face_pieces;
      for (unsigned int r = 0; r < n_ranks; ++r)
        if (has[r] || r == 0) // rank 0 writes a piece even when empty: no crack yet
          face_pieces.push_back(piece_file(stem, share, r));
      AtomicFile pvtu(directory + "/" + stem + ".pvtu");
      const auto fields = interface_field_names(cracks);
      pvtu.write(
          [&](std::ostream &o)
          { DataOutBase::write_pvtu_record(o, face_pieces, fields.first, fields.second, flags); });
      pvtu.commit();
      record(list, state.time, stem + ".pvtu");
    }
    write_pvd(directory + (cracks ? "/cracks.pvd" : "/interfaces.pvd"), list);
  }
  // The impactor, frame by frame beside the plies (its records are the plies' times).
  if (model.impactor)
  {
    const std::string name = "impactor_" + tag + ".vtu";
    write_impactor_vtu(directory + "/" + name, model.impactor->spec,
                       model.impactor->tip_z0 + state.impactor.displacement, state.impactor.force);
    std::vector<std::pair<double, std::string>> list;
    for (const auto &r : records.ply_records)
      list.emplace_back(r.first, "impactor_" + r.second.substr(6, r.second.size() - 11) + ".vtu");
    write_pvd(directory + "/impactor.pvd", list);
  }
}

namespace
{
/// The cell fields of one ply's VTU piece (DataOut keeps references: they live until the
/// piece is written).
struct CellFields
{
  std::vector<dealii::Vector<double>> strain, stress, plastic;
  dealii::Vector<double> ply_id, hoffman, kappa;
};

const char *const voigt_names[6] = {"11", "22", "33", "23", "13", "12"};

/// Cell averages of strain and stress, rotated to the ply frame, and the ply number.
void
fill_mechanics(const Ply &ply, const State &state, const OutputShare &share, CellFields &f)
{
  const auto &b = ply.block;
  f.strain.assign(6, dealii::Vector<double>(b.n_cells));
  f.stress.assign(6, dealii::Vector<double>(b.n_cells));
  f.ply_id.reinit(b.n_cells);
  for (unsigned int c = 0; c < b.n_cells; ++c)
  {
    if (!share.owns_cell(ply.index, c))
      continue;
    std::array<double, 6> e, s;
    cell_average_strain_stress(b, state.plastic_of(ply.index), c, state.u.data(), e, s);
    e = to_ply_frame(e, ply.angle);
    s = to_ply_frame(s, ply.angle);
    for (unsigned int k = 0; k < 6; ++k)
    {
      f.strain[k][c] = e[k];
      f.stress[k][c] = s[k];
    }
    // A continuum cell shows the (first) ply of its layer.
    f.ply_id[c] = ply.continuum() ? ply.layer_plies[b.cell_layer[c]].front() + 1 : ply.index + 1;
  }
}

/// The largest Hoffman index of the cell's points, the mean equivalent plastic strain
/// and plastic strain (ply frame); zero for an elastic ply.
void
fill_plasticity(const Ply &ply, const State &state, const OutputShare &share, CellFields &f)
{
  const auto &b = ply.block;
  f.plastic.assign(6, dealii::Vector<double>(b.n_cells));
  f.hoffman.reinit(b.n_cells);
  f.kappa.reinit(b.n_cells);
  const PlasticState *ps = state.plastic_of(ply.index);
  if (!ps)
    return;
  for (unsigned int c = 0; c < b.n_cells; ++c)
  {
    if (!share.owns_cell(ply.index, c))
      continue;
    double volume = 0;
    const double *W = &b.jxw[static_cast<std::size_t>(b.cell_geometry[c]) * b.n_qp];
    for (unsigned int q = 0; q < b.n_qp; ++q)
    {
      const std::size_t k = static_cast<std::size_t>(c) * b.n_qp + q;
      std::array<double, 6> e, s;
      point_strain_stress(b, ps, c, q, state.u.data(), e, s);
      double sp[6], ep[6];
      rotate_stress_z(s.data(), ply.angle, sp);
      rotate_strain_z(&ps->plastic_strain[6 * k], ply.angle, ep);
      const double scale = 1 + ply.hoffman->hardening * ps->kappa[k];
      f.hoffman[c] = std::max(f.hoffman[c], hoffman_index(*ply.hoffman, sp, scale));
      f.kappa[c] += ps->kappa[k] * W[q];
      for (unsigned int i = 0; i < 6; ++i)
        f.plastic[i][c] += (i < 3 ? ep[i] : 0.5 * ep[i]) * W[q];
      volume += W[q];
    }
    f.kappa[c] /= volume;
    for (unsigned int i = 0; i < 6; ++i)
      f.plastic[i][c] /= volume;
  }
}
} // namespace

namespace
{
FieldNames
ply_field_names(const bool plastic)
{
  std::vector<std::string> names = {"displacement", "displacement", "displacement",
                                    "velocity",     "velocity",     "velocity"};
  for (unsigned int k = 0; k < 6; ++k)
  {
    names.push_back(std::string("strain_") + voigt_names[k]);
    names.push_back(std::string("stress_") + voigt_names[k]);
  }
  names.push_back("ply");
  if (plastic)
  {
    names.push_back("hoffman_index");
    names.push_back("equivalent_plastic_strain");
    for (unsigned int k = 0; k < 6; ++k)
      names.push_back(std::string("plastic_strain_") + voigt_names[k]);
  }
  const auto vector = dealii::DataComponentInterpretation::component_is_part_of_vector;
  return {names, {{0, 2, "displacement", vector}, {3, 5, "velocity", vector}}};
}
} // namespace

void
OutputWriter::write_plies(const Model &model,
                          const State &state,
                          const std::string &tag,
                          const OutputShare &share) const
{
  using namespace dealii;
  const bool plastic = any_plastic(model);
  for (const auto &ply : model.plies)
  {
    const auto &cells = ply->block;
    unsigned int mine = 0;
    for (unsigned int c = 0; c < cells.n_cells; ++c)
      mine += share.owns_cell(ply->index, c);
    if (mine == 0)
      continue;
    const unsigned int n = 3 * ply->n_nodes;
    const std::size_t o = 3 * static_cast<std::size_t>(ply->node_offset);
    Vector<double> disp(n), vel(n);
    for (unsigned int i = 0; i < n; ++i)
    {
      disp[i] = state.u[o + i];
      vel[i] = state.v[o + i];
    }
    CellFields f;
    fill_mechanics(*ply, state, share, f);
    DataOut<3> out;
    out.attach_dof_handler(ply->dof_handler());
    if (!share.whole())
      out.set_cell_selection(
          [&](const typename Triangulation<3>::cell_iterator &cell)
          { return cell->is_active() && share.owns_cell(ply->index, cell->active_cell_index()); });
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector3(
        3, DataComponentInterpretation::component_is_part_of_vector);
    out.add_data_vector(disp, std::vector<std::string>(3, "displacement"),
                        DataOut<3>::type_dof_data, vector3);
    out.add_data_vector(vel, std::vector<std::string>(3, "velocity"), DataOut<3>::type_dof_data,
                        vector3);
    for (unsigned int k = 0; k < 6; ++k)
    {
      out.add_data_vector(f.strain[k], std::string("strain_") + voigt_names[k],
                          DataOut<3>::type_cell_data);
      out.add_data_vector(f.stress[k], std::string("stress_") + voigt_names[k],
                          DataOut<3>::type_cell_data);
    }
    out.add_data_vector(f.ply_id, "ply", DataOut<3>::type_cell_data);
    if (plastic)
    {
      fill_plasticity(*ply, state, share, f);
      out.add_data_vector(f.hoffman, "hoffman_index", DataOut<3>::type_cell_data);
      out.add_data_vector(f.kappa, "equivalent_plastic_strain", DataOut<3>::type_cell_data);
      for (unsigned int k = 0; k < 6; ++k)
        out.add_data_vector(f.plastic[k], std::string("plastic_strain_") + voigt_names[k],
                            DataOut<3>::type_cell_data);
    }
    out.build_patches(ply->mapping(), ply->degree);
    Assert(out.get_dataset_names() == ply_field_names(plastic).first,
           ExcMessage("the PVTU record's fields differ from the pieces'"));
    // zlib's fastest level: a frame is written while the run waits (doc/performance.md).
    DataOutBase::VtkFlags flags;
    flags.compression_level = DataOutBase::VtkFlags::best_speed;
    out.set_flags(flags);
    AtomicFile file(directory + "/" + piece_file(ply_stem(*ply, tag), share, share.rank));
    file.write([&](std::ostream &o) { out.write_vtu(o); });
    file.commit();
  }
}

namespace
{
/// Per interface face: the averages of its points' gap and traction (local frame),
/// damage, damage driver, debonded fraction and mode mixity, and the interface number.
struct FaceFields
{
  std::vector<double> gap, traction, damage, driver, debonded, mixity, id, count;
};

/// A face a piece shows: interface k, its face f.
struct ShownFace
{
  unsigned int k;
  std::size_t f;
};

/// The same per point of interface @p k (gap and traction in @p states), for the points
/// @p needed marks.
void
point_fields(const Model &model,
             const State &state,
             const unsigned int k,
             const std::vector<char> &needed,
             std::vector<InterfacePointState> &states,
             std::vector<std::array<double, 4>> &values)
{
  const auto &mi = model.interfaces[k];
  const unsigned int n = mi.paired.points.n_points;
  states.resize(n);
  values.assign(n, {{0, 0, 0, 0}});
  const InterfacePoints &ip = interface_points(model, state, k);
  for (unsigned int p = 0; p < n; ++p)
  {
    if (!needed[p])
      continue;
    if (!mi.debonding)
    {
      states[p] = interface_point_state(ip, mi.law, p, state.u.data());
      continue;
    }
    const CohesiveState &cs = state.interfaces[k].points[p];
    states[p] = interface_point_state(ip, mi.cohesive, cs, p, state.u.data());
    const double gn = std::max(0.0, states[p].gap[0]);
    const double gt2 = states[p].gap[1] * states[p].gap[1] + states[p].gap[2] * states[p].gap[2];
    const double en = mi.cohesive.stiffness_normal * gn * gn,
                 et = mi.cohesive.stiffness_shear * gt2;
    values[p] = {{damage_of(mi.cohesive, cs), cs.damage_driver, double(cs.debonded),
                  en + et > 0 ? et / (en + et) : 0.0}};
  }
}

/// The number a face shows for its interface: the ply interface below + 1 (0: a tie of
/// FE/DE regions); for crack faces 2 (ply + 1) + kind.
double
face_id(const Model &model, const unsigned int k)
{
  const ModelInterface &mi = model.interfaces[k];
  if (mi.is_crack())
    return 2 * (mi.paired.below + 1) +
           static_cast<double>(model.topology.cracks[mi.crack_set].kind);
  return mi.transition ? 0.0 : mi.paired.below + 1;
}

FaceFields
face_fields(const Model &model, const State &state, const std::vector<ShownFace> &faces)
{
  const std::size_t n_faces = faces.size();
  FaceFields f;
  for (auto *v : {&f.damage, &f.driver, &f.debonded, &f.mixity, &f.id, &f.count})
    v->assign(n_faces, 0.0);
  f.gap.assign(3 * n_faces, 0.0);
  f.traction.assign(3 * n_faces, 0.0);
  std::vector<InterfacePointState> states;
  std::vector<std::array<double, 4>> values;
  for (std::size_t first = 0; first < n_faces;)
  {
    // The faces of one interface follow one another.
    const unsigned int k = faces[first].k;
    std::size_t last = first;
    while (last < n_faces && faces[last].k == k)
      ++last;
    const auto &pi = model.interfaces[k].paired;
    std::vector<char> needed(pi.points.n_points, 0);
    for (std::size_t face = first; face < last; ++face)
      for (unsigned int kk = pi.face_offsets[faces[face].f];
           kk < pi.face_offsets[faces[face].f + 1]; ++kk)
        needed[pi.face_points[kk]] = 1;
    point_fields(model, state, k, needed, states, values);
    // Crack faces: the faces' own opening, without the offset that starts the law at the
    // facet's traction (fracture/crack_insertion.h).
    if (model.interfaces[k].is_crack())
    {
      const InterfacePoints &ip = interface_points(model, state, k);
      for (unsigned int p = 0; p < states.size(); ++p)
        for (unsigned int d = 0; needed[p] && d < 3; ++d)
          states[p].gap[d] += ip.offset[3 * p + d];
    }
    for (std::size_t face = first; face < last; ++face)
    {
      const std::size_t lf = faces[face].f;
      for (unsigned int kk = pi.face_offsets[lf]; kk < pi.face_offsets[lf + 1]; ++kk)
      {
        const unsigned int p = pi.face_points[kk];
        for (unsigned int d = 0; d < 3; ++d)
        {
          f.gap[3 * face + d] += states[p].gap[d];
          f.traction[3 * face + d] += states[p].traction[d];
        }
        f.damage[face] += values[p][0];
        f.driver[face] += values[p][1];
        f.debonded[face] += values[p][2];
        f.mixity[face] += values[p][3];
        f.count[face] += 1;
      }
      f.id[face] = face_id(model, k);
    }
    first = last;
  }
  for (std::size_t face = 0; face < n_faces; ++face)
    if (f.count[face] > 0)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        f.gap[3 * face + d] /= f.count[face];
        f.traction[3 * face + d] /= f.count[face];
      }
      for (auto *v : {&f.damage, &f.driver, &f.debonded, &f.mixity})
        (*v)[face] /= f.count[face];
    }
  return f;
}

/// One patch per face at its current corners (deal.II's order: lexicographic for a
/// quadrilateral, so the third and fourth corners of the face's round trip swap).
std::vector<dealii::DataOutBase::Patch<2, 3>>
face_patches(const Model &model,
             const State &state,
             const std::vector<ShownFace> &faces,
             const unsigned int n_components)
{
  std::vector<dealii::DataOutBase::Patch<2, 3>> patches;
  patches.reserve(faces.size());
  for (const ShownFace &face : faces)
  {
    const auto &pi = model.interfaces[face.k].paired;
    const unsigned int nc = pi.corners_per_face;
    dealii::DataOutBase::Patch<2, 3> patch;
    patch.reference_cell =
        nc == 4 ? dealii::ReferenceCells::Quadrilateral : dealii::ReferenceCells::Triangle;
    const unsigned int order[4] = {0, 1, 3, 2};
    for (unsigned int c = 0; c < nc; ++c)
    {
      const unsigned int node = pi.face_corners[face.f * nc + (nc == 4 ? order[c] : c)];
      for (unsigned int d = 0; d < 3; ++d)
        patch.vertices[c][d] = model.X[3 * node + d] + state.u[3 * node + d];
    }
    patch.data.reinit(n_components, nc);
    patch.patch_index = static_cast<unsigned int>(patches.size());
    patches.push_back(std::move(patch));
  }
  return patches;
}

/// The fields of an interface piece: gap (crack faces: opening) and traction in the
/// local frame (normal, tangential 1, 2); damage (0 intact, 1 debonded); the law's
/// damage driver, largest so far (kappa_max of Mi-Crisfield, eq. 12; d_max of
/// Benzeggagh-Kenane); the fraction of the face's points debonded; the mode mixity
/// G_II / (G_I + G_II) of the current gap, E_T g_T^2 / (E_N <g_N>^2 + E_T g_T^2); the
/// interface number, or for crack faces the ply and kind (0 matrix, 1 fibre).
FieldNames
interface_field_names(const bool cracks)
{
  const std::string gap = cracks ? "opening" : "gap";
  std::vector<std::string> names = {gap,        gap,      gap,     "traction", "traction",
                                    "traction", "damage", "kappa", "debonded", "mode_mixity"};
  if (cracks)
  {
    names.push_back("ply");
    names.push_back("crack_kind");
  }
  else
    names.push_back("interface");
  const auto vector = dealii::DataComponentInterpretation::component_is_part_of_vector;
  return {names, {{0, 2, gap, vector}, {3, 5, "traction", vector}}};
}
} // namespace

void
OutputWriter::write_interfaces(const Model &model,
                               const State &state,
                               const std::string &stem,
                               const bool cracks,
                               const OutputShare &share) const
{
  // The slave faces through deal.II's VTU writer (binary, zlib-compressed like the
  // plies'): one patch per face at its current corners, each field averaged over the
  // face's interface points and constant on it. On several ranks, the faces this rank
  // writes (rank 0 writes its piece even when it holds none).
  std::vector<ShownFace> faces;
  for (const unsigned int k : interfaces_shown(model, cracks))
    for (std::size_t f = 0; f < n_faces_of(model, k); ++f)
      if (share.face_rank(model, k, f) == share.rank)
        faces.push_back({k, f});
  if (faces.empty() && share.rank != 0)
    return;
  const FaceFields f = face_fields(model, state, faces);
  const std::size_t n_faces = faces.size();
  std::vector<double> ply(n_faces), kind(n_faces);
  for (std::size_t face = 0; face < n_faces; ++face)
  {
    ply[face] = std::floor(f.id[face] / 2);
    kind[face] = f.id[face] - 2 * ply[face];
  }
  // The fields in interface_field_names()'s order: (data, components).
  std::vector<std::pair<const std::vector<double> *, unsigned int>> fields = {
      {&f.gap, 3},    {&f.traction, 3}, {&f.damage, 1},
      {&f.driver, 1}, {&f.debonded, 1}, {&f.mixity, 1}};
  if (cracks)
  {
    fields.emplace_back(&ply, 1);
    fields.emplace_back(&kind, 1);
  }
  else
    fields.emplace_back(&f.id, 1);
  const FieldNames names = interface_field_names(cracks);
  std::vector<dealii::DataOutBase::Patch<2, 3>> patches =
      face_patches(model, state, faces, static_cast<unsigned int>(names.first.size()));
  for (std::size_t face = 0; face < patches.size(); ++face)
  {
    unsigned int row = 0;
    for (const auto &[data, comps] : fields)
      for (unsigned int d = 0; d < comps; ++d, ++row)
      {
        const float value = static_cast<float>((*data)[comps * face + d]);
        for (unsigned int v = 0; v < patches[face].data.n_cols(); ++v)
          patches[face].data(row, v) = value;
      }
  }
  dealii::DataOutBase::VtkFlags flags;
  flags.compression_level = dealii::DataOutBase::VtkFlags::best_speed;
  AtomicFile file(directory + "/" + piece_file(stem, share, share.rank));
  file.write([&](std::ostream &o)
             { dealii::DataOutBase::write_vtu(patches, names.first, names.second, flags, o); });
  file.commit();
}

namespace
{
constexpr std::uint64_t fnv1a_basis = 1469598103934665603ull;

std::uint64_t
fnv1a(const char *data, const std::size_t n, std::uint64_t h)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}
} // namespace

void
check_history_continues(const std::string &file, const OutputSchedule &o)
{
  // The digest of the first history_bytes bytes, read in pieces (a long run's file is
  // large), and the last of them.
  std::ifstream in(file, std::ios::binary);
  std::vector<char> buffer(1 << 20);
  std::uint64_t got = 0, digest = fnv1a_basis;
  char last = '\n';
  while (in && got < o.history_bytes)
  {
    const std::uint64_t want = std::min<std::uint64_t>(buffer.size(), o.history_bytes - got);
    in.read(buffer.data(), static_cast<std::streamsize>(want));
    const std::size_t n = static_cast<std::size_t>(in.gcount());
    digest = fnv1a(buffer.data(), n, digest);
    got += n;
    last = n > 0 ? buffer[n - 1] : last;
  }
  const std::string head = "bad input in " + file + ": ";
  const std::string allowed = "; allowed: the history.csv the checkpoint's run wrote (put it back, "
                              "or start the run anew)";
  if (got < o.history_bytes)
    throw InputError(head +
                     (got == 0 && !std::filesystem::exists(file)
                          ? std::string("it is missing")
                          : "it has " + std::to_string(got) + " bytes") +
                     ", fewer than the " + std::to_string(o.history_bytes) +
                     " of the rows the checkpoint covers" + allowed);
  // An older checkpoint has no digest: the cut must at least fall after a whole row.
  if (o.history_digest != 0 ? digest != o.history_digest : last != '\n')
    throw InputError(head + "its first " + std::to_string(o.history_bytes) +
                     " bytes, the rows the checkpoint covers, have changed since the checkpoint "
                     "was written (a restart would cut it mid-row or join rows of another run)" +
                     allowed);
}

HistoryWriter::HistoryWriter(const Model &model,
                             const std::string &f,
                             State &state,
                             const bool resume)
    : file(f)
{
  fd = ::open(file.c_str(), O_WRONLY | O_CREAT | (resume ? 0 : O_TRUNC), 0644);
  if (fd < 0)
    throw OutputError("cannot write '" + file + "' (" + std::strerror(errno) + ")");
  if (resume)
  {
    // Rows written after the checkpoint are dropped: the run writes them again (the
    // rows before were checked by check_history_continues()).
    if (::ftruncate(fd, static_cast<off_t>(state.output.history_bytes)) != 0 ||
        ::lseek(fd, 0, SEEK_END) < 0)
      throw OutputError("cannot continue '" + file + "' (" + std::strerror(errno) + ")");
    return;
  }
  state.output.history_bytes = 0;
  state.output.history_digest = fnv1a_basis;
  std::ostringstream out;
  out << "time,kinetic,strain,interface,damping,plastic_dissipation,fracture_energy,friction_work,"
         "external_work,reaction_work,"
         "balance,balance_fraction,applied_x,applied_y,applied_z,reaction_x,reaction_y,reaction_z";
  for (unsigned int k = 0; k < model.scene.boundary_conditions.size(); ++k)
    out << ",bc" << k + 1 << "_reaction_x,bc" << k + 1 << "_reaction_y,bc" << k + 1
        << "_reaction_z";
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      const unsigned int n = model.interfaces[k].paired.below + 1;
      out << ",interface" << n << "_debonded_area,interface" << n << "_fracture_energy,interface"
          << n << "_friction_work";
    }
  if (model.scene.fracture.any())
  {
    out << ",crack_release,crack_insertion";
    for (unsigned int p = 0; p < model.plies.size(); ++p)
      if (model.scene.fracture.on(p))
        out << ",ply" << p + 1 << "_cracked_facets,ply" << p + 1 << "_crack_area,ply" << p + 1
            << "_crack_release,ply" << p + 1 << "_crack_insertion,ply" << p + 1
            << "_crack_opening,ply" << p + 1 << "_crack_closure";
    out << ",rebuilds,cells,nodes,fragments,largest_fragment_mass,fragment_mass";
  }
  if (model.scene.mesh.reduced_integration)
    out << ",hourglass";
  if (has_ties(model))
    out << ",tie_release";
  if (has_kinematic_contact(model))
    out << ",released_contact";
  if (model.mass_scaling.step > 0)
    out << ",added_mass_kinetic";
  if (has_delamination(model))
    out << ",projected_delamination_area";
  if (model.impactor)
    out << ",impactor_kinetic,contact_energy,impactor_force,impactor_displacement,"
           "impactor_velocity,contact_nodes,indentation";
  for (const auto &p : model.probes)
    out << "," << p.name << "_ux," << p.name << "_uy," << p.name << "_uz";
  out << '\n';
  write_text(out.str(), state);
}

HistoryWriter::~HistoryWriter()
{
  if (fd >= 0)
    ::close(fd);
}

void
HistoryWriter::write_text(const std::string &text, State &state)
{
  std::size_t done = 0;
  while (done < text.size())
  {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
    {
      // A full disk takes part of a row: the file is cut back to its whole rows.
      const int error = n < 0 ? errno : ENOSPC;
      const bool cut = ::ftruncate(fd, static_cast<off_t>(state.output.history_bytes)) == 0;
      throw OutputError("writing '" + file + "' failed (" + std::strerror(error) + ")" +
                        (cut ? "; it ends with its last whole row"
                             : "; it could not be cut back to its last whole row"));
    }
    done += n;
  }
  state.output.history_bytes += text.size();
  state.output.history_digest = fnv1a(text.data(), text.size(), state.output.history_digest);
}

void
HistoryWriter::write_row(const Model &model, State &s, const RowTotals &totals)
{
  std::ostringstream out;
  out << std::setprecision(10);
  const auto &e = s.energies;
  out << s.energy_time << ',' << e.kinetic << ',' << e.strain << ',' << e.interface << ','
      << e.damping << ',' << e.plastic << ',' << e.fracture << ',' << e.friction << ','
      << e.external_work << ',' << e.reaction_work << ',' << e.balance() << ','
      << e.balance_fraction();
  for (const double f : s.applied_force)
    out << ',' << f;
  for (const double f : s.reaction_force)
    out << ',' << f;
  for (unsigned int k = 0; k < model.scene.boundary_conditions.size(); ++k)
    for (unsigned int d = 0; d < 3; ++d)
      out << ',' << (k < s.condition_reaction.size() ? s.condition_reaction[k][d] : 0.0);
  // The sums in row_totals()'s order.
  auto sum = totals.sums.begin();
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      out << ',' << sum[0] << ',' << sum[1] << ',' << sum[2];
      sum += 3;
    }
  if (model.scene.fracture.any())
  {
    out << ',' << e.crack_fracture << ',' << e.crack_insertion;
    for (unsigned int p = 0; p < model.plies.size(); ++p, sum += 3)
      if (model.scene.fracture.on(p))
        out << ',' << s.cracks[p].facets << ',' << s.cracks[p].area << ',' << sum[0] << ','
            << s.cracks[p].insertion << ',' << (sum[2] > 0 ? sum[1] / sum[2] : 0.0) << ','
            << totals.largest[p];
    out << ',' << s.n_rebuilds << ',' << model.n_cells() << ',' << model.n_nodes << ','
        << s.fragments.count << ',' << s.fragments.largest_mass << ',' << s.fragments.total_mass;
  }
  const double back = s.n_steps > 0 ? s.dt_previous : 0.0;
  if (model.scene.mesh.reduced_integration)
    out << ',' << e.hourglass;
  if (has_ties(model))
    out << ',' << e.tie_release;
  if (has_kinematic_contact(model))
    out << ',' << e.released_contact;
  if (model.mass_scaling.step > 0)
    out << ',' << *sum++;
  if (has_delamination(model))
    out << ',' << delamination.area(model, s);
  if (model.impactor)
  {
    // z and v at t^n: v^n = v^{n+1/2} - dt/2 a^n.
    const ImpactorState &im = s.impactor;
    const double a = im.force / model.impactor->spec.mass;
    out << ',' << e.impactor_kinetic << ',' << e.contact << ',' << im.force << ','
        << im.displacement - back * im.velocity << ',' << im.velocity - 0.5 * back * a << ','
        << im.contact_nodes << ',' << indentation(model, s);
  }
  for (; sum != totals.sums.end(); ++sum)
    out << ',' << *sum;
  out << '\n';
  write_text(out.str(), s);
}

namespace
{
/// The impact as a drop-weight test reports it: peak force, contact time, travel,
/// rebound and the energy the laminate kept.
template <typename Num>
void
write_impactor_summary(std::ostream &out, const Model &model, const State &s, const Num &num)
{
  const ImpactorState &im = s.impactor;
  const ImpactorSpec &spec = model.impactor->spec;
  const double v0 = spec.velocity, e0 = 0.5 * spec.mass * v0 * v0;
  const double e_now = 0.5 * spec.mass * im.velocity * im.velocity;
  // Separated: the last contact lies before the end and the striker moves up.
  const bool separated = im.last_contact >= 0 && im.last_contact < s.energy_time && im.velocity > 0;
  out << "  \"impactor\": {\"impact_velocity\": " << num(v0) << ", \"impact_energy\": " << num(e0)
      << ", \"peak_force\": " << num(im.peak_force)
      << ", \"peak_force_time\": " << num(im.peak_time)
      << ", \"first_contact\": " << num(im.first_contact)
      << ", \"last_contact\": " << num(im.last_contact) << ", \"contact_duration\": "
      << num(im.first_contact >= 0 ? im.last_contact - im.first_contact : 0.0)
      << ", \"separated\": " << (separated ? "true" : "false")
      << ", \"largest_travel\": " << num(-im.lowest) << ", \"velocity\": " << num(im.velocity)
      << ", \"absorbed_energy\": " << num(e0 - e_now)
      << ", \"largest_indentation\": " << num(im.largest_indentation)
      << ", \"indentation\": " << num(indentation(model, s));
  // Davies & Zhang's threshold for the weakest debonding interface in mode II
  // (doc/theory.md §8g), for the whole plate.
  double G_IIc = 0;
  for (const InterfaceSpec &is : model.scene.interfaces)
    if (is.debonding() && (G_IIc == 0 || is.G_IIc < G_IIc))
      G_IIc = is.G_IIc;
  if (G_IIc > 0)
    out << ", \"delamination_threshold\": "
        << num(delamination_threshold(bending_stiffness(model.scene), G_IIc));
  out << "},\n";
}
} // namespace

void
write_summary(const std::string &path,
              const Model &model,
              const State &s,
              const unsigned int threads,
              const RunFacts &facts)
{
  AtomicFile file(path);
  std::ostream &out = file.stream();
  out << std::setprecision(10);
  const auto &e = s.energies;
  const double cells = model.n_cells();
  auto quote = [](const std::string &t)
  {
    std::string q = "\"";
    for (const char c : t)
    {
      if (c == '"' || c == '\\')
        q += '\\';
      if (c == '\n')
      {
        q += "\\n";
        continue;
      }
      q += c;
    }
    return q + "\"";
  };
  // JSON has no NaN or Inf: a non-finite number is written as null.
  auto num = [](const double x)
  {
    std::ostringstream o;
    o << std::setprecision(10);
    if (std::isfinite(x))
      o << x;
    else
      o << "null";
    return o.str();
  };
  out << "{\n"
      << "  \"status\": " << quote(facts.status) << ",\n"
      << "  \"message\": " << quote(facts.message) << ",\n"
      << "  \"scene\": " << quote(model.scene.file) << ",\n"
      << "  \"steps\": " << s.n_steps << ",\n"
      << "  \"end_time\": " << num(s.time) << ",\n"
      << "  \"time_step\": " << num(s.dt_previous > 0 ? s.dt_previous : s.dt) << ",\n"
      << "  \"stable_time_step\": " << num(model.stable_step.combined) << ",\n"
      << "  \"time_step_limited_by\": " << quote(model.stable_step.limited_by) << ",\n"
      << "  \"plies\": " << model.scene.plies.size() << ",\n"
      << (model.continuum()
              ? "  \"continuum_cells\": " + std::to_string(model.continuum()->block.n_cells) + ",\n"
              : std::string())
      << "  \"cells\": " << model.n_cells() << ",\n"
      << "  \"nodes\": " << model.n_nodes << ",\n"
      << "  \"interface_points\": " << model.n_interface_points() << ",\n"
      << "  \"threads\": " << threads << ",\n"
      << "  \"ranks\": " << facts.ranks << ",\n"
      << "  \"wall_seconds\": " << num(facts.wall_seconds) << ",\n"
      << "  \"element_steps_per_second\": "
      << num(facts.wall_seconds > 0 ? cells * s.n_steps / facts.wall_seconds : 0.0) << ",\n"
      << "  \"energies\": {\"kinetic\": " << num(e.kinetic) << ", \"strain\": " << num(e.strain)
      << ", \"interface\": " << num(e.interface) << ", \"damping\": " << num(e.damping)
      << ", \"plastic_dissipation\": " << num(e.plastic)
      << ", \"fracture_energy\": " << num(e.fracture) << ", \"friction_work\": " << num(e.friction)
      << ", \"external_work\": " << num(e.external_work)
      << ", \"reaction_work\": " << num(e.reaction_work)
      << ", \"initial_kinetic\": " << num(e.initial_kinetic)
      << ", \"crack_release\": " << num(e.crack_fracture)
      << ", \"crack_insertion\": " << num(e.crack_insertion)
      << ", \"tie_release\": " << num(e.tie_release)
      << ", \"released_contact\": " << num(e.released_contact)
      << ", \"impactor_kinetic\": " << num(e.impactor_kinetic)
      << ", \"contact\": " << num(e.contact) << "},\n"
      << "  \"interface_points_repaired\": " << s.n_repaired << ",\n"
      << "  \"interface_points_released_collapsed\": " << s.n_collapsed << ",\n"
      << "  \"interfaces\": [";
  bool first = true;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      const auto t = interface_totals(model, s, k);
      out << (first ? "" : ", ") << "{\"interface\": " << model.interfaces[k].paired.below + 1
          << ", \"debonded_area\": " << num(t[0]) << ", \"fracture_energy\": " << num(t[1])
          << ", \"friction_work\": " << num(t[2])
          << ", \"largest_damaged_cell\": " << num(largest_damaged_cell(model, s, k)) << "}";
      first = false;
    }
  out << "],\n";
  if (model.mass_scaling.step > 0)
  {
    const MassScaling &ms = model.mass_scaling;
    out << "  \"mass_scaling\": {\"step\": " << num(ms.step)
        << ", \"model_mass\": " << num(ms.model_mass) << ", \"added_mass\": " << num(ms.added)
        << ", \"fraction\": " << num(ms.added / ms.model_mass) << ", \"cells\": " << ms.cells
        << ", \"nodes\": " << ms.nodes << ", \"added_per_ply\": [";
    for (std::size_t p = 0; p < ms.added_per_ply.size(); ++p)
      out << (p ? ", " : "") << num(ms.added_per_ply[p]);
    out << "], \"added_mass_kinetic\": " << num(added_mass_kinetic(model, s)) << "},\n";
  }
  if (model.scene.mesh.reduced_integration)
    out << "  \"hourglass\": {\"energy\": " << num(e.hourglass)
        << ", \"fraction_of_strain\": " << num(e.strain > 0 ? e.hourglass / e.strain : 0.0)
        << ", \"max_fraction_of_strain\": " << num(e.max_hourglass_ratio) << "},\n";
  if (has_delamination(model) || model.scene.fracture.any())
    out << "  \"damage_dynamics\": {\"max_kinetic_ratio_while_damage_grew\": "
        << num(e.max_kinetic_ratio_damage) << ", \"limit\": " << num(quasi_static_kinetic_ratio)
        << ", \"quasi_static\": "
        << (e.max_kinetic_ratio_damage <= quasi_static_kinetic_ratio ? "true" : "false") << "},\n";
  if (has_delamination(model))
    out << "  \"projected_delamination_area\": " << num(projected_delamination_area(model, s))
        << ",\n";
  if (model.scene.fracture.any())
  {
    // Per ply that may crack: facets, area, the law's release and the springs' energy
    // at insertion (the body has given release - insertion once the cracks are open).
    const std::vector<double> release = crack_release_per_ply(model, s);
    const std::vector<CrackOpening> opening = crack_opening_per_ply(model, s);
    out << "  \"cracks\": [";
    bool first_ply = true;
    for (unsigned int p = 0; p < model.plies.size(); ++p)
      if (model.scene.fracture.on(p))
      {
        const CrackRecord &c = s.cracks[p];
        out << (first_ply ? "" : ", ") << "{\"ply\": " << p + 1
            << ", \"cracked_facets\": " << c.facets << ", \"crack_area\": " << num(c.area)
            << ", \"crack_release\": " << num(release[p])
            << ", \"crack_insertion\": " << num(c.insertion)
            << ", \"largest_overshoot\": " << num(c.overshoot)
            << ", \"largest_closure\": " << num(opening[p].closure)
            << ", \"faces_without_partner\": {\"points\": " << opening[p].without_partner
            << ", \"area\": " << num(opening[p].area_without_partner) << "}"
            << ", \"first_crack\": {\"time\": " << num(c.first_time)
            << ", \"normal_traction\": " << num(c.first_traction[0])
            << ", \"shear_traction\": " << num(c.first_traction[1]) << ", \"position\": ["
            << num(c.first_position[0]) << ", " << num(c.first_position[1]) << ", "
            << num(c.first_position[2]) << "]}}";
        first_ply = false;
      }
    out << "],\n"
        << "  \"rebuilds\": " << s.n_rebuilds << ",\n"
        << "  \"fragments\": " << s.fragments.count << ",\n"
        << "  \"largest_fragment_mass\": " << num(s.fragments.largest_mass) << ",\n"
        << "  \"mass\": " << num(s.fragments.total_mass) << ",\n";
  }
  if (model.impactor)
    write_impactor_summary(out, model, s, num);
  out << "  \"balance_error\": " << num(e.balance_fraction()) << ",\n"
      << "  \"max_balance_error\": " << num(facts.max_balance_fraction) << ",\n"
      << "  \"balance_warning\": " << (facts.balance_warning ? "true" : "false");
  if (!facts.balance_growth.empty())
    out << ",\n  \"balance_growth\": {\"exponential\": "
        << (facts.balance_growth_exponential ? "true" : "false")
        << ", \"report\": " << quote(facts.balance_growth) << "}";
  out << "\n"
      << "}\n";
  file.commit();
}
} // namespace plydem
