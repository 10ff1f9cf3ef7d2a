// The projected delamination area (io/impact_measures.h): the union over the ply
// interfaces of the debonded points' tributary squares, on a raster. On a [0/90/0/90]
// plate of 20 x 20 cells (0.5 mm) a block of debonded points in one interface covers
// its debonded area, two overlapping blocks in two interfaces cover their union, the
// same block in the interface between two 15-cell plies (points 0.667 mm apart, up to
// 5.333 mm) and in the 20-cell one (up to 5.25 mm) covers the larger of the two; each to
// within the raster: a bin (an eighth of the corner points' half side,
// 0.5 mm / (2 sqrt 2 x 8) = 0.022 mm) along the outline. Nothing debonded covers nothing.
// On a graded mesh (cells elongated near the edges) a block covers its debonded area too.
#include "test_tools.h"

#include <plydem/io/impact_measures.h>
#include <plydem/io/output.h>

using namespace plydem;
using namespace plydem::test;

namespace
{
const std::string scene_text =
    "subsection Laminate\n set Length x = 0.01\n set Length y = 0.01\n set Layup = 0/90/0/90\n"
    " set Ply thickness = 0.25e-3\n set Material = AS4/PEEK\nend\n"
    "subsection Mesh\n set Ply cells in x = 20, 20, 15, 15\n set Ply cells in y = 20, 20, 15, 15\nend\n"
    "subsection Interfaces\n set Law = benzeggagh-kenane\n set Normal strength = 48e6\n"
    " set Shear strength = 64e6\n set Mode I fracture energy = 969\n"
    " set Mode II fracture energy = 1719\nend\n";

/// Debonds the points of interface @p k inside [lo, hi]^2 (reference positions).
void
debond(const Model &m, State &s, const unsigned int k, const double lo, const double hi)
{
  const InterfacePoints &ip = m.interfaces[k].paired.points;
  for (unsigned int p = 0; p < ip.n_points; ++p)
  {
    double x = 0, y = 0;
    for (unsigned int a = 0; a < ip.slave_per_point; ++a)
    {
      const unsigned int n = ip.slave_nodes[p * ip.slave_per_point + a];
      x += ip.slave_values[p * ip.slave_per_point + a] * m.X[3 * n];
      y += ip.slave_values[p * ip.slave_per_point + a] * m.X[3 * n + 1];
    }
    if (x > lo - 1e-12 && x < hi + 1e-12 && y > lo - 1e-12 && y < hi + 1e-12)
      s.interfaces[k].points[p].debonded = true;
  }
}
} // namespace

int
main()
{
  const Scene scene = read_scene_from_string(scene_text, "projected delamination");
  const Model model(scene);
  State s = initial_state(model, 1e-9);
  check(projected_delamination_area(model, s) == 0, "nothing debonded: no projected area");
  debond(model, s, 0, 0, 0.005);
  const double one = interface_totals(model, s, 0)[0];
  // Nodes at 0, 0.5, ..., 5 mm: squares up to 5.25 mm.
  const double bin = 0.5e-3 / (2 * std::sqrt(2.0) * 8);
  // The raster's error: at most a bin along the outline.
  const auto raster = [&](const double perimeter, const double area) { return perimeter * bin / area; };
  check_relative("one block: projected area = its debonded area", projected_delamination_area(model, s),
                 one, raster(4 * 5.25e-3, one));
  check_relative("one block: 5.25 mm squared", one, 5.25e-3 * 5.25e-3, 1e-12);
  debond(model, s, 1, 0.003, 0.008);
  // [0, 5.25]^2 and [2.75, 8.25]^2.
  const double both = 5.25e-3 * 5.25e-3 + 5.5e-3 * 5.5e-3 - 2.5e-3 * 2.5e-3;
  check_relative("two overlapping blocks: their union", projected_delamination_area(model, s), both,
                 raster(4 * 8.25e-3, both));
  State t = initial_state(model, 1e-9);
  debond(model, t, 0, 0, 0.005);
  debond(model, t, 2, 0, 0.005);
  const double a0 = interface_totals(model, t, 0)[0], a2 = interface_totals(model, t, 2)[0];
  // Interface 3 joins the two 15-cell plies: its points are 0.667 mm apart.
  const double u = projected_delamination_area(model, t), larger = std::max(a0, a2);
  std::printf("non-matching: %.6g and %.6g mm^2 debonded, %.6g mm^2 projected\n", 1e6 * a0,
              1e6 * a2, 1e6 * u);
  check_below("the same block on a non-matching interface: |union - larger| / larger",
              std::abs(u - larger) / larger, raster(4 * 5.25e-3, larger));
  // A graded mesh (cells from 0.11 mm at the origin to 0.8 mm, elongated near the
  // edges): each point's share of its faces, not a square, so the union of one
  // interface's block is its debonded area (squares of the points' areas overlapped by
  // 18 % on the quick-start plate).
  {
    const Scene g = read_scene_from_string(
        scene_text + "subsection Mesh\n set Grading = point\n set Grading point = 0, 0\n"
                     " set Grading exponent = 1.5\nend\n",
        "graded");
    const Model gm(g);
    State gs = initial_state(gm, 1e-9);
    debond(gm, gs, 0, 0, 0.005);
    const double debonded = interface_totals(gm, gs, 0)[0];
    const double first = 0.01 * std::pow(1.0 / 20, 1.5), gbin = first / (2 * std::sqrt(2.0) * 8);
    check_relative("graded mesh: projected area = the block's debonded area",
                   projected_delamination_area(gm, gs), debonded,
                   4 * std::sqrt(debonded) * gbin / debonded);
  }
  return finish();
}
