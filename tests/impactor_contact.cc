// The rigid impactor (solver/impactor.h). Its penetration is a distance: Lipschitz 1
// and continuous over the whole nose (hemisphere to shank, flat bottom to side, the
// cylinder's round side to its ends), and the push-out direction is minus its gradient,
// so the contact force is the gradient of the potential k A p^2 / 2 (checked by finite
// differences at random points). A free [0/90] plate struck by each shape: the
// impactor's z-momentum lost is the plate's gained, every step, to relative 1e-12
// (round-off over a few hundred steps), and the energy balance holds. A crack through
// the top ply adds its faces to the surfaces the impactor can touch.
#include "crack_tools.h"
#include "test_tools.h"

#include <plydem/solver/impactor.h>

#include <random>

using namespace plydem;
using namespace plydem::test;

namespace
{
ImpactorSpec
spec_of(const ImpactorSpec::Shape shape)
{
  ImpactorSpec s;
  s.shape = shape;
  s.radius = 0.004;
  s.length = 0.006;
  s.along_x = false;
  s.axis = {{0.005, 0.004}};
  s.mass = 1e-4; // below the plate's 2.5e-4 kg: it bounces off
  s.velocity = 10;
  return s;
}

const char *
name_of(const ImpactorSpec::Shape shape)
{
  return shape == ImpactorSpec::Shape::hemisphere ? "hemisphere"
         : shape == ImpactorSpec::Shape::flat     ? "flat"
                                                  : "cylinder";
}

/// Distance-like: |p(x) - p(y)| <= |x - y|, and grad p = -n where p > 0 (away from the
/// ridges where two parts meet, which a random point hits with probability zero).
void
geometry(const ImpactorSpec::Shape shape)
{
  const ImpactorSpec s = spec_of(shape);
  const double tip = 0.001;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> box(-1.2, 1.2);
  double lipschitz = 0, gradient = 0;
  unsigned int inside = 0;
  for (unsigned int i = 0; i < 20000; ++i)
  {
    const double x[3] = {s.axis[0] + box(random) * 0.004, s.axis[1] + box(random) * 0.004,
                         tip + (box(random) + 1.2) * 0.004};
    const double e = 1e-9;
    double n[3], m[3];
    const double p = impactor_penetration(s, tip, x, n);
    for (unsigned int d = 0; d < 3; ++d)
    {
      // Central differences: their error (e / r)^2 stays small even near the axis.
      double y[3] = {x[0], x[1], x[2]}, z[3] = {x[0], x[1], x[2]};
      y[d] += e;
      z[d] -= e;
      const double q = impactor_penetration(s, tip, y, m), r = impactor_penetration(s, tip, z, m);
      lipschitz = std::max(lipschitz, std::abs(q - p) / e);
      if (p > 10 * e && q > 10 * e && r > 10 * e)
        gradient = std::max(gradient, std::abs((q - r) / (2 * e) + n[d]));
    }
    inside += p > 0;
  }
  check(inside > 1000, std::string(name_of(shape)) + ": " + std::to_string(inside) +
                           " of 20000 random points inside");
  // Finite differences of a distance of slope 1 at h = 1e-9 m: round-off 1e-16 * 4e-3 / 1e-9.
  check_below(std::string(name_of(shape)) + ": largest |dp/dx| (a distance: <= 1)", lipschitz,
              1 + 1e-5);
  check_below(std::string(name_of(shape)) + ": largest |dp/dx + n| (n = -grad p)", gradient, 1e-5);
}

std::string
plate(const ImpactorSpec::Shape shape)
{
  const ImpactorSpec s = spec_of(shape);
  return std::string("subsection Laminate\n set Length x = 0.01\n set Length y = 0.008\n") +
         " set Layup = 0/90\n set Ply thickness = 1e-3\n set Material = T300/976\nend\n"
         "subsection Mesh\n set Cells in x = 10\n set Cells in y = 8\n"
         " set Cells per ply thickness = 2\nend\n"
         "subsection Fracture\n set Plies = false, true\n set Matrix mode I fracture energy = 200\n"
         " set Matrix mode II fracture energy = 1000\n set Fibre fracture energy = 40000\nend\n"
         "subsection Impactor\n set Shape = " + name_of(shape) + "\n set Radius = " +
         std::to_string(s.radius) + "\n set Length = " + std::to_string(s.length) +
         "\n set Cylinder axis = y\n set Position = 0.005, 0.004\n set Mass = " +
         std::to_string(s.mass) + "\n set Velocity = " + std::to_string(s.velocity) +
         "\n set Penalty factor = 3\nend\n";
}

/// z-momentum of the plies and the impactor.
std::pair<double, double>
momenta(const Model &m, const State &s)
{
  return {moments(m, s).momentum[2], m.impactor->spec.mass * s.impactor.velocity};
}

void
exchange(const ImpactorSpec::Shape shape)
{
  const Scene scene = read_scene_from_string(plate(shape), std::string("plate ") + name_of(shape));
  const Model model(scene);
  ExplicitSolver solver(model, 1);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const double p0 = momenta(model, state).second;
  double worst = 0, peak = 0, largest_balance = 0;
  unsigned int steps = 0, apart = 0;
  // Through the whole contact: until the striker has bounced and stayed clear for a
  // hundred steps (a light striker on a free plate: it touches, the plate flexes, it
  // may touch again).
  while (steps < 50000 && apart < 100)
  {
    const bool clear = state.impactor.first_contact >= 0 && state.impactor.contact_nodes == 0 &&
                       state.impactor.velocity > 0;
    apart = clear ? apart + 1 : 0;
    solver.step(state);
    const auto [plate_p, impactor_p] = momenta(model, state);
    worst = std::max(worst, std::abs(plate_p + impactor_p - p0) / std::abs(p0));
    peak = std::max(peak, state.impactor.force);
    largest_balance = std::max(largest_balance, state.energies.balance_fraction());
    ++steps;
  }
  const std::string n = name_of(shape);
  check(apart == 100 && peak > 0,
        n + ": struck and left after " + std::to_string(steps) + " steps, peak force " +
            fmt("%.4g N", peak));
  check_below(n + ": |plate + impactor z-momentum - initial| / initial, largest over the steps",
              worst, 1e-12);
  check_below(n + ": largest energy balance error over the steps (fraction of the largest "
                  "energy)",
              largest_balance, 5e-3);
  const double rebound = state.impactor.velocity / scene.impactor.velocity;
  check(rebound > 0 && rebound < 1, n + ": it rebounds slower than it came (" +
                                        fmt("%.4g of the impact speed", rebound) + ")");
}

/// A crack across the top ply under the nose: its faces become outer faces.
void
crack_faces()
{
  const Scene scene =
      read_scene_from_string(plate(ImpactorSpec::Shape::hemisphere), "plate with a crack");
  const Model model(scene);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  const std::vector<CrackedFacet> facets = plane_facets(model, 1, 0, 0.005, CrackKind::matrix);
  CrackInsertion cracks(model);
  const auto step = [](const Model &m) { return 0.9 * m.stable_step.combined; };
  const std::unique_ptr<Model> after = cracks.insert(model, state, facets, step);
  // 9 x 3 vertices of the crack plane in the top ply (8 cells in y, 2 through),
  // doubled, all on the new faces; the old ones were inside the ply.
  const std::size_t before = model.impactor->nodes.size(), now = after->impactor->nodes.size();
  std::size_t on_plane = 0;
  for (const unsigned int n : after->impactor->nodes)
    on_plane += std::abs(after->X[3 * n] - 0.005) < 1e-12 && after->X[3 * n + 2] > 1e-3 + 1e-12;
  check(now > before && on_plane >= 2 * 9 * 2,
        "crack faces: " + std::to_string(before) + " -> " + std::to_string(now) +
            " nodes the impactor may touch, " + std::to_string(on_plane) +
            " on the crack plane above the ply interface");
}
} // namespace

int
main()
{
  for (const auto shape : {ImpactorSpec::Shape::hemisphere, ImpactorSpec::Shape::flat,
                           ImpactorSpec::Shape::cylinder})
    geometry(shape);
  for (const auto shape : {ImpactorSpec::Shape::hemisphere, ImpactorSpec::Shape::flat,
                           ImpactorSpec::Shape::cylinder})
    exchange(shape);
  crack_faces();
  return finish();
}
