// A model that changes at run time.
// (a) Rebuilding every ply with its own mesh and the identity map in the middle of a run
//     (debonding interfaces, plasticity) changes nothing: the state at the end equals
//     the run without the rebuild bit for bit.
// (b) Duplicating the vertices of an internal plane of a ply (x = L/2 through its whole
//     thickness) and tying the two halves back with a stiff tie keeps the total mass,
//     linear and angular momentum and kinetic energy to round-off across the rebuild,
//     and the run goes on matching the unsplit run within the tie's compliance.
// (c) A checkpoint written after the rebuild and read back continues the run bit for bit.
#include "test_tools.h"

#include <plydem/io/checkpoint.h>
#include <plydem/solver/rebuild.h>

#include <cstdio>

using namespace plydem;
using namespace plydem::test;

namespace
{
// A free [0/90] plate in flight: translation, spin about z and a bending mode, so that
// momentum, angular momentum and strain all change hands; debonding interface,
// Hoffman plasticity in T300/976.
std::string
scene_text(const std::string &cell)
{
  return "subsection Laminate\n set Length x = 0.02\n set Length y = 0.01\n set Layup = 0/90\n"
         " set Ply thickness = 1e-3\n set Material = T300/976\nend\n"
         "subsection Mesh\n set Cell type = " + cell + "\n set Cells in x = 8\n set Cells in y = 4\n"
         " set Cells per ply thickness = 2\nend\n"
         "subsection Plasticity\n set Model = hoffman\nend\n"
         "subsection Interfaces\n set Law = benzeggagh-kenane\n set Normal strength = 2e6\n"
         " set Shear strength = 3e6\n set Mode I fracture energy = 5\n"
         " set Mode II fracture energy = 10\n set Normal stiffness = 1e14\n"
         " set Tangential stiffness = 1e14\nend\n"
         "subsection Initial velocity 1\n set Region = 1\n set Velocity x = 1 - 300 * (y - 0.005)\n"
         " set Velocity y = 0.5 + 300 * (x - 0.01)\n set Velocity z = 40 * sin(pi * x / 0.02)\nend\n";
}

bool
same_bits(const State &a, const State &b)
{
  return a.u == b.u && a.v == b.v && a.energies.balance() == b.energies.balance() &&
         a.energies.fracture == b.energies.fracture && a.energies.plastic == b.energies.plastic &&
         a.time == b.time && a.n_steps == b.n_steps;
}

/// Faces at x = x0 of the cells left of it, whole through the ply.
std::vector<std::pair<unsigned int, unsigned int>>
plane_faces(const PlyMesh &m, const double x0)
{
  std::vector<std::pair<unsigned int, unsigned int>> faces;
  const unsigned int nf = m.vertices_per_cell == 8 ? 6 : 5;
  for (unsigned int c = 0; c < m.n_cells(); ++c)
  {
    double xc = 0;
    for (unsigned int a = 0; a < m.vertices_per_cell; ++a)
      xc += m.vertices[3 * m.cell_vertices[c * m.vertices_per_cell + a]] / m.vertices_per_cell;
    if (xc > x0)
      continue;
    for (unsigned int f = 0; f < nf; ++f)
    {
      bool on = true;
      for (const unsigned int a : face_vertices(m.vertices_per_cell, f))
        on = on && std::abs(m.vertices[3 * m.cell_vertices[c * m.vertices_per_cell + a]] - x0) < 1e-12;
      if (on)
        faces.push_back({c, f});
    }
  }
  return faces;
}

void
identity_rebuild(const std::string &cell)
{
  const Scene scene = read_scene_from_string(scene_text(cell), "identity " + cell);
  const Model model(scene);
  const double dt = 0.9 * model.stable_step.combined;
  const unsigned int steps = 300;
  ExplicitSolver solver(model, 1);
  State plain = initial_state(model, dt);
  for (unsigned int i = 0; i < steps; ++i)
    solver.step(plain);

  State state = initial_state(model, dt);
  for (unsigned int i = 0; i < steps / 2; ++i)
    solver.step(state);
  std::unique_ptr<Model> current;
  const Model *m = &model;
  for (unsigned int p = 0; p < model.plies.size(); ++p)
  {
    PlyChange change;
    change.ply = p;
    change.mesh = m->plies[p]->mesh;
    auto next = rebuild_model(*m, change);
    state = transfer_state(*m, state, *next, change, state.dt);
    current = std::move(next);
    m = current.get();
  }
  ExplicitSolver solver2(*m, 1);
  for (unsigned int i = steps / 2; i < steps; ++i)
    solver2.step(state);
  check(m->plies[0]->rebuilt && m->plies[1]->rebuilt, cell + ": both plies rebuilt");
  double plastic = plain.energies.plastic, fracture = plain.energies.fracture;
  std::printf("%s: plastic dissipation %.4g J, fracture energy %.4g J after %u steps\n",
              cell.c_str(), plastic, fracture, steps);
  check(plastic > 0 && fracture > 0, cell + ": the run yields and debonds (the test exercises both)");
  check(same_bits(plain, state), cell + ": identity rebuild at step 150: the state at step 300 is "
                                        "the run's without it, bit for bit");
}

void
split_rebuild(const std::string &cell, const std::string &work)
{
  Scene scene = read_scene_from_string(scene_text(cell), "split " + cell);
  const Model model(scene);
  // The tie: a thousand times the ply's stiffness over a cell (2.5 mm).
  const double E = model.plies[0]->material.E1, h = 2.5e-3, k_tie = 1e3 * E / h;
  const unsigned int ply = 0;
  const SeparatedMesh split = separate_faces(model.plies[ply]->mesh,
                                             plane_faces(model.plies[ply]->mesh, 0.01));
  PlyChange change;
  change.ply = ply;
  change.mesh = split.mesh;
  change.tied_faces = split.faces;
  change.tie_stiffness = k_tie;
  auto after = rebuild_model(model, change);
  // One step for both runs: the tie's.
  const double dt = 0.9 * after->stable_step.combined;
  std::printf("%s: %zu faces separated, %u -> %u vertices, %u -> %u nodes; stable step %.3g s -> "
              "%.3g s (limited by %s)\n",
              cell.c_str(), split.faces.size(), model.plies[ply]->mesh.n_vertices(),
              split.mesh.n_vertices(), model.n_nodes, after->n_nodes, model.stable_step.combined,
              after->stable_step.combined, after->stable_step.limited_by.c_str());
  const unsigned int steps = 2000;
  ExplicitSolver solver(model, 1);
  State plain = initial_state(model, dt);
  State state = initial_state(model, dt);
  for (unsigned int i = 0; i < steps / 2; ++i)
  {
    solver.step(plain);
    solver.step(state);
  }
  const Moments m0 = moments(model, state);
  state = transfer_state(model, state, *after, change, dt);
  const Moments m1 = moments(*after, state);
  check(after->n_nodes > model.n_nodes, cell + ": the plane's nodes are doubled");
  check_relative(cell + ": total mass across the split", m1.mass, m0.mass, 1e-13);
  check_relative(cell + ": kinetic energy across the split", m1.kinetic, m0.kinetic, 1e-13);
  for (unsigned int d = 0; d < 3; ++d)
  {
    check_relative(cell + ": momentum " + "xyz"[d] + " across the split", m1.momentum[d],
                   m0.momentum[d], 1e-13);
    check_relative(cell + ": angular momentum " + "xyz"[d] + " across the split", m1.angular[d],
                   m0.angular[d], 1e-13);
  }
  // (c) Checkpoint after the rebuild, run on, then restart from it and compare.
  const std::string path = work + "/rebuild_" + cell + ".h5";
  write_checkpoint(path, *after, state);
  ExplicitSolver solver2(*after, 1);
  for (unsigned int i = steps / 2; i < steps; ++i)
  {
    solver.step(plain);
    solver2.step(state);
  }
  // Probe: the plate's corner (0.02, 0.01, 0.002), far from the tie.
  const unsigned int pa = model.nearest_node({{0.02, 0.01, 0.002}}),
                     pb = after->nearest_node({{0.02, 0.01, 0.002}});
  double du = 0, umax = 0;
  for (unsigned int d = 0; d < 3; ++d)
  {
    du = std::max(du, std::abs(state.u[3 * pb + d] - plain.u[3 * pa + d]));
    umax = std::max(umax, std::abs(plain.u[3 * pa + d]));
  }
  // The tie adds a compliance 1/k in series with the plate's over half its length,
  // (L/2)/E: a relative change of the displacement of at most about E / (k L/2)
  // = 2 h / (1e3 L) = 2.5e-4 (less in bending and flight, where little of the motion
  // loads the tie).
  const double compliance = E / (k_tie * 0.01);
  std::printf("%s: corner displacement %.6g m, difference split - unsplit %.3g m (%.3g of it; "
              "tie compliance ratio %.3g)\n",
              cell.c_str(), umax, du, du / umax, compliance);
  check_below(cell + ": split run follows the unsplit run (relative to the tie's compliance ratio)",
              du / umax / compliance, 1.0);
  const Checkpoint c = read_checkpoint(path);
  const Model restarted(scene, c.topology);
  check_state_fits(restarted, c.state, path);
  State again = c.state;
  ExplicitSolver solver3(restarted, 1);
  for (unsigned int i = steps / 2; i < steps; ++i)
    solver3.step(again);
  check(restarted.topology.ties.size() == 1 && restarted.n_nodes == after->n_nodes,
        cell + ": the restart rebuilds the split ply and its tie from the checkpoint");
  check(same_bits(again, state), cell + ": restart across the rebuild continues bit for bit");
}
/// A crack that ends inside the ply: the faces x = L/2 with y < L_y/2 only. The vertices
/// of its front (y = L_y/2) stay shared, the tie joins the rest, and the model runs.
void
partial_split()
{
  const Scene scene = read_scene_from_string(scene_text("hexahedron"), "partial split");
  const Model model(scene);
  auto faces = plane_faces(model.plies[0]->mesh, 0.01);
  const PlyMesh &m = model.plies[0]->mesh;
  std::vector<std::pair<unsigned int, unsigned int>> half;
  for (const auto &f : faces)
  {
    double yc = 0;
    for (unsigned int a = 0; a < m.vertices_per_cell; ++a)
      yc += m.vertices[3 * m.cell_vertices[f.first * m.vertices_per_cell + a] + 1] / m.vertices_per_cell;
    if (yc < 0.005)
      half.push_back(f);
  }
  const SeparatedMesh split = separate_faces(m, half);
  // 3 x 3 vertices of the plane below y = 5 mm off the front (y = 0, 2.5 mm; z = 0, 0.5, 1
  // mm): the front at y = 5 mm keeps its vertices.
  check(split.mesh.n_vertices() == m.n_vertices() + 6,
        "partial split: " + std::to_string(split.mesh.n_vertices() - m.n_vertices()) +
            " vertices doubled (6 expected: the front's stay shared)");
  PlyChange change;
  change.ply = 0;
  change.mesh = split.mesh;
  change.tied_faces = split.faces;
  change.tie_stiffness = 1e3 * model.plies[0]->material.E1 / 2.5e-3;
  auto after = rebuild_model(model, change);
  State state = initial_state(model, 0.9 * after->stable_step.combined);
  const Moments m0 = moments(model, state);
  state = transfer_state(model, state, *after, change, state.dt);
  const Moments m1 = moments(*after, state);
  check_relative("partial split: kinetic energy across the split", m1.kinetic, m0.kinetic, 1e-13);
  ExplicitSolver solver(*after, 1);
  for (unsigned int i = 0; i < 500; ++i)
    solver.step(state);
  check_below("partial split: energy balance after 500 steps", state.energies.balance_fraction(),
              1e-3);
}
} // namespace

int
main(int argc, char **argv)
{
  const std::string work = argc > 1 ? argv[1] : ".";
  for (const std::string cell : {"hexahedron", "wedge"})
  {
    identity_rebuild(cell);
    split_rebuild(cell, work);
  }
  partial_split();
  return finish();
}
