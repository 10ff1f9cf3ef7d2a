#include <plydem/driver/advisor.h>
#include <plydem/driver/model_size.h>
#include <plydem/driver/run.h>
#include <plydem/fracture/crack_insertion.h>
#include <plydem/scene/laminate_bending.h>
#include <plydem/scene/parameters.h>
#include <plydem/scene/symmetry.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>
#include <plydem/solver/partition.h>
#include <plydem/solver/state.h>
#include <plydem/solver/ties.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace plydem
{
namespace
{
/// Interface points per cell along a line of faces: the degree with nodal points, one
/// more with Gauss points (and on degree-2 wedges, which always take Gauss points).
double
points_per_cell(const Scene &scene, const ModelInterface &mi)
{
  const bool gauss = !scene.interfaces[mi.paired.below].nodal_quadrature ||
                     (scene.mesh.cell_type == CellType::wedge && scene.mesh.degree == 2);
  return scene.mesh.degree + (gauss ? 1 : 0);
}

/// The spec of the ply on an interface's slave side.
const PlySpec &
sp_of(const Scene &scene, const ModelInterface &mi)
{
  return scene.plies[mi.paired.slave_is_below ? mi.paired.below : mi.paired.above];
}

/// The zone of a ply whose cells are not uniform (imported, fibre-aligned or graded)
/// against the smallest and the largest in-plane cell of the interface's faces
/// (interface_cell_sizes, driver/advisor.h); the count uses the smallest (so does the
/// advice), since such a mesh is refined where damage is expected.
void
report_imported_zone(const Scene &scene,
                     const Model &model,
                     const ModelInterface &mi,
                     const double E2,
                     std::ostream &out)
{
  const auto [h_min, h_max] = interface_cell_sizes(model, mi);
  const auto &c = mi.cohesive;
  const double points = points_per_cell(scene, mi);
  for (int mode = 0; mode < 2; ++mode)
  {
    const double G = mode == 0 ? c.G_Ic : c.G_IIc,
                 tau = mode == 0 ? c.strength_normal : c.strength_shear;
    const double l = E2 * G / (tau * tau);
    out << "      mode " << (mode == 0 ? "I " : "II") << " cohesive zone length " << l
        << " m: " << l / h_min << " cells (" << l / h_min * points
        << " interface point spacings) of the smallest "
        << "in-plane size " << h_min << " m, " << l / h_max << " of the largest " << h_max << " m ("
        << (sp_of(scene, mi).fibre_aligned            ? "fibre-aligned"
            : sp_of(scene, mi).mesh_file.empty() ? "graded"
                                                 : "imported")
        << " mesh)\n";
  }
}

/// The cohesive zone length (Turon et al. 2007), l_cz = M E2 G_c / tau0^2 with M = 1, of
/// both modes of a debonding interface against the cells of its finer ply along x and y.
void
report_cohesive_zone(const Scene &scene,
                     const Model &model,
                     const ModelInterface &mi,
                     std::ostream &out)
{
  const Ply &a = *model.plies[mi.paired.below], &b = *model.plies[mi.paired.above];
  const double E2 = std::min(a.material.E2, b.material.E2);
  const PlySpec &sp = sp_of(scene, mi);
  // Largest cells of the ply along x and y (the crack may run either way).
  const RegionSpec &r = scene.regions;
  const double hx = (r.on ? r.x1 - r.x0 : scene.length_x) / sp.cells_x,
               hy = (r.on ? r.y1 - r.y0 : scene.length_y) / sp.cells_y;
  const auto &c = mi.cohesive;
  if (!sp.on_grid() || scene.mesh.grading.kind != GradingSpec::Kind::none)
  {
    report_imported_zone(scene, model, mi, E2, out);
    return;
  }
  for (int mode = 0; mode < 2; ++mode)
  {
    const double G = mode == 0 ? c.G_Ic : c.G_IIc,
                 tau = mode == 0 ? c.strength_normal : c.strength_shear;
    const double l = E2 * G / (tau * tau);
    // A direction with a single cell is a strip (plane strain or a beam): no crack
    // front runs along it, so it is not checked.
    const double nx = sp.cells_x > 1 ? l / hx : std::numeric_limits<double>::infinity(),
                 ny = sp.cells_y > 1 ? l / hy : std::numeric_limits<double>::infinity();
    out << "      mode " << (mode == 0 ? "I " : "II") << " cohesive zone length " << l << " m: ";
    auto along = [&](const double n, const char *axis)
    {
      if (std::isinf(n))
        out << "one cell along " << axis << " (a strip, not checked)";
      else
        out << n << " cells (" << n * points_per_cell(scene, mi)
            << " interface point spacings) along " << axis;
    };
    along(nx, "x");
    out << ", ";
    along(ny, "y");
    // Whether that is enough: report_zone_advice (driver/advisor.h), from the
    // convergence study's evidence.
    out << "\n";
  }
}

/// What mass scaling added, ply by ply, with a warning beyond a few per cent.
void
report_mass_scaling(const Model &model, std::ostream &out)
{
  const MassScaling &ms = model.mass_scaling;
  if (!(ms.step > 0))
    return;
  out << "  mass scaling     step " << ms.step << " s: " << ms.added << " kg added ("
      << 100 * ms.added / ms.model_mass << " % of " << ms.model_mass << " kg) on " << ms.cells
      << " cells and " << ms.nodes << " nodes\n";
  for (unsigned int p = 0; p < ms.added_per_ply.size(); ++p)
    if (ms.added_per_ply[p] > 0)
      out << "    "
          << (model.plies[p]->continuum() ? std::string("continuum")
                                          : "ply " + std::to_string(p + 1))
          << ": " << ms.added_per_ply[p] << " kg\n";
  if (ms.added > mass_scaling_warning * ms.model_mass)
    out << "  WARNING: mass scaling adds more than " << 100 * mass_scaling_warning
        << " % of the mass: inertia where it was added is no longer the material's; watch "
           "added_mass_kinetic in history.csv against the strain energy\n";
}

/// The points of an interface with `Intact points = tie` that cannot be tied (their
/// slave node in another tie, a master that is a slave, a constraint their masters lack,
/// a negative shape value of a quadratic master face), and what they do instead.
void
report_untied(const Model &model, const unsigned int k, std::ostream &out)
{
  const ModelInterface &mi = model.interfaces[k];
  if (mi.tie_eligible.empty())
    return;
  const auto n =
      static_cast<unsigned int>(std::count(mi.tie_eligible.begin(), mi.tie_eligible.end(), 0));
  if (n == 0)
    return;
  out << "  WARNING: " << n << " of the " << mi.paired.points.n_points << " points of "
      << model.interface_name(k)
      << " cannot be tied (a node in two ties, a constraint the partner face lacks, or a "
         "quadratic partner face)";
  if (mi.debonding)
    out << "; they start as springs of " << mi.release_stiffness
        << " N/m^3 at zero traction and release a little more than G_c (the onset energy of "
           "those springs)\n";
  else
    out << "; the interface keeps its penalty springs (" << mi.law.normal_stiffness
        << " N/m^3), which set the step\n";
}

/// One interface: its plies, law, points and stiffnesses; the cohesive zone of a
/// debonding one and its advice, or a pointer to the interface in @p said that had the
/// same words.
void
report_interface(const Scene &scene,
                 const Model &model,
                 const unsigned int k,
                 const double steps,
                 AdviceCosts &costs,
                 std::vector<std::pair<std::string, std::string>> &said,
                 std::ostream &out)
{
  const ModelInterface &mi = model.interfaces[k];
  if (mi.transition)
    out << "    transition tie of ply " << mi.paired.below + 1 << " to the continuum: ";
  else
    out << "    interface " << mi.paired.below + 1 << " (plies " << mi.paired.below + 1 << "/"
        << mi.paired.above + 1 << "): ";
  out << (!mi.debonding                                              ? "tied"
          : mi.cohesive.law == CohesiveParameters::Law::mi_crisfield ? "mi-crisfield"
                                                                     : "benzeggagh-kenane")
      << ", " << mi.paired.points.n_points << " points, ";
  if (mi.pure_tie)
    out << "kinematic ties (no springs)";
  else if (mi.release_stiffness > 0)
    out << "kinematic ties released at onset into springs of " << mi.release_stiffness
        << " N/m^3 (fitted to the elements' step)";
  else
    out << "normal stiffness " << mi.law.normal_stiffness << " N/m^3, tangential "
        << mi.law.tangential_stiffness << " N/m^3";
  if (mi.paired.n_unpaired > 0)
    out << ", " << mi.paired.n_unpaired << " points without a partner face";
  out << "\n";
  report_untied(model, k, out);
  if (!mi.debonding)
    return;
  // The zone and its advice, said once for interfaces that would repeat them word for
  // word (the same material, strengths and cells: every interface of a laminate).
  std::ostringstream zone;
  report_cohesive_zone(scene, model, mi, zone);
  report_zone_advice(scene, model, k, steps, costs, zone);
  if (mi.release_stiffness > 0)
    zone << "      (these bands come from the convergence study with penalty springs; with ties "
            "the peaks of the study's scenes moved by -3.7 to +6.0 %, doc/performance.md)\n";
  const std::string text = zone.str();
  const auto same =
      std::find_if(said.begin(), said.end(), [&](const auto &s) { return s.second == text; });
  if (same != said.end())
    out << "      cohesive zone and its advice: as " << same->first << "\n";
  else
  {
    out << text;
    said.emplace_back(model.interface_name(k), text);
  }
}
/// The crack-face laws of a ply where fracture is on: strengths, energies, penalty,
/// the opening at zero traction and the crack stable step (what a first crack costs).
void
report_fracture(const Scene &scene, const Model &model, std::ostream &out)
{
  for (const auto &ply : model.plies)
  {
    if (!scene.fracture.on(ply->index))
      continue;
    for (const CrackKind kind : {CrackKind::matrix, CrackKind::fibre})
    {
      const CohesiveParameters c = crack_law(scene.fracture, *ply, kind);
      const double G =
          kind == CrackKind::matrix ? scene.fracture.matrix_G_Ic : scene.fracture.fibre_G;
      out << "    ply " << ply->index + 1 << " " << crack_kind_name(kind) << " cracks: strength "
          << c.strength_normal << " Pa (shear " << c.strength_shear << " Pa), G " << G
          << " J/m^2 (mode II "
          << (kind == CrackKind::matrix ? scene.fracture.matrix_G_IIc : scene.fracture.fibre_G)
          << (scene.fracture.fitted_faces ? "), springs fitted to the step "
                                          : "), penalty ")
          << c.stiffness_normal << " N/m^3, opening at zero traction "
          << 2 * G / c.strength_normal << " m ("
          << 2 * G / c.strength_normal / smallest_cell_size(*ply) << " of the smallest cell)\n";
    }
    const auto n = CrackInsertion::facet_counts(model, *ply);
    const std::array<bool, 2> strip = one_cell_directions(scene.plies[ply->index]);
    out << "    ply " << ply->index + 1 << " facets that may crack: " << n[0]
        << " along the fibres, " << n[1] << " across them";
    for (const CrackKind kind : {CrackKind::matrix, CrackKind::fibre})
      if (n[kind == CrackKind::matrix ? 0 : 1] == 0 && strip_leaves_out(*ply, kind, strip))
        out << " (" << crack_kind_name(kind)
            << " cracks would lie across the strip's single cell, which plane strain leaves "
               "out)";
    out << "\n";
    if (const std::string w = uncrackable_ply(*ply, n, strip); !w.empty())
      out << "  WARNING: " << w << "\n";
  }
}
/// Cell steps a second per thread of degree-1 runs on the machine of doc/performance.md
/// ("Time to solution"): the range of the scenes measured there.
constexpr double cell_steps_per_thread_low = 3e6, cell_steps_per_thread_high = 5e6;

/// How long the run will take, from its cell steps and the measured range of rates
/// (degree-1 cells; crack rebuilds and output not counted).
void
report_run_time(const Model &model,
                const double n_steps,
                const unsigned int threads,
                std::ostream &out)
{
  out << "  run time         ";
  if (model.scene.mesh.degree != 1)
  {
    out << "not estimated for degree-2 cells\n";
    return;
  }
  const double cell_steps = n_steps * model.n_cells();
  const double slow = cell_steps / (cell_steps_per_thread_low * threads),
               fast = cell_steps / (cell_steps_per_thread_high * threads);
  if (slow < 1)
  {
    out << "under a second (" << cell_steps << " cell steps)\n";
    return;
  }
  const bool minutes = slow >= 120;
  const auto time = [&](const double t)
  { return format_number(std::round(minutes ? t / 60 : t * 10) / (minutes ? 1 : 10)); };
  out << "about " << time(fast) << " to " << time(slow) << (minutes ? " min" : " s") << " on "
      << threads << " thread(s) (" << cell_steps << " cell steps at " << cell_steps_per_thread_low
      << " to " << cell_steps_per_thread_high
      << " a second per thread, the range measured in doc/performance.md; crack rebuilds not "
         "counted)\n";
}

/// The laminate's bending stiffness and, for each mode II fracture energy of its
/// debonding interfaces, Davies & Zhang's threshold load for delamination (scaled by
/// the @p part of the striker the model holds).
void
report_delamination_threshold(const Scene &scene, const double part, std::ostream &out)
{
  const BendingStiffness D = bending_stiffness(scene);
  out << "    laminate bending stiffness D11 " << D.D11 << ", D22 " << D.D22 << ", D12 " << D.D12
      << ", D66 " << D.D66 << ", D16 " << D.D16 << ", D26 " << D.D26 << " N m; effective D* "
      << D.effective() << " N m (Olsson 2000)\n";
  std::vector<double> seen;
  for (unsigned int k = 0; k < scene.interfaces.size(); ++k)
  {
    const InterfaceSpec &is = scene.interfaces[k];
    if (!is.debonding() || std::find(seen.begin(), seen.end(), is.G_IIc) != seen.end())
      continue;
    seen.push_back(is.G_IIc);
    out << "    Davies & Zhang delamination threshold "
        << part * delamination_threshold(D, is.G_IIc) << " N (G_IIc " << is.G_IIc
        << " J/m^2 of interface " << k + 1
        << "; quasi-isotropic plates: the load at which a delamination grows, doc/theory.md §8g)\n";
  }
}

/// The impactor: its shape, energy and contact, and for a hemisphere what Hertz's
/// elastic half-space predicts (an isotropic estimate from the top ply's E3 and nu23).
void
report_impactor(const Model &model, std::ostream &out)
{
  const ImpactorContact &c = *model.impactor;
  const ImpactorSpec &s = c.spec;
  const char *names[] = {"none", "hemisphere", "flat", "cylinder"};
  double k_min = 1e300, k_max = 0;
  for (const double k : c.stiffness)
    k_min = std::min(k_min, k), k_max = std::max(k_max, k);
  out << "  impactor         " << names[static_cast<int>(s.shape)] << ", radius " << s.radius
      << " m, mass " << s.mass << " kg at " << s.velocity
      << " m/s: " << 0.5 * s.mass * s.velocity * s.velocity << " J; " << c.nodes.size()
      << " nodes on outer faces it may touch (k A " << k_min << " to " << k_max << " N/m)\n";
  if (s.shape != ImpactorSpec::Shape::hemisphere || s.velocity <= 0)
    return;
  const Ply &top = *model.plies.back();
  const double E = top.material.E3, nu = top.material.nu23;
  const double E_star = E / (1 - nu * nu), sqrt_R = std::sqrt(s.radius);
  // The part of the striker the model holds: an axis on an edge of the plan is on a
  // symmetry plane (a half or a quarter model).
  const auto on_edge = [](const double x, const double L)
  { return std::abs(x) < 1e-9 * L || std::abs(x - L) < 1e-9 * L; };
  const double part = (on_edge(s.axis[0], model.scene.length_x) ? 0.5 : 1.0) *
                      (on_edge(s.axis[1], model.scene.length_y) ? 0.5 : 1.0);
  // Hertz: F = 4/3 E* sqrt(R) d^3/2; the energy M v^2 / 2 = 8/15 E* sqrt(R) d_m^5/2.
  const double energy = 0.5 * s.mass / part * s.velocity * s.velocity;
  const double d_m = std::pow(15 * energy / (8 * E_star * sqrt_R), 0.4);
  const double F_m = part * 4.0 / 3 * E_star * sqrt_R * std::pow(d_m, 1.5);
  const double a_m = std::sqrt(s.radius * d_m);
  out << "    Hertz estimate for an elastic half-space (isotropic, E3 " << E << " Pa, nu23 " << nu
      << (part < 1 ? part < 0.5 ? ", a quarter model" : ", a half model" : "") << "): peak force "
      << F_m << " N, approach " << d_m << " m, contact radius " << a_m << " m ("
      << a_m / smallest_cell_size(top) << " of the top ply's smallest cell), contact time "
      << 2.9432 * d_m / s.velocity
      << " s (a plate's bending lowers the force and lengthens the "
         "contact)\n";
  report_delamination_threshold(model.scene, part, out);
}
} // namespace

namespace
{
/// The split of the work among @p n_ranks MPI ranks (solver/partition.h).
void
report_partition(const Model &model,
                 const unsigned int n_ranks,
                 const double bytes_per_rank,
                 std::ostream &out)
{
  const Ownership own = partition_model(model, n_ranks);
  const State state = initial_state(model, 1.0);
  out << "  partition        " << n_ranks << " MPI ranks, one in-plane bisection for every ply; "
      << "each rank holds the whole model (" << std::fixed << std::setprecision(1)
      << bytes_per_rank / 1048576.0 << std::defaultfloat << " MiB per rank)\n";
  for (unsigned int r = 0; r < n_ranks; ++r)
  {
    const RankWork w = rank_work(model, state, own, r);
    out << "    rank " << r << ": cells " << w.owned_cells << " + " << w.halo_cells
        << " halo, nodes " << w.owned_nodes << " + " << w.ghost_nodes.size()
        << " ghosts, interface points " << w.owned_points << " + " << w.halo_points << " halo\n";
  }
}
} // namespace

void
check_scene(const Scene &scene, std::ostream &out, const unsigned int n_ranks)
{
  check_output_directory(scene);
  // On several ranks, all cores are shared among them (as the run does).
  const unsigned int threads = n_ranks > 1 && scene.time.threads == 0
                                   ? std::max(1u, scene.time.requested_threads() / n_ranks)
                                   : scene.time.requested_threads();
  // Before the model is built: one that cannot fit is refused, not allocated.
  const ModelSize size = check_model_size(scene, threads);
  const Model model(scene);
  const double dt = choose_time_step(model);
  const unsigned long n_steps = check_step_count(model, dt);
  check_damping(model, dt);
  out << "scene " << scene.file << ": valid\n";
  for (const auto &o : scene.overridden)
    out << "  overridden: '" << o.entry << "' = " << o.value << " (" << o.place << ") by "
        << o.new_value << " (" << o.new_place << ")\n";
  out << "  plies            " << scene.plies.size()
      << (model.continuum() ? " and a continuum body" : "") << "\n"
      << "  cells            " << model.n_cells() << "\n"
      << "  nodes            " << model.n_nodes << " (" << 3 * model.n_nodes
      << " degrees of freedom)\n"
      << "  interface pairs  " << model.n_interface_points() << " points on "
      << model.interfaces.size() << " interfaces\n";
  for (const auto &ply : model.plies)
  {
    if (ply->continuum())
    {
      out << "    continuum: " << ply->layer_plies.size() << " layers of "
          << scene.regions.plies_per_layer << " plies outside the discrete region ["
          << scene.regions.x0 << ", " << scene.regions.x1 << "] x [" << scene.regions.y0 << ", "
          << scene.regions.y1 << "], " << ply->block.n_cells << " cells, " << ply->n_nodes
          << " nodes, element step " << ply->dt_element << " s\n";
      continue;
    }
    out << "    ply " << ply->index + 1 << ": " << scene.plies[ply->index].angle_degrees << " deg, "
        << ply->material.name << ", " << ply->block.n_cells << " cells of "
        << ply->block.nodes_per_cell << " nodes and " << ply->block.n_qp
        << (ply->block.hourglass.empty() ? " points, " : " point with hourglass control, ")
        << ply->n_nodes << " nodes, " << ply->n_geometries()
        << " distinct cell geometries, element step " << ply->dt_element << " s"
        << (scene.plies[ply->index].fibre_aligned ? ", in-plane mesh along the fibres"
            : scene.plies[ply->index].mesh_file.empty()
                ? std::string()
                : ", in-plane mesh " + scene.plies[ply->index].mesh_file)
        << "\n";
  }
  AdviceCosts costs;
  std::vector<std::pair<std::string, std::string>> said;
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    report_interface(scene, model, k, n_steps, costs, said, out);
  for (std::size_t k = 0; k < scene.interfaces.size(); ++k)
    if (scene.interfaces[k].law == InterfaceSpec::Law::free)
      out << "    interface " << k + 1 << " (plies " << k + 1 << "/" << k + 2
          << "): free: nothing joins the plies and they pass through each other (no "
             "contact); for unbonded plies that touch, a debonding law with 'Interfaces / "
             "Initial crack' covering it\n";
  if (scene.fracture.any())
  {
    out << "  fracture         plies";
    for (const auto &ply : model.plies)
      if (scene.fracture.on(ply->index))
        out << " " << ply->index + 1;
    out << "; checked at most every " << scene.fracture.check_interval << " steps"
        << (scene.fracture.imminence > 0
                ? ", where Hoffman's index reaches " + format_number(scene.fracture.imminence)
                : std::string())
        << "\n";
    report_fracture(scene, model, out);
  }
  if (model.impactor)
    report_impactor(model, out);
  out << "  constrained dofs " << model.constraints.size() << "\n"
      << "  loads            " << model.loads.size() << "\n"
      << "  stable step      " << model.stable_step.combined << " s (elements "
      << model.stable_step.element << " s, interface springs "
      << model.stable_step.interface << " s)\n"
      << "  limited by       " << model.stable_step.limited_by << "\n"
      << "  time step        " << dt << " s ("
      << (scene.time.automatic_step ? "automatic" : "fixed") << ")\n"
      << "  steps            " << n_steps << " to " << scene.time.end_time << " s\n";
  report_run_time(model, n_steps, threads, out);
  report_mass_scaling(model, out);
  report_loading_rate(scene, model, out);
  for (const std::string &m : false_symmetries(scene))
    out << "  WARNING: " << m << "\n";
  if (const std::string w = tie_caveat(model); !w.empty())
    out << "  WARNING: " << w << "\n";
  // A frame a step (or more often) is asked for where a frame every few hundred steps
  // shows the motion: say what it costs.
  if (scene.output.write_vtu && scene.output.vtu_interval > 0 && scene.output.vtu_interval < dt)
    out << "  WARNING: 'Output / VTU interval' = " << scene.output.vtu_interval
        << " s is below the time step: a frame every step, " << n_steps
        << " frames of the whole model\n";
  if (const std::string why = nothing_loads(model); !why.empty())
    out << "  WARNING: " << why << "\n";
  if (n_steps > many_steps)
    out << "  WARNING: more than " << many_steps
        << " steps; the run will take long (a longer step needs larger or fewer cells, or a "
           "shorter 'Time / End time')\n";
  const MemoryLimit limit = memory_limit();
  out << "  memory estimate  " << std::fixed << std::setprecision(1) << size.bytes / 1048576.0
      << " MiB for a run on " << threads << " thread(s) (";
  if (std::isfinite(limit.bytes))
    out << limit.bytes / 1048576.0 << " MiB available"
        << (limit.source.rfind("of memory this machine", 0) == 0 ? "" : " to this process") << "; ";
  out << "the model alone " << model.memory_estimate(threads) / 1048576.0 << " MiB)\n"
      << std::defaultfloat;
  if (n_ranks > 1)
    report_partition(model, n_ranks, size.bytes, out);
}
} // namespace plydem
