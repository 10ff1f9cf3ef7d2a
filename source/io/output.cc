#include <plydem/io/atomic_file.h>
#include <plydem/io/impact_measures.h>
#include <plydem/io/impactor_vtu.h>
#include <plydem/io/output.h>
#include <plydem/solver/explicit_solver.h>

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <cerrno>
#include <cstring>
#include <csignal>
#include <fcntl.h>
#include <unistd.h>

namespace plydem
{
namespace
{
/// The kinetic energy that mass scaling's added mass carries, 1/2 sum dm |v|^2 (v at
/// the half step): what the scaling changes in the motion.
double
added_mass_kinetic(const Model &model, const State &s)
{
  const std::vector<double> &dm = model.mass_scaling.added_mass;
  double e = 0;
  for (std::size_t n = 0; n < dm.size(); ++n)
    if (dm[n] > 0)
    {
      const double *v = &s.v[3 * n];
      e += 0.5 * dm[n] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
  return e;
}
} // namespace

std::array<double, 3>
interface_totals(const Model &model, const State &s, const unsigned int k)
{
  std::array<double, 3> t{{0, 0, 0}};
  const auto &w = model.interfaces[k].paired.points.weight;
  const auto &state = s.interfaces[k].points;
  for (std::size_t p = 0; p < state.size(); ++p)
  {
    t[0] += state[p].debonded ? w[p] : 0.0;
    t[1] += w[p] * state[p].dissipated;
    t[2] += w[p] * state[p].friction_work;
  }
  return t;
}

bool
has_delamination(const Model &model)
{
  return std::any_of(model.interfaces.begin(), model.interfaces.end(),
                     [](const ModelInterface &mi) { return mi.debonding && !mi.is_crack(); });
}

std::vector<CrackOpening>
crack_opening_per_ply(const Model &model, const State &s)
{
  std::vector<CrackOpening> result(model.plies.size());
  std::vector<double> area(model.plies.size(), 0.0);
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const ModelInterface &mi = model.interfaces[k];
    if (!mi.is_crack())
      continue;
    const InterfacePoints &ip = s.interfaces[k].pairing;
    CrackOpening &c = result[mi.paired.below];
    for (unsigned int p = 0; p < ip.n_points; ++p)
    {
      const InterfacePointState st =
          interface_point_state(ip, mi.cohesive, s.interfaces[k].points[p], p, s.u.data());
      // The faces' own normal opening: the law's gap plus the offset it started with.
      const double opening = st.gap[0] + ip.offset[3 * p];
      c.closure = std::max(c.closure, -opening);
      c.mean += ip.weight[p] * opening;
      area[mi.paired.below] += ip.weight[p];
    }
  }
  for (unsigned int p = 0; p < result.size(); ++p)
    if (area[p] > 0)
      result[p].mean /= area[p];
  return result;
}

std::vector<double>
crack_release_per_ply(const Model &model, const State &s)
{
  std::vector<double> release(model.plies.size(), 0.0);
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].is_crack())
      release[model.interfaces[k].paired.below] += interface_totals(model, s, k)[1];
  return release;
}

OutputWriter::OutputWriter(const std::string &dir) : directory(dir)
{
  ensure_writable_directory(directory);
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
                      base.rfind("continuum", 0) == 0 ||
                      base.rfind("cracks", 0) == 0 || base.rfind("impactor", 0) == 0 ||
                      base == "summary.json" || base == "checkpoint.h5";
    const long pid = std::stol(name.substr(at + 4, 9));
    if (ours && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      std::filesystem::remove(entry.path(), ec);
  }
}

