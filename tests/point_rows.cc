// The interface kernel reads a point's shape values, tangents and weight from a row that
// points with the same share (InterfacePoints::rows). The rows must hold every point's own
// arrays bit for bit: at the pairing, where points of a uniform mesh share a few rows
// (their tangents and weights differ only by the round-off of the coordinates, which the
// sharing removes within 1e-12) and points of a distorted mesh keep their own; after a
// point's arrays change (a re-pairing), when that point gets a row of its own and the
// others keep theirs; and a pairing without rows is refused, not evaluated (inside a
// step on two threads too).
#include "test_tools.h"

#include <cmath>
#include <stdexcept>

using namespace plydem;
using namespace plydem::test;

namespace
{
const InterfacePoints &
points_of(const Model &model)
{
  return model.interfaces[0].paired.points;
}

std::string
laminate(const std::string &mesh)
{
  return "subsection Laminate\n set Length x = 4e-3\n set Length y = 3e-3\n set Layup = 0/90\n"
         " set Ply thickness = 0.25e-3\n set Material = AS4/PEEK\nend\n"
         "subsection Mesh\n set Cells in x = 16\n set Cells in y = 12\n" +
         mesh +
         "end\n"
         "subsection Interfaces\n set Law = mi-crisfield\n set Normal strength = 80e6\n"
         " set Shear strength = 100e6\n set Mode I fracture energy = 969\n"
         " set Mode II fracture energy = 1719\nend\n";
}

/// Uniform and distorted meshes, nodal and Gauss points: how many rows at the pairing.
void
rows_at_pairing()
{
  struct Case
  {
    std::string what, mesh;
    bool uniform;
  };
  for (const Case &c : {Case{"uniform, nodal", "", true}, Case{"uniform, Gauss points", "", true},
                        Case{"uniform, degree 2", " set Polynomial degree = 2\n", true},
                        Case{"distorted", " set Random distortion = 0.2\n", false}})
  {
    std::string text = laminate(c.mesh);
    if (c.what.find("Gauss") != std::string::npos)
      text += "subsection Interfaces\n set Quadrature = gauss\nend\n";
    // The model keeps a reference to its scene.
    const Scene scene = read_scene_from_string(text, c.what);
    const Model model(scene);
    const InterfacePoints &ip = points_of(model);
    std::printf("%s: %u points, %u rows\n", c.what.c_str(), ip.n_points, ip.shared_rows);
    check(rows_match(ip), c.what + ": every point's row holds its arrays");
    // A uniform mesh: interior, edges and corners, each with the few ways a point sits
    // on its faces, 3 x 3 classes times at most 4 (nodal) or the face's points (Gauss).
    if (c.uniform)
      check(ip.shared_rows <= 9 * 9, c.what + fmt(": %u rows for a uniform mesh", ip.shared_rows));
    else
      // Distorted: every point's geometry differs by far more than the tolerance.
      check(ip.shared_rows > ip.n_points * 0.9,
            c.what +
                fmt(": %u rows for %u points of a distorted mesh", ip.shared_rows, ip.n_points));
  }
}

/// Tangents 1e-14 apart share a row and take its values; 1e-9 apart they do not.
void
tolerance()
{
  // The model keeps a reference to its scene.
  const Scene scene = read_scene_from_string(laminate(""), "tolerance");
  const Model model(scene);
  for (const double relative : {1e-14, 1e-9})
  {
    InterfacePoints ip = points_of(model);
    const unsigned int p = ip.n_points / 2, q = ip.row_of[p];
    const double before = ip.tangent_r[3 * p];
    ip.tangent_r[3 * p] *= 1 + relative;
    const double moved = ip.tangent_r[3 * p];
    share_rows(ip, row_tolerance);
    const bool shared = ip.row_of[p] == q;
    const std::string what = fmt("a tangent %.0e off its row's: ", relative);
    check(rows_match(ip), what + "rows hold the arrays");
    if (relative < row_tolerance)
      check(shared && ip.tangent_r[3 * p] == before, what + "shares the row, with its value");
    else
      check(!shared && ip.tangent_r[3 * p] == moved, what + "a row of its own, value kept");
  }
}

/// A re-paired point's row: its own, overwritten when it re-pairs again; the kernel
/// then gives what rows made afresh from the arrays give.
void
changed_point()
{
  // The model keeps a reference to its scene.
  const Scene scene = read_scene_from_string(laminate(""), "changed point");
  const Model model(scene);
  InterfacePoints ip = points_of(model);
  const unsigned int p = 7, nm = ip.master_per_point, shared = ip.shared_rows;
  const unsigned int neighbour_row = ip.row_of[p + 1];
  std::vector<double> u(3 * model.n_nodes);
  for (std::size_t i = 0; i < u.size(); ++i)
    u[i] = 1e-6 * std::sin(0.37 * i);
  for (const double shift : {0.1, 0.2})
  {
    // The partner point moved along r: other shape values, the same tangents.
    ip.master_values[p * nm] -= shift;
    ip.master_values[p * nm + 1] += shift;
    share_row(ip, p);
    check(rows_match(ip), fmt("re-paired by %.1f: rows hold the arrays", shift));
    check(ip.row_of[p] == shared, fmt("re-paired by %.1f: the point has a row of its own", shift));
    check(ip.rows.size() / PointRow(ip.slave_per_point, nm, ip.slave_face_per_point).width ==
              shared + 1,
          fmt("re-paired by %.1f: one row more than at the pairing", shift));
    check(ip.row_of[p + 1] == neighbour_row, "the other points keep their rows");
    InterfacePoints fresh = ip;
    share_rows(fresh);
    const CohesiveState intact;
    const auto a = interface_point_state(ip, model.interfaces[0].cohesive, intact, p, u.data());
    const auto b = interface_point_state(fresh, model.interfaces[0].cohesive, intact, p, u.data());
    bool same = true;
    for (unsigned int i = 0; i < 3; ++i)
      same = same && a.gap[i] == b.gap[i] && a.traction[i] == b.traction[i];
    check(same, fmt("re-paired by %.1f: the point's gap and traction as from fresh rows", shift));
  }
}

/// No rows (arrays of the wrong sizes): the kernel refuses the points.
void
refused()
{
  // The model keeps a reference to its scene.
  const Scene scene = read_scene_from_string(laminate(""), "refused");
  const Model model(scene);
  InterfacePoints ip = points_of(model);
  ip.weight.pop_back();
  share_rows(ip);
  check(ip.row_of.empty() && ip.rows.empty(), "arrays of the wrong sizes: no rows");
  std::vector<double> u(3 * model.n_nodes), f(u.size());
  bool thrown = false;
  try
  {
    add_interface_forces(ip, TiedLaw{1e14, 1e14}, 0, ip.n_points, u.data(), f.data());
  }
  catch (const std::logic_error &)
  {
    thrown = true;
  }
  check(thrown, "the kernel refuses points without rows");
  // The same inside a step on two threads: the error reaches the caller, whichever
  // thread met it, instead of ending the process.
  ExplicitSolver solver(model, 2);
  State state = initial_state(model, 0.9 * model.stable_step.combined);
  state.interfaces[0].pairing.row_of.clear();
  thrown = false;
  try
  {
    solver.step(state);
  }
  catch (const std::logic_error &)
  {
    thrown = true;
  }
  check(thrown, "a step on two threads refuses points without rows, on the calling thread");
}
} // namespace

int
main()
{
  rows_at_pairing();
  tolerance();
  changed_point();
  refused();
  return finish();
}
