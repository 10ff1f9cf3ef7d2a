// The threads split the cells and interface points of one process among them, and each
// piece writes its forces either straight into f or, where it shares nodes with another
// thread's piece, into its thread's buffer, summed after. Every split must give the
// motion of one thread up to the order of the additions at the shared nodes: a piece
// left out, a buffer not cleared or a window too small would be off by the forces
// themselves. Tied and debonding laminates, fully integrated and one-point hexahedra,
// 1 to 5 threads (more than the cores: the split, not the speed, is under test), through
// an impulse that damages part of the interfaces.
#include "test_tools.h"

#include <algorithm>
#include <cmath>
#include <thread>

using namespace plydem;
using namespace plydem::test;

namespace
{
/// u after @p steps steps with @p threads threads (with the cells of the zones between
/// the threads' shares in @p zone_cells).
std::vector<double>
motion(const Model &model,
       const unsigned int threads,
       const unsigned int steps,
       unsigned int *zone_cells = nullptr)
{
  ExplicitSolver solver(model, threads);
  if (zone_cells)
    *zone_cells = solver.zone_cells();
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  for (unsigned int s = 0; s < steps; ++s)
    solver.step(state);
  return state.u;
}

/// Two threads hammering one TwoEndedClaims from its two ends take every index once.
void
check_claims()
{
  for (const unsigned int n : {0u, 1u, 2u, 7u, 1000u})
    for (int round = 0; round < 20; ++round)
    {
      TwoEndedClaims claims;
      claims.reset(n);
      std::vector<int> taken_by(n, -1);
      std::vector<unsigned int> counts(n, 0);
      const auto take = [&](const bool front)
      {
        claims.take_each(front,
                         [&](const unsigned int k)
                         {
                           ++counts[k];
                           taken_by[k] = front ? 0 : 1;
                         });
      };
      std::thread other(take, false);
      take(true);
      other.join();
      // The front taker's indices first, then the back taker's: one cut between.
      bool once = std::all_of(counts.begin(), counts.end(), [](unsigned int c) { return c == 1; });
      for (unsigned int k = 1; k < n; ++k)
        once = once && taken_by[k] >= taken_by[k - 1];
      if (!once || round == 19)
        check(once, "claims of " + std::to_string(n) +
                        " indices from both ends: each taken once, "
                        "the front's before the back's");
      if (!once)
        break;
    }
}

/// The zones' chunks go to whichever thread is ahead; the result must not depend on
/// who took what: repeated 2-thread runs of a laminate large enough to have zones agree
/// to the bit.
void
check_zones_repeat()
{
  const std::string text =
      "subsection Laminate\n set Length x = 12e-3\n set Length y = 10e-3\n set Layup = 0/90/0\n"
      " set Ply thickness = 0.25e-3\n set Material = AS4/PEEK\nend\n"
      "subsection Mesh\n set Cells in x = 24\n set Cells in y = 20\nend\n"
      "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
      "subsection Boundary condition 2\n set Type = velocity\n"
      " set Region = z > 0.75e-3 - 1e-9 && x > 8e-3\n set Value = 20, 10, 40\nend\n";
  const Scene scene = read_scene_from_string(text, "zones");
  const Model model(scene);
  unsigned int zone_cells = 0;
  const std::vector<double> first = motion(model, 2, 100, &zone_cells);
  check(zone_cells > 0, "a 3 x 24 x 20 laminate on two threads has cells in a zone (" +
                            std::to_string(zone_cells) + ")");
  const std::vector<double> one = motion(model, 1, 100);
  double largest = 0, worst = 0;
  for (std::size_t i = 0; i < one.size(); ++i)
  {
    largest = std::max(largest, std::abs(one[i]));
    worst = std::max(worst, std::abs(first[i] - one[i]));
  }
  check_below("zones: largest difference from one thread per largest displacement", worst / largest,
              1e-10);
  bool same = true;
  for (int run = 0; run < 5 && same; ++run)
    same = motion(model, 2, 100) == first;
  check(same, "five more 2-thread runs give the same displacements to the bit");
  // Three threads: the middle one has a zone on either side.
  const std::vector<double> three = motion(model, 3, 100);
  same = true;
  for (int run = 0; run < 3 && same; ++run)
    same = motion(model, 3, 100) == three;
  check(same, "three more 3-thread runs give the same displacements to the bit");
}

void
compare_splits(const std::string &what, const std::string &extra)
{
  // Four plies of 6 x 5 cells pulled up and sideways at one corner: every interface
  // point is loaded, some past the onset.
  const std::string text =
      "subsection Laminate\n set Length x = 3e-3\n set Length y = 2.5e-3\n set Layup = 0/90/90/0\n"
      " set Ply thickness = 0.25e-3\n set Material = AS4/PEEK\nend\n"
      "subsection Mesh\n set Cells in x = 6\n set Cells in y = 5\nend\n"
      "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
      "subsection Boundary condition 2\n set Type = velocity\n"
      " set Region = z > 1e-3 - 1e-9 && x > 2e-3\n set Value = 20, 10, 40\nend\n" +
      extra;
  const Scene scene = read_scene_from_string(text, what);
  const Model model(scene);
  const unsigned int steps = 200;
  const std::vector<double> one = motion(model, 1, steps);
  double largest = 0;
  for (const double v : one)
    largest = std::max(largest, std::abs(v));
  check(largest > 0 && std::isfinite(largest),
        what + ": the laminate moves (" + fmt("%.3g m", largest) + ")");
  for (const unsigned int threads : {2u, 3u, 5u})
  {
    const std::vector<double> other = motion(model, threads, steps);
    double worst = other.size() == one.size() ? 0.0 : 1.0;
    for (std::size_t i = 0; i < std::min(one.size(), other.size()); ++i)
      worst = std::max(worst, std::abs(other[i] - one[i]) / largest);
    // Round-off of the sums at shared nodes, 1e-16 a step, grown over 200 steps: 1e-10
    // of the largest displacement leaves it many orders of magnitude, and any missing
    // force none.
    check_below(what + ": " + std::to_string(threads) +
                    " threads, largest difference from one thread per largest displacement",
                worst, 1e-10);
  }
}
/// Debonded plies pressed together and slid past each other (the scene of the test
/// sliding_interface, shorter): points re-pair between the passes, from the
/// displacements of the faces their interface reaches, which no thread updates in the
/// forces pass. The re-pairings and the motion must be those of one thread.
void
check_sliding()
{
  const std::string text =
      debonded_plies(" set Cells in x = 10\n set Cells in y = 2\n set Ply cells in x = 10, 7\n") +
      "subsection Boundary condition 1\n set Type = fixed\n set Region = z < 1e-9\nend\n"
      "subsection Boundary condition 2\n set Type = velocity\n set Region = z > 2e-3 - 1e-9\n"
      " set Components = x\n set Value = 10, 0, 0\nend\n"
      "subsection Load 1\n set Type = pressure\n set Region = z > 2e-3 - 1e-9\n"
      " set Pressure = 1e6\nend\n"
      "subsection Time\n set Damping = 1e5\nend\n";
  const Scene scene = read_scene_from_string(text, "sliding plies");
  const Model model(scene);
  const auto run = [&](const unsigned int threads, unsigned long &repaired)
  {
    ExplicitSolver solver(model, threads);
    State state = initial_state(model, 0.9 * model.stable_step.combined);
    // 0.25 mm of sliding: the first re-pairings (the meshes do not match). Later, a few
    // chattering points grow the round-off by orders of magnitude (1e-8 of the largest
    // displacement at 50 us, 1e-4 at 100 us, the same growth as between any two orders
    // of the sums): the motion of this scene cannot be compared to round-off beyond.
    while (state.time < 2.5e-5)
      solver.step(state);
    repaired = state.n_repaired;
    return state.u;
  };
  unsigned long repaired_one = 0;
  const std::vector<double> one = run(1, repaired_one);
  check(repaired_one >= 20, "sliding plies: points re-pair (" + std::to_string(repaired_one) + ")");
  double largest = 0;
  for (const double x : one)
    largest = std::max(largest, std::abs(x));
  for (const unsigned int threads : {2u, 3u})
  {
    unsigned long repaired = 0;
    const std::vector<double> other = run(threads, repaired);
    double worst = 0;
    for (std::size_t i = 0; i < one.size(); ++i)
      worst = std::max(worst, std::abs(other[i] - one[i]) / largest);
    check(repaired == repaired_one, "sliding plies, " + std::to_string(threads) +
                                        " threads: as many re-pairings as one thread (" +
                                        std::to_string(repaired) + ")");
    check_below("sliding plies, " + std::to_string(threads) +
                    " threads: largest difference from one thread per largest displacement",
                worst, 1e-10);
  }
}
} // namespace

int
main()
{
  check_sliding();
  check_claims();
  check_zones_repeat();
  compare_splits("tied plies", "");
  const std::string debonding =
      "subsection Interfaces\n set Law = mi-crisfield\n set Normal strength = 20e6\n"
      " set Shear strength = 30e6\n set Mode I fracture energy = 200\n"
      " set Mode II fracture energy = 400\n set Normal stiffness = 1e15\n"
      " set Friction coefficient = 0.3\nend\n";
  compare_splits("debonding plies", debonding);
  compare_splits("debonding plies, one-point hexahedra",
                 debonding + "subsection Mesh\n set Integration = reduced\nend\n");
  return finish();
}
