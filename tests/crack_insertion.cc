// Crack insertion (fracture/crack_insertion.h) on a free [0/90] plate in flight
// (translation, spin and a bending mode), hexahedra and wedges, with a debonding ply
// interface: inserting matrix cracks and fibre breaks in both plies keeps the total
// mass, linear and angular momentum and kinetic energy to relative 1e-13; every facet
// becomes crack points at its corners; the run then goes on with 1 and 2 threads to
// the same state (relative 1e-12). A crack front inside a ply: one facet whose corners
// stay shared doubles no vertex, its points rest (no force, no energy), inserting it
// again adds nothing, and when its neighbours crack its corners come apart and its
// points start.
#include "crack_tools.h"
#include "test_tools.h"

#include <plydem/fracture/crack_insertion.h>
#include <plydem/interface/crack_faces.h>

#include <cstdio>

using namespace plydem;
using namespace plydem::test;

namespace
{
std::string
scene_text(const std::string &cell)
{
  return "subsection Laminate\n set Length x = 0.02\n set Length y = 0.01\n set Layup = 0/90\n"
         " set Ply thickness = 1e-3\n set Material = T300/976\nend\n"
         "subsection Mesh\n set Cell type = " + cell + "\n set Cells in x = 8\n set Cells in y = 4\n"
         " set Cells per ply thickness = 2\nend\n"
         "subsection Interfaces\n set Law = mi-crisfield\n set Normal strength = 20e6\n"
         " set Shear strength = 30e6\n set Mode I fracture energy = 200\n"
         " set Mode II fracture energy = 500\nend\n"
         "subsection Fracture\n set Plies = true\n set Matrix mode I fracture energy = 200\n"
         " set Matrix mode II fracture energy = 1000\n set Fibre fracture energy = 40000\nend\n"
         "subsection Initial velocity 1\n set Region = 1\n set Velocity x = 1 - 300 * (y - 0.005)\n"
         " set Velocity y = 0.5 + 300 * (x - 0.01)\n set Velocity z = 20 * sin(pi * x / 0.02)\nend\n";
}

double
norm(const std::array<double, 3> &a)
{
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

void
insertion(const std::string &cell)
{
  const Scene scene = read_scene_from_string(scene_text(cell), "crack insertion " + cell);
  const Model model(scene);
  const double dt = 0.9 * model.stable_step.combined;
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, dt);
  for (unsigned int i = 0; i < 100; ++i)
    solver.step(state);
  // Ply 1 (0 degrees): a matrix crack along the fibres at y = 5 mm and a fibre break at
  // x = 10 mm; ply 2 (90 degrees): a matrix crack at x = 5 mm. They meet at x = 10 mm.
  std::vector<CrackedFacet> facets = plane_facets(model, 0, 1, 0.005, CrackKind::matrix);
  for (const auto &f : plane_facets(model, 0, 0, 0.010, CrackKind::fibre))
    facets.push_back(f);
  for (const auto &f : plane_facets(model, 1, 0, 0.005, CrackKind::matrix))
    facets.push_back(f);
  std::sort(facets.begin(), facets.end(), [](const CrackedFacet &a, const CrackedFacet &b)
            { return std::tie(a.ply, a.cell, a.face) < std::tie(b.ply, b.cell, b.face); });
  const Moments before = moments(model, state);
  CrackInsertion cracks(model);
  const auto step = [](const Model &m) { return 0.9 * m.stable_step.combined; };
  std::unique_ptr<Model> after = cracks.insert(model, state, facets, step);
  const Moments now = moments(*after, state);
  std::printf("%s: %zu facets inserted; %u -> %u nodes, %zu crack interfaces\n", cell.c_str(),
              facets.size(), model.n_nodes, after->n_nodes,
              after->interfaces.size() - model.interfaces.size());
  check_relative(cell + ": mass", now.mass, before.mass, 1e-13);
  check_relative(cell + ": kinetic energy", now.kinetic, before.kinetic, 1e-13);
  const auto diff = [](const std::array<double, 3> &a, const std::array<double, 3> &b)
  { return std::array<double, 3>{{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; };
  check_below(cell + ": linear momentum, relative change",
              norm(diff(now.momentum, before.momentum)) / norm(before.momentum), 1e-13);
  check_below(cell + ": angular momentum, relative change",
              norm(diff(now.angular, before.angular)) / norm(before.angular), 1e-13);
  // The ply interface follows the split faces: the twins of ply 1's top face are paired
  // again, each with the history of the old point (a matrix crack can turn into a
  // delamination).
  check(after->interfaces[0].paired.points.n_points > model.interfaces[0].paired.points.n_points &&
            state.interfaces[0].points.size() == after->interfaces[0].paired.points.n_points,
        cell + ": the ply interface has " +
            std::to_string(after->interfaces[0].paired.points.n_points) + " points on the split "
            "faces (" + std::to_string(model.interfaces[0].paired.points.n_points) + " before)");
  unsigned int points = 0, expected = 0;
  for (const auto &mi : after->interfaces)
    if (mi.is_crack())
      points += mi.paired.points.n_points;
  for (const auto &f : facets)
    expected += corners_of_face(model.plies[f.ply]->mesh.vertices_per_cell, f.face);
  check(points == expected && after->n_nodes > model.n_nodes,
        cell + ": " + std::to_string(points) + " crack points, one per facet corner (" +
            std::to_string(expected) + ")");
  // The same continuation with one and with two threads.
  State one = state, two = state;
  ExplicitSolver s1(*after, 1), s2(*after, 2);
  for (unsigned int i = 0; i < 200; ++i)
  {
    s1.step(one);
    s2.step(two);
  }
  double largest = 0, differ = 0;
  for (std::size_t i = 0; i < one.u.size(); ++i)
  {
    largest = std::max(largest, std::abs(one.u[i]));
    differ = std::max(differ, std::abs(one.u[i] - two.u[i]));
  }
  check_below(cell + ": 200 steps on, 1 and 2 threads: largest displacement difference / "
                     "largest displacement",
              differ / largest, 1e-12);
  check_below(cell + ": energy balance after 200 steps (fraction of the largest energy)",
              two.energies.balance_fraction(), 5e-3);
}

/// Started points (non-zero offset) and points of crack interfaces in @p m.
std::pair<unsigned int, unsigned int>
started_points(const Model &m, const State &s)
{
  unsigned int started = 0, all = 0;
  for (unsigned int k = 0; k < m.interfaces.size(); ++k)
    if (m.interfaces[k].is_crack())
      for (unsigned int p = 0; p < s.interfaces[k].points.size(); ++p)
      {
        const double *o = &s.interfaces[k].pairing.offset[3 * p];
        started += o[0] != 0 || o[1] != 0 || o[2] != 0;
        ++all;
      }
  return {started, all};
}

void
crack_front()
{
  const Scene scene = read_scene_from_string(scene_text("hexahedron"), "crack front");
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  for (unsigned int i = 0; i < 100; ++i)
    solver.step(state);
  // The facets of ply 1 in the plane y = 5 mm: 8 along x, 2 through the thickness.
  const std::vector<CrackedFacet> plane = plane_facets(model, 0, 1, 0.005, CrackKind::matrix);
  // One of them in the middle (x = 2-3 mm, the lower cell layer): every corner shared.
  const std::vector<CrackedFacet> one = {plane[2]};
  CrackInsertion cracks(model);
  const auto step = [](const Model &m) { return 0.9 * m.stable_step.combined; };
  const Moments before = moments(model, state);
  std::unique_ptr<Model> a = cracks.insert(model, state, one, step);
  const auto [started_a, points_a] = started_points(*a, state);
  check(a->n_nodes == model.n_nodes && points_a == 4 && started_a == 0,
        "crack front: one inner facet doubles no vertex (" + std::to_string(a->n_nodes) +
            " nodes), its 4 points rest");
  std::unique_ptr<Model> b = cracks.insert(*a, state, one, step);
  check(!b && started_points(*a, state).second == 4,
        "crack front: inserting it again changes nothing (no rebuild)");
  std::unique_ptr<Model> c = cracks.insert(*a, state, plane, step);
  const auto [started_c, points_c] = started_points(*c, state);
  const Moments now = moments(*c, state);
  check(c->n_nodes > model.n_nodes && points_c == 4 * plane.size() && started_c > 0,
        "crack front: the whole plane cracked (" + std::to_string(points_c) + " points, " +
            std::to_string(started_c) + " started where the corners came apart, " +
            std::to_string(c->n_nodes - model.n_nodes) + " vertices doubled)");
  // The plane runs through the ply, so every corner of it is doubled.
  check(started_c == points_c, "crack front: every point of the plane started, the first facet's too");
  check_relative("crack front: kinetic energy across the three insertions", now.kinetic,
                 before.kinetic, 1e-13);
  ExplicitSolver s3(*c, 1);
  for (unsigned int i = 0; i < 200; ++i)
    s3.step(state);
  check_below("crack front: energy balance 200 steps on", state.energies.balance_fraction(), 5e-3);
}
} // namespace

int
main()
{
  insertion("hexahedron");
  insertion("wedge");
  crack_front();
  return finish();
}
