// Benchmark of the explicit step on an NX x NX x NZ plate of 1 mm x 1 mm x 0.125 mm
// hexahedra, one cell per ply (the mesh of bench/reference_hex8.cc), degree 1,
// T300/976, random initial velocities as in the reference.
//
// usage: plydem_bench NX NZ STEPS THREADS free|tied|mi-crisfield
//                     [elastic|plastic|yielding|checkpoint]
//   plastic: Hoffman plasticity on with the T300/976 strengths (no point yields);
//   yielding: the same elastic constants with strengths 1e8 times lower, so that every
//   point yields in every step (the worst case);
//   checkpoint: elastic, and after the steps the time to write and to read a checkpoint
//   of the model (bench_checkpoint.h5 in the working directory, removed after);
//   fracture, fracture1: crack insertion on in every ply, checked every 10 steps (the
//   default) or every step; nothing cracks;
//   insertion: the time to insert one crack facet (rebuild of the model and transfer of
//   the state) after the steps;
//   impactor: a rigid hemisphere (R = 10 mm) pressing on the plate's centre;
//   wedge: elastic, each hexahedron split into two degree-1 wedges.
//   reduced: elastic, one-point hexahedra with hourglass control;
//   phases: elastic, and after the steps where one thread's step goes (gather,
//   stress, scatter, interfaces, update) and its traffic against the memory bandwidth.
// prints: microseconds per element-step of the whole step, and with tied interfaces the
// share of the step spent in the interface forces.
// Under mpirun -np N: the step on N ranks (THREADS each), timed on rank 0 between
// barriers, with the ghosts and the bytes each rank sends per step.
#include <plydem/fracture/crack_insertion.h>
#include <plydem/interface/interface_kernel.h>
#include <plydem/io/checkpoint.h>
#include <plydem/scene/parameters.h>
#include <plydem/solver/distribution.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/model.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <memory>
#include <string>

namespace
{
/// Where one thread's step goes (elastic degree-1 hexahedra): the element kernel's
/// phases (plydem::time_element_phases), the interfaces, and the rest (the update of v
/// and u, constraints, energies: the step minus the parts); and the step's traffic to
/// memory against the bandwidth of a triad a = b + s c over 256 MB arrays.
void
print_phases(const plydem::Model &model, const plydem::State &state, const double step,
             const double interfaces)
{
  using namespace plydem;
  std::vector<double> force(state.u.size(), 0.0);
  ElementPhaseTimes sum;
  for (const auto &p : model.plies)
  {
    const ElementPhaseTimes t = time_element_phases(p->block, state.u.data(), force.data(), 20);
    sum.gradient += t.gradient, sum.stress += t.stress, sum.scatter += t.scatter, sum.whole += t.whole;
  }
  const double cells = model.n_cells();
  const auto row = [&](const char *what, const double t)
  { std::printf("  %-44s %.4f us per element-step, %5.1f %% of the step\n", what, t / cells * 1e6, 100 * t / step); };
  std::printf("phases of one thread's step:\n");
  row("gather of u and displacement gradient", sum.gradient);
  row("strain, stress, P", sum.stress);
  row("scatter of the forces", sum.scatter);
  row("interfaces", interfaces);
  row("update of v and u, constraints, energies", step - sum.whole - interfaces);
  // Bytes that must cross the memory bus per step at the least: each cell's node
  // numbers and geometry index (36 B), and per node u read by the kernel, read and
  // written by the update (72 B), v read and written (48 B), f written by the scatter,
  // read by the update and zeroed (72 B), the mass (8 B).
  const double bytes = 36 * cells + 200.0 * model.n_nodes;
  const std::size_t n = std::size_t(1) << 25;
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < 5; ++r)
    for (std::size_t i = 0; i < n; ++i)
      a[i] = b[i] + 0.5 * c[i];
  const double triad =
      5 * 3 * 8.0 * n / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("memory: the step moves at least %.0f B per element-step, %.2f GB/s at this speed; "
              "triad bandwidth %.1f GB/s (%.0f %% of it used; check %.1f)\n",
              bytes / cells, bytes / step / 1e9, triad / 1e9, 100 * bytes / step / triad, a[n / 2]);
}
} // namespace