void
OutputWriter::write_frame(const Model &model, State &state, const std::string &tag_in)
{
  std::string tag = tag_in;
  if (tag.empty())
  {
    std::ostringstream s;
    s << std::setw(5) << std::setfill('0') << state.output.frames;
    tag = s.str();
  }
  write_plies(model, state, tag);
  auto &records = state.output;
  // A frame written again (a restart repeats the frame its checkpoint was taken
  // before) replaces its record rather than doubling it.
  const auto record = [&](std::vector<std::pair<double, std::string>> &list, const std::string &f)
  {
    list.erase(std::remove_if(list.begin(), list.end(), [&](const auto &r) { return r.second == f; }),
               list.end());
    list.emplace_back(state.time, f);
  };
  record(records.ply_records, "plies_" + tag + ".pvtu");
  {
    AtomicFile pvd(directory + "/plies.pvd");
    dealii::DataOutBase::write_pvd_record(pvd.stream(), records.ply_records);
    pvd.commit();
  }
  const auto cracks = std::count_if(model.interfaces.begin(), model.interfaces.end(),
                                    [](const ModelInterface &mi) { return mi.is_crack(); });
  if (model.interfaces.size() > static_cast<std::size_t>(cracks))
  {
    const std::string name = "interfaces_" + tag + ".vtu";
    write_interfaces(model, state, name, false);
    record(records.interface_records, name);
    AtomicFile pvd(directory + "/interfaces.pvd");
    dealii::DataOutBase::write_pvd_record(pvd.stream(), records.interface_records);
    pvd.commit();
  }
  // The crack faces of plies that may crack, from the first frame on (empty until the
  // first crack), so that a ParaView state opens cracks.pvd at any time.
  if (model.scene.fracture.any())
  {
    const std::string name = "cracks_" + tag + ".vtu";
    write_interfaces(model, state, name, true);
    record(records.crack_records, name);
    AtomicFile pvd(directory + "/cracks.pvd");
    dealii::DataOutBase::write_pvd_record(pvd.stream(), records.crack_records);
    pvd.commit();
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
    AtomicFile pvd(directory + "/impactor.pvd");
    dealii::DataOutBase::write_pvd_record(pvd.stream(), list);
    pvd.commit();
  }
  if (tag_in.empty())
    ++records.frames;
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
fill_mechanics(const Ply &ply, const State &state, CellFields &f)
{
  const auto &b = ply.block;
  f.strain.assign(6, dealii::Vector<double>(b.n_cells));
  f.stress.assign(6, dealii::Vector<double>(b.n_cells));
  f.ply_id.reinit(b.n_cells);
  for (unsigned int c = 0; c < b.n_cells; ++c)
  {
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
fill_plasticity(const Ply &ply, const State &state, CellFields &f)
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

void
OutputWriter::write_plies(const Model &model, const State &state, const std::string &tag) const
{
  using namespace dealii;
  // Plasticity fields go into every ply as soon as one ply has plasticity: the pieces of
  // a PVTU record must carry the same fields.
  bool any_plastic = false;
  for (const auto &p : model.plies)
    any_plastic = any_plastic || p->hoffman;
  std::vector<std::string> pieces;
  for (const auto &ply : model.plies)
  {
    const unsigned int n = 3 * ply->n_nodes;
    const std::size_t o = 3 * static_cast<std::size_t>(ply->node_offset);
    Vector<double> disp(n), vel(n);
    for (unsigned int i = 0; i < n; ++i)
    {
      disp[i] = state.u[o + i];
      vel[i] = state.v[o + i];
    }
    CellFields f;
    fill_mechanics(*ply, state, f);
    DataOut<3> out;
    out.attach_dof_handler(ply->dof_handler());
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
    if (any_plastic)
    {
      fill_plasticity(*ply, state, f);
      out.add_data_vector(f.hoffman, "hoffman_index", DataOut<3>::type_cell_data);
      out.add_data_vector(f.kappa, "equivalent_plastic_strain", DataOut<3>::type_cell_data);
      for (unsigned int k = 0; k < 6; ++k)
        out.add_data_vector(f.plastic[k], std::string("plastic_strain_") + voigt_names[k],
                            DataOut<3>::type_cell_data);
    }
    out.build_patches(ply->mapping(), ply->degree);
    // zlib's fastest level: a frame is written while the run waits (doc/performance.md).
    DataOutBase::VtkFlags flags;
    flags.compression_level = DataOutBase::VtkFlags::best_speed;
    out.set_flags(flags);
    const std::string piece =
        (ply->continuum() ? std::string("continuum") : "ply" + std::to_string(ply->index + 1)) +
        "_" + tag + ".vtu";
    AtomicFile file(directory + "/" + piece);
    out.write_vtu(file.stream());
    file.commit();
    pieces.push_back(piece);
    if (&ply == &model.plies.back())
    {
      AtomicFile pvtu(directory + "/plies_" + tag + ".pvtu");
      out.write_pvtu_record(pvtu.stream(), pieces);
      pvtu.commit();
    }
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

/// The same per point of interface @p k (gap and traction in @p states).
void
point_fields(const Model &model, const State &state, const unsigned int k,
             std::vector<InterfacePointState> &states, std::vector<std::array<double, 4>> &values)
{
  const auto &mi = model.interfaces[k];
  const unsigned int n = mi.paired.points.n_points;
  states.resize(n);
  values.assign(n, {{0, 0, 0, 0}});
  const InterfacePoints &ip = interface_points(model, state, k);
  for (unsigned int p = 0; p < n; ++p)
  {
    if (!mi.debonding)
    {
      states[p] = interface_point_state(ip, mi.law, p, state.u.data());
      continue;
    }
    const CohesiveState &cs = state.interfaces[k].points[p];
    states[p] = interface_point_state(ip, mi.cohesive, cs, p, state.u.data());
    const double gn = std::max(0.0, states[p].gap[0]);
    const double gt2 = states[p].gap[1] * states[p].gap[1] + states[p].gap[2] * states[p].gap[2];
    const double en = mi.cohesive.stiffness_normal * gn * gn, et = mi.cohesive.stiffness_shear * gt2;
    values[p] = {{damage_of(mi.cohesive, cs), cs.damage_driver, double(cs.debonded),
                  en + et > 0 ? et / (en + et) : 0.0}};
  }
}

FaceFields
face_fields(const Model &model, const State &state, const std::size_t n_faces,
            const std::vector<unsigned int> &selected)
{
  FaceFields f;
  for (auto *v : {&f.damage, &f.driver, &f.debonded, &f.mixity, &f.id, &f.count})
    v->assign(n_faces, 0.0);
  f.gap.assign(3 * n_faces, 0.0);
  f.traction.assign(3 * n_faces, 0.0);
  std::size_t base = 0;
  std::vector<InterfacePointState> states;
  std::vector<std::array<double, 4>> values;
  for (const unsigned int k : selected)
  {
    const auto &pi = model.interfaces[k].paired;
    point_fields(model, state, k, states, values);
    // Crack faces: the faces' own opening, without the offset that starts the law at the
    // facet's traction (fracture/crack_insertion.h).
    if (model.interfaces[k].is_crack())
    {
      const InterfacePoints &ip = interface_points(model, state, k);
      for (unsigned int p = 0; p < states.size(); ++p)
        for (unsigned int d = 0; d < 3; ++d)
          states[p].gap[d] += ip.offset[3 * p + d];
    }
    const std::size_t nf = pi.face_corners.size() / pi.corners_per_face;
    for (std::size_t lf = 0; lf < nf; ++lf)
    {
      const std::size_t face = base + lf;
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
      f.id[face] = model.interfaces[k].is_crack()
                       ? 2 * (pi.below + 1) +
                             static_cast<double>(model.topology.cracks[model.interfaces[k].crack_set].kind)
                   : model.interfaces[k].transition ? 0.0 // the ties of FE/DE regions
                                                    : pi.below + 1;
    }
    base += nf;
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
face_patches(const Model &model, const State &state, const std::vector<unsigned int> &selected,
             const unsigned int n_components)
{
  std::vector<dealii::DataOutBase::Patch<2, 3>> patches;
  for (const unsigned int k : selected)
  {
    const auto &pi = model.interfaces[k].paired;
    const unsigned int nc = pi.corners_per_face;
    for (std::size_t f = 0; nc > 0 && f < pi.face_corners.size() / nc; ++f)
    {
      dealii::DataOutBase::Patch<2, 3> patch;
      patch.reference_cell = nc == 4 ? dealii::ReferenceCells::Quadrilateral
                                     : dealii::ReferenceCells::Triangle;
      const unsigned int order[4] = {0, 1, 3, 2};
      for (unsigned int c = 0; c < nc; ++c)
      {
        const unsigned int node = pi.face_corners[f * nc + (nc == 4 ? order[c] : c)];
        for (unsigned int d = 0; d < 3; ++d)
          patch.vertices[c][d] = model.X[3 * node + d] + state.u[3 * node + d];
      }
      patch.data.reinit(n_components, nc);
      patch.patch_index = static_cast<unsigned int>(patches.size());
      patches.push_back(std::move(patch));
    }
  }
  return patches;
}
} // namespace

void
OutputWriter::write_interfaces(const Model &model, const State &state, const std::string &name,
                               const bool cracks) const
{
  std::vector<unsigned int> selected;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].is_crack() == cracks)
      selected.push_back(k);
  // The slave faces through deal.II's VTU writer (binary, zlib-compressed like the
  // plies'): one patch per face at its current corners, each field averaged over the
  // face's interface points and constant on it.
  std::size_t n_faces = 0;
  for (const unsigned int k : selected)
  {
    const auto &pi = model.interfaces[k].paired;
    n_faces += pi.corners_per_face > 0 ? pi.face_corners.size() / pi.corners_per_face : 0;
  }
  const FaceFields f = face_fields(model, state, n_faces, selected);
  // Gap and traction in the local frame (normal, tangential 1, 2); damage (0 intact,
  // 1 debonded); the law's damage driver, largest so far (kappa_max of Mi-Crisfield,
  // eq. 12; d_max of Benzeggagh-Kenane); the fraction of the face's points debonded; the
  // mode mixity G_II / (G_I + G_II) of the current gap, E_T g_T^2 / (E_N <g_N>^2 +
  // E_T g_T^2); the interface number.
  // Crack faces: the opening of the faces instead of the law's gap, and the ply and kind
  // (0 matrix, 1 fibre) for the interface number.
  std::vector<std::string> names;
  std::vector<const std::vector<double> *> fields;
  std::vector<unsigned int> component;
  const auto add = [&](const std::string &name, const std::vector<double> &data,
                       const unsigned int comps)
  {
    for (unsigned int d = 0; d < comps; ++d)
    {
      names.push_back(name);
      fields.push_back(&data);
      component.push_back(comps * 100 + d);
    }
  };
  std::vector<double> ply(n_faces), kind(n_faces);
  for (std::size_t face = 0; face < n_faces; ++face)
  {
    ply[face] = std::floor(f.id[face] / 2);
    kind[face] = f.id[face] - 2 * ply[face];
  }
  add(cracks ? "opening" : "gap", f.gap, 3);
  add("traction", f.traction, 3);
  add("damage", f.damage, 1);
  add("kappa", f.driver, 1);
  add("debonded", f.debonded, 1);
  add("mode_mixity", f.mixity, 1);
  if (cracks)
  {
    add("ply", ply, 1);
    add("crack_kind", kind, 1);
  }
  else
    add("interface", f.id, 1);
  std::vector<dealii::DataOutBase::Patch<2, 3>> patches =
      face_patches(model, state, selected, static_cast<unsigned int>(names.size()));
  for (std::size_t face = 0; face < patches.size(); ++face)
    for (unsigned int c = 0; c < names.size(); ++c)
    {
      const unsigned int comps = component[c] / 100, d = component[c] % 100;
      const float value = static_cast<float>((*fields[c])[comps * face + d]);
      for (unsigned int v = 0; v < patches[face].data.n_cols(); ++v)
        patches[face].data(c, v) = value;
    }
  using Interpretation = dealii::DataComponentInterpretation::DataComponentInterpretation;
  const std::vector<std::tuple<unsigned int, unsigned int, std::string, Interpretation>> vectors = {
      {0, 2, names[0], dealii::DataComponentInterpretation::component_is_part_of_vector},
      {3, 5, "traction", dealii::DataComponentInterpretation::component_is_part_of_vector}};
  dealii::DataOutBase::VtkFlags flags;
  flags.compression_level = dealii::DataOutBase::VtkFlags::best_speed;
  AtomicFile file(directory + "/" + name);
  dealii::DataOutBase::write_vtu(patches, names, vectors, flags, file.stream());
  file.commit();
}

HistoryWriter::HistoryWriter(const Model &model, const std::string &f, State &state, const bool resume)
    : file(f)
{
  fd = ::open(file.c_str(), O_WRONLY | O_CREAT | (resume ? 0 : O_TRUNC), 0644);
  if (fd < 0)
    throw OutputError("cannot write '" + file + "' (" + std::strerror(errno) + ")");
  if (resume)
  {
    // Rows written after the checkpoint are dropped: the run writes them again. A file
    // shorter than the checkpoint's rows is not this run's.
    const off_t size = ::lseek(fd, 0, SEEK_END);
    if (size < static_cast<off_t>(state.output.history_bytes))
      throw OutputError("cannot continue '" + file + "': it has " + std::to_string(size) +
                        " bytes, fewer than the " + std::to_string(state.output.history_bytes) +
                        " the checkpoint's run had written");
    if (::ftruncate(fd, static_cast<off_t>(state.output.history_bytes)) != 0 ||
        ::lseek(fd, 0, SEEK_END) < 0)
      throw OutputError("cannot continue '" + file + "' (" + std::strerror(errno) + ")");
    return;
  }
  state.output.history_bytes = 0;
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
      throw OutputError("writing '" + file + "' failed (" + std::strerror(errno) + ")");
    done += n;
  }
  state.output.history_bytes += text.size();
}

void
HistoryWriter::write_row(const Model &model, State &s)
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
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      const auto t = interface_totals(model, s, k);
      out << ',' << t[0] << ',' << t[1] << ',' << t[2];
    }
  if (model.scene.fracture.any())
  {
    out << ',' << e.crack_fracture << ',' << e.crack_insertion;
    const std::vector<double> release = crack_release_per_ply(model, s);
    const std::vector<CrackOpening> opening = crack_opening_per_ply(model, s);
    for (unsigned int p = 0; p < model.plies.size(); ++p)
      if (model.scene.fracture.on(p))
        out << ',' << s.cracks[p].facets << ',' << s.cracks[p].area << ',' << release[p] << ','
            << s.cracks[p].insertion << ',' << opening[p].mean << ',' << opening[p].closure;
    out << ',' << s.n_rebuilds << ',' << model.n_cells() << ',' << model.n_nodes << ','
        << s.fragments.count << ',' << s.fragments.largest_mass << ',' << s.fragments.total_mass;
  }
  // The displacement at the energies' time: u^n = u^{n+1} - dt v^{n+1/2}.
  const double back = s.n_steps > 0 ? s.dt_previous : 0.0;
  if (model.scene.mesh.reduced_integration)
    out << ',' << e.hourglass;
  if (model.mass_scaling.step > 0)
    out << ',' << added_mass_kinetic(model, s);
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
  for (const auto &p : model.probes)
    for (unsigned int d = 0; d < 3; ++d)
      out << ',' << s.u[3 * p.node + d] - (s.n_steps > 0 ? s.dt_previous * s.v[3 * p.node + d] : 0.0);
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
  out << "  \"impactor\": {\"impact_velocity\": " << num(v0)
      << ", \"impact_energy\": " << num(e0) << ", \"peak_force\": " << num(im.peak_force)
      << ", \"peak_force_time\": " << num(im.peak_time)
      << ", \"first_contact\": " << num(im.first_contact)
      << ", \"last_contact\": " << num(im.last_contact) << ", \"contact_duration\": "
      << num(im.first_contact >= 0 ? im.last_contact - im.first_contact : 0.0)
      << ", \"separated\": " << (separated ? "true" : "false")
      << ", \"largest_travel\": " << num(-im.lowest) << ", \"velocity\": " << num(im.velocity)
      << ", \"absorbed_energy\": " << num(e0 - e_now)
      << ", \"largest_indentation\": " << num(im.largest_indentation)
      << ", \"indentation\": " << num(indentation(model, s)) << "},\n";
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
      << (model.continuum() ? "  \"continuum_cells\": " +
                                  std::to_string(model.continuum()->block.n_cells) + ",\n"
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
      << ", \"impactor_kinetic\": " << num(e.impactor_kinetic)
      << ", \"contact\": " << num(e.contact) << "},\n"
      << "  \"interface_points_repaired\": " << s.n_repaired << ",\n"
      << "  \"interfaces\": [";
  bool first = true;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding && !model.interfaces[k].is_crack())
    {
      const auto t = interface_totals(model, s, k);
      out << (first ? "" : ", ") << "{\"interface\": " << model.interfaces[k].paired.below + 1
          << ", \"debonded_area\": " << num(t[0]) << ", \"fracture_energy\": " << num(t[1])
          << ", \"friction_work\": " << num(t[2]) << "}";
      first = false;
    }
  out << "],\n";
  if (model.mass_scaling.step > 0)
  {
    const MassScaling &ms = model.mass_scaling;
    out << "  \"mass_scaling\": {\"step\": " << num(ms.step) << ", \"model_mass\": " << num(ms.model_mass)
        << ", \"added_mass\": " << num(ms.added) << ", \"fraction\": " << num(ms.added / ms.model_mass)
        << ", \"cells\": " << ms.cells << ", \"nodes\": " << ms.nodes << ", \"added_per_ply\": [";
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
      << "  \"balance_warning\": " << (facts.balance_warning ? "true" : "false") << "\n"
      << "}\n";
  file.commit();
}
} // namespace plydem
