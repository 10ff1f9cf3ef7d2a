#include <plydem/io/atomic_file.h>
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
#include <fcntl.h>
#include <unistd.h>

namespace plydem
{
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

OutputWriter::OutputWriter(const std::string &dir) : directory(dir)
{
  ensure_writable_directory(directory);
  // Temporary files of a run that was killed while writing (NAME.tmpPID).
  std::error_code ec;
  for (const auto &entry : std::filesystem::directory_iterator(directory, ec))
  {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp");
    if (at != std::string::npos && at + 4 < name.size() &&
        name.find_first_not_of("0123456789", at + 4) == std::string::npos)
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
  if (!model.interfaces.empty())
  {
    const std::string name = "interfaces_" + tag + ".vtu";
    write_interfaces(model, state, name);
    record(records.interface_records, name);
    AtomicFile pvd(directory + "/interfaces.pvd");
    dealii::DataOutBase::write_pvd_record(pvd.stream(), records.interface_records);
    pvd.commit();
  }
  if (tag_in.empty())
    ++records.frames;
}

void
OutputWriter::write_plies(const Model &model, const State &state, const std::string &tag) const
{
  using namespace dealii;
  std::vector<std::string> pieces;
  for (const auto &ply : model.plies)
  {
    const auto &b = ply->block;
    const unsigned int n = 3 * ply->n_nodes;
    const std::size_t o = 3 * static_cast<std::size_t>(ply->node_offset);
    Vector<double> disp(n), vel(n);
    for (unsigned int i = 0; i < n; ++i)
    {
      disp[i] = state.u[o + i];
      vel[i] = state.v[o + i];
    }
    // Cell averages of strain and stress, rotated to the ply frame.
    const char *names[6] = {"11", "22", "33", "23", "13", "12"};
    std::vector<Vector<double>> strain(6, Vector<double>(b.n_cells)),
        stress(6, Vector<double>(b.n_cells));
    Vector<double> ply_id(b.n_cells);
    for (unsigned int c = 0; c < b.n_cells; ++c)
    {
      std::array<double, 6> e, s;
      cell_average_strain_stress(b, state.plastic_of(ply->index), c, state.u.data(), e, s);
      e = to_ply_frame(e, ply->angle);
      s = to_ply_frame(s, ply->angle);
      for (unsigned int k = 0; k < 6; ++k)
      {
        strain[k][c] = e[k];
        stress[k][c] = s[k];
      }
      ply_id[c] = ply->index + 1;
    }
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
      out.add_data_vector(strain[k], std::string("strain_") + names[k], DataOut<3>::type_cell_data);
      out.add_data_vector(stress[k], std::string("stress_") + names[k], DataOut<3>::type_cell_data);
    }
    out.add_data_vector(ply_id, "ply", DataOut<3>::type_cell_data);
    // Plasticity fields, for every ply as soon as one ply has plasticity (the pieces of
    // a PVTU record must carry the same fields): the largest Hoffman index of the
    // cell's points, the mean equivalent plastic strain and plastic strain (ply frame).
    bool any_plastic = false;
    for (const auto &p : model.plies)
      any_plastic = any_plastic || p->hoffman;
    std::vector<Vector<double>> plastic(6, Vector<double>(b.n_cells));
    Vector<double> hoffman(b.n_cells), kappa(b.n_cells);
    if (any_plastic)
    {
      if (const PlasticState *ps = state.plastic_of(ply->index))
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
            rotate_stress_z(s.data(), ply->angle, sp);
            rotate_strain_z(&ps->plastic_strain[6 * k], ply->angle, ep);
            const double scale = 1 + ply->hoffman->hardening * ps->kappa[k];
            hoffman[c] = std::max(hoffman[c], hoffman_index(*ply->hoffman, sp, scale));
            kappa[c] += ps->kappa[k] * W[q];
            for (unsigned int i = 0; i < 6; ++i)
              plastic[i][c] += (i < 3 ? ep[i] : 0.5 * ep[i]) * W[q];
            volume += W[q];
          }
          kappa[c] /= volume;
          for (unsigned int i = 0; i < 6; ++i)
            plastic[i][c] /= volume;
        }
      out.add_data_vector(hoffman, "hoffman_index", DataOut<3>::type_cell_data);
      out.add_data_vector(kappa, "equivalent_plastic_strain", DataOut<3>::type_cell_data);
      for (unsigned int k = 0; k < 6; ++k)
        out.add_data_vector(plastic[k], std::string("plastic_strain_") + names[k],
                            DataOut<3>::type_cell_data);
    }
    out.build_patches(ply->mapping(), ply->degree);
    const std::string piece = "ply" + std::to_string(ply->index + 1) + "_" + tag + ".vtu";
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

void
OutputWriter::write_interfaces(const Model &model, const State &state, const std::string &name) const
{
  // A plain VTU of the slave faces: points at the current corner positions, cell
  // data averaged over each face's interface points.
  AtomicFile file(directory + "/" + name);
  std::ostream &out = file.stream();
  out << std::setprecision(9);
  std::size_t n_faces = 0, n_points = 0;
  for (const auto &mi : model.interfaces)
  {
    n_faces += mi.paired.face_corners.size() / mi.paired.corners_per_face;
    n_points += mi.paired.face_corners.size();
  }
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\""
      << n_faces << "\">\n"
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto &mi : model.interfaces)
    for (const unsigned int node : mi.paired.face_corners)
      out << model.X[3 * node] + state.u[3 * node] << ' '
          << model.X[3 * node + 1] + state.u[3 * node + 1] << ' '
          << model.X[3 * node + 2] + state.u[3 * node + 2] << '\n';
  out << "</DataArray></Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n_points; ++i)
    out << i << (i % 12 == 11 ? '\n' : ' ');
  out << "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  std::size_t off = 0;
  for (const auto &mi : model.interfaces)
    for (std::size_t f = 0; f < mi.paired.face_corners.size() / mi.paired.corners_per_face; ++f)
      out << (off += mi.paired.corners_per_face) << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (const auto &mi : model.interfaces)
    for (std::size_t f = 0; f < mi.paired.face_corners.size() / mi.paired.corners_per_face; ++f)
      out << (mi.paired.corners_per_face == 4 ? 9 : 5) << '\n';
  out << "</DataArray>\n</Cells>\n<CellData>\n";
  // Face averages: gap (normal, tangential 1, 2), traction (same frame), damage (0 intact,
  // 1 debonded), interface id.
  std::vector<double> gap(3 * n_faces, 0), traction(3 * n_faces, 0), id(n_faces, 0),
      count(n_faces, 0), damage(n_faces, 0), debonded(n_faces, 0), mixity(n_faces, 0),
      driver(n_faces, 0);
  std::size_t base = 0;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
  {
    const auto &mi = model.interfaces[k];
    std::vector<InterfacePointState> states(mi.paired.points.n_points);
    std::vector<double> point_damage(mi.paired.points.n_points, 0.0),
        point_debonded(mi.paired.points.n_points, 0.0),
        point_mixity(mi.paired.points.n_points, 0.0), point_driver(mi.paired.points.n_points, 0.0);
    for (unsigned int p = 0; p < mi.paired.points.n_points; ++p)
      if (mi.debonding)
      {
        const CohesiveState &cs = state.interfaces[k].points[p];
        states[p] = interface_point_state(interface_points(model, state, k), mi.cohesive, cs, p,
                                          state.u.data());
        point_damage[p] = damage_of(mi.cohesive, cs);
        point_debonded[p] = cs.debonded;
        point_driver[p] = cs.damage_driver;
        const double gn = std::max(0.0, states[p].gap[0]);
        const double gt2 =
            states[p].gap[1] * states[p].gap[1] + states[p].gap[2] * states[p].gap[2];
        const double en = mi.cohesive.stiffness_normal * gn * gn,
                     et = mi.cohesive.stiffness_shear * gt2;
        point_mixity[p] = en + et > 0 ? et / (en + et) : 0.0;
      }
      else
        states[p] =
            interface_point_state(interface_points(model, state, k), mi.law, p, state.u.data());
    const std::size_t nf = mi.paired.face_corners.size() / mi.paired.corners_per_face;
    for (std::size_t lf = 0; lf < nf; ++lf)
      for (unsigned int kk = mi.paired.face_offsets[lf]; kk < mi.paired.face_offsets[lf + 1]; ++kk)
      {
        const auto &st = states[mi.paired.face_points[kk]];
        for (unsigned int d = 0; d < 3; ++d)
        {
          gap[3 * (base + lf) + d] += st.gap[d];
          traction[3 * (base + lf) + d] += st.traction[d];
        }
        damage[base + lf] += point_damage[mi.paired.face_points[kk]];
        debonded[base + lf] += point_debonded[mi.paired.face_points[kk]];
        mixity[base + lf] += point_mixity[mi.paired.face_points[kk]];
        driver[base + lf] += point_driver[mi.paired.face_points[kk]];
        count[base + lf] += 1;
      }
    for (std::size_t f = base; f < base + nf; ++f)
      id[f] = mi.paired.below + 1;
    base += nf;
  }
  auto array = [&](const char *label, const std::vector<double> &data, unsigned int comps)
  {
    out << "<DataArray type=\"Float64\" Name=\"" << label << "\" NumberOfComponents=\"" << comps
        << "\" format=\"ascii\">\n";
    for (std::size_t f = 0; f < n_faces; ++f)
    {
      for (unsigned int d = 0; d < comps; ++d)
        out << (comps == 1 ? data[f] : (count[f] > 0 ? data[comps * f + d] / count[f] : 0.0))
            << ' ';
      out << '\n';
    }
    out << "</DataArray>\n";
  };
  array("gap", gap, 3);
  array("traction", traction, 3);
  for (std::size_t f = 0; f < n_faces; ++f)
    if (count[f] > 0)
    {
      damage[f] /= count[f];
      debonded[f] /= count[f];
      mixity[f] /= count[f];
      driver[f] /= count[f];
    }
  array("damage", damage, 1);
  // The law's damage driver, largest so far: kappa_max of Mi-Crisfield (eq. 12), d_max of
  // Benzeggagh-Kenane.
  array("kappa", driver, 1);
  // Fraction of the face's points debonded, and the mode mixity G_II / (G_I + G_II) of the
  // current gap (E_T g_T^2 / (E_N <g_N>^2 + E_T g_T^2)).
  array("debonded", debonded, 1);
  array("mode_mixity", mixity, 1);
  array("interface", id, 1);
  out << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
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
    // Rows written after the checkpoint are dropped: the run writes them again.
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
    if (model.interfaces[k].debonding)
    {
      const unsigned int n = model.interfaces[k].paired.below + 1;
      out << ",interface" << n << "_debonded_area,interface" << n << "_fracture_energy,interface"
          << n << "_friction_work";
    }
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
    if (model.interfaces[k].debonding)
    {
      const auto t = interface_totals(model, s, k);
      out << ',' << t[0] << ',' << t[1] << ',' << t[2];
    }
  // The displacement at the energies' time: u^n = u^{n+1} - dt v^{n+1/2}.
  for (const auto &p : model.probes)
    for (unsigned int d = 0; d < 3; ++d)
      out << ',' << s.u[3 * p.node + d] - (s.n_steps > 0 ? s.dt_previous * s.v[3 * p.node + d] : 0.0);
  out << '\n';
  write_text(out.str(), s);
}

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
      << "  \"plies\": " << model.plies.size() << ",\n"
      << "  \"cells\": " << model.n_cells() << ",\n"
      << "  \"nodes\": " << model.n_nodes << ",\n"
      << "  \"interface_points\": " << model.n_interface_points() << ",\n"
      << "  \"threads\": " << threads << ",\n"
      << "  \"wall_seconds\": " << num(facts.wall_seconds) << ",\n"
      << "  \"element_steps_per_second\": "
      << num(facts.wall_seconds > 0 ? cells * s.n_steps / facts.wall_seconds : 0.0) << ",\n"
      << "  \"energies\": {\"kinetic\": " << num(e.kinetic) << ", \"strain\": " << num(e.strain)
      << ", \"interface\": " << num(e.interface) << ", \"damping\": " << num(e.damping)
      << ", \"plastic_dissipation\": " << num(e.plastic)
      << ", \"fracture_energy\": " << num(e.fracture) << ", \"friction_work\": " << num(e.friction)
      << ", \"external_work\": " << num(e.external_work)
      << ", \"reaction_work\": " << num(e.reaction_work)
      << ", \"initial_kinetic\": " << num(e.initial_kinetic) << "},\n"
      << "  \"interfaces\": [";
  bool first = true;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    if (model.interfaces[k].debonding)
    {
      const auto t = interface_totals(model, s, k);
      out << (first ? "" : ", ") << "{\"interface\": " << model.interfaces[k].paired.below + 1
          << ", \"debonded_area\": " << num(t[0]) << ", \"fracture_energy\": " << num(t[1])
          << ", \"friction_work\": " << num(t[2]) << "}";
      first = false;
    }
  out << "],\n"
      << "  \"balance_error\": " << num(e.balance_fraction()) << ",\n"
      << "  \"max_balance_error\": " << num(facts.max_balance_fraction) << "\n"
      << "}\n";
  file.commit();
}
} // namespace plydem