int
main(int argc, char **argv)
{
  using namespace plydem;
  const auto mpi = initialise_mpi(argc, argv);
  std::unique_ptr<Distribution> distribution;
  if (mpi)
    distribution = std::make_unique<Distribution>(MPI_COMM_WORLD);
  const bool root = !distribution || distribution->root();
  if (argc != 6 && argc != 7)
  {
    std::fprintf(
        stderr, "usage: %s NX NZ STEPS THREADS free|tied|mi-crisfield [elastic|plastic|yielding]\n",
        argv[0]);
    return 2;
  }
  const std::string material_mode = argc == 7 ? argv[6] : "elastic";
  std::string material_text;
  if (material_mode == "plastic")
    material_text = "subsection Plasticity\n set Model = hoffman\nend\n";
  else if (material_mode == "yielding")
    material_text = "subsection Plasticity\n set Model = hoffman\nend\nsubsection User material\n"
                    " set Xt = 11.5\n set Xc = 11.2\n set Yt = 0.4\n set Yc = 1.7\n set Zt = 0.4\n"
                    " set Zc = 1.7\n set S12 = 1\n set S13 = 1\n set S23 = 0.68\nend\n"
                    "subsection Laminate\n set Material = user\nend\n";
  else if (material_mode == "impactor")
    // A hemisphere over the plate's centre, pressing on it from the first step.
    material_text = "subsection Impactor\n set Shape = hemisphere\n set Radius = 0.01\n"
                    " set Position = " + std::to_string(0.5e-3 * std::stoul(argv[1])) + ", " +
                    std::to_string(0.5e-3 * std::stoul(argv[1])) +
                    "\n set Mass = 1\n set Velocity = 1\nend\n";
  else if (material_mode == "reduced")
    // One-point hexahedra with hourglass control.
    material_text = "subsection Mesh\n set Integration = reduced\nend\n";
  else if (material_mode == "wedge")
    // Each hexahedron split into two wedges (degree 1, 8 points each).
    material_text = "subsection Mesh\n set Cell type = wedge\nend\n";
  else if (material_mode == "fracture" || material_mode == "fracture1" || material_mode == "insertion")
    material_text = "subsection Fracture\n set Plies = true\n set Matrix mode I fracture energy = 200\n"
                    " set Matrix mode II fracture energy = 1000\n set Fibre fracture energy = 40000\n"
                    " set Check interval = " +
                    std::string(material_mode == "fracture1" ? "1" : "10") + "\nend\n";
  const unsigned int nx = std::stoul(argv[1]), nz = std::stoul(argv[2]),
                     steps = std::stoul(argv[3]);
  const unsigned int threads = std::stoul(argv[4]);
  const std::string law = argv[5];
  std::string layup;
  for (unsigned int k = 0; k < nz; ++k)
    layup += (k ? "/" : "") + std::string(k % 2 ? "90" : "0");
  const std::string text =
      "subsection Laminate\n set Material = T300/976\n set Length x = " + std::to_string(nx * 1e-3) +
      "\n set Length y = " + std::to_string(nx * 1e-3) + "\n set Layup = " + layup +
      "\n set Ply thickness = 1.25e-4\nend\nsubsection Mesh\n set Cells in x = " +
      std::to_string(nx) + "\n set Cells in y = " + std::to_string(nx) +
      "\nend\nsubsection Interfaces\n set Law = " + law +
      (law == "mi-crisfield"
           ? "\n set Normal strength = 80e6\n set Shear strength = 100e6\n"
             " set Mode I fracture energy = 969\n set Mode II fracture energy = 1719"
           : "") +
      "\nend\n" + material_text;
  const auto t_setup = std::chrono::steady_clock::now();
  const Scene scene = read_scene_from_string(text, "bench");
  const Model model(scene);
  const double setup =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_setup).count();
  // The reference's time step (1e-8 s), or the stable one where the interface springs
  // need less; the cost of a step does not depend on it.
  State state = initial_state(model, std::min(1e-8, 0.9 * model.stable_step.combined));
  if (distribution)
    distribution->prepare(model, state);
  ExplicitSolver solver(model, threads, distribution.get());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> random_velocity(-1e-3, 1e-3);
  std::vector<double> v0(state.v.size());
  for (double &x : v0)
    x = random_velocity(rng);
  set_initial_velocity(model, state, v0);
  solver.step(state); // first (half) step and warm-up
  std::unique_ptr<CrackInsertion> cracks;
  if (scene.fracture.any())
    cracks = std::make_unique<CrackInsertion>(model);
  unsigned long found = 0, debonded = 0;

  if (distribution)
    MPI_Barrier(distribution->communicator);
  const auto start = std::chrono::steady_clock::now();
  for (unsigned int s = 0; s < steps; ++s)
  {
    solver.step(state);
    if (cracks && cracks->due(state))
    {
      // As a run does (driver/run.cc): the check, and the debonded points that decide
      // whether the fragments are counted again.
      found += cracks->check(model, state).size();
      debonded += count_debonded(model, state);
    }
  }
  if (distribution)
    MPI_Barrier(distribution->communicator);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cells = model.n_cells();
  if (distribution)
  {
    // Ghosts a rank reads and, as many, values its neighbours send it: 6 doubles a node.
    const double ghosts = distribution->work.ghost_nodes.size();
    const double most = distribution->max(ghosts), halo = distribution->max(distribution->work.halo_cells);
    if (root)
      std::printf("plydem_bench: %u ranks x %u thread(s), %u cells: %.4f us per element-step; most "
                  "ghosts on a rank %.0f nodes (%.1f kB received per step), most halo cells %.0f\n",
                  distribution->n_ranks, solver.n_threads(), model.n_cells(), seconds / cells / steps * 1e6,
                  most, most * 6 * 8 / 1e3, halo);
    return 0;
  }
  std::printf("plydem_bench: %u cells, %u interface points, %u steps, %u thread(s), interfaces %s, "
              "setup %.2f s, "
              "kinetic energy %.6e J\n",
              model.n_cells(), model.n_interface_points(), steps, solver.n_threads(), law.c_str(),
              setup, state.energies.kinetic);
  std::printf("%.4f us per element-step\n", seconds / cells / steps * 1e6);
  if (cracks)
    std::printf("crack checks found %lu facets to insert (%lu debonded points counted)\n", found,
                debonded);
  if (material_mode == "insertion")
  {
    // One matrix facet between the first two cells of ply 1 (a y-normal face in a
    // 0-degree ply).
    CrackedFacet f;
    const PlyMesh &m = model.plies[0]->mesh;
    for (unsigned int face = 0; face < 6; ++face)
    {
      bool at_y = true;
      for (const unsigned int a : face_vertices(8, face))
        at_y = at_y && std::abs(m.vertices[3 * m.cell_vertices[a] + 1] - 1e-3) < 1e-12;
      if (at_y)
        f = {0, 0, face, CrackKind::matrix, 1e-6};
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto step = [](const Model &mm) { return 0.9 * mm.stable_step.combined; };
    const std::unique_ptr<Model> after = cracks->insert(model, state, {f}, step);
    const double t_insert =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("one insertion at %u cells: %.3f s (model build alone %.3f s), %u -> %u nodes\n",
                model.n_cells(), t_insert, setup, model.n_nodes, after->n_nodes);
  }

  double t_if = 0;
  if (!model.interfaces.empty())
  {
    // The interface forces alone, single-threaded, against the single-threaded step.
    // (The copy of the state, whose histories the debonding laws advance, outside the
    // timing: it costs as much as a few steps.)
    std::vector<double> f(state.u.size(), 0.0);
    State copy = state;
    const auto t0 = std::chrono::steady_clock::now();
    for (unsigned int s = 0; s < steps; ++s)
      for (unsigned int k = 0; k < model.interfaces.size(); ++k)
      {
        const auto &mi = model.interfaces[k];
        const auto &ip = interface_points(model, copy, k);
        if (mi.debonding)
          add_debonding_interface_forces(ip, mi.cohesive, copy.interfaces[k].points.data(), 0,
                                         ip.n_points, state.u.data(), f.data());
        else
          add_interface_forces(ip, mi.law, 0, ip.n_points, state.u.data(), f.data());
      }
    t_if = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("interface forces: %.4f us per element-step, %.1f %% of the step (%u thread(s))\n",
                t_if / cells / steps * 1e6, 100 * t_if / seconds / solver.n_threads(),
                solver.n_threads());
  }
  if (material_mode == "phases")
    print_phases(model, state, seconds / steps, t_if / steps);
  if (material_mode == "checkpoint")
  {
    const std::string path = "bench_checkpoint.h5";
    const auto t0 = std::chrono::steady_clock::now();
    write_checkpoint(path, model, state);
    const auto t1 = std::chrono::steady_clock::now();
    const Checkpoint c = read_checkpoint(path);
    const auto t2 = std::chrono::steady_clock::now();
    std::FILE *f = std::fopen(path.c_str(), "rb");
    std::fseek(f, 0, SEEK_END);
    const long bytes = std::ftell(f);
    std::fclose(f);
    std::remove(path.c_str());
    std::printf("checkpoint of %u cells: %.1f MB, written in %.3f s, read and verified in %.3f s\n",
                model.n_cells(), bytes / 1e6, std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(t2 - t1).count());
    if (c.state.u != state.u)
      return 1;
  }
  return 0;
}
