// The forces of a debonding interface are the gradient of its energy, including the
// rotation of the local frame with the faces (doc/theory.md §4b, "consistent frame
// forces"): for points in states whose law is anisotropic in the frame (a damaged
// point in compression, a debonded point pressed and sticking with a tangential
// separation and an offset from a re-pairing), under large rotations and strains of
// both plies, the nodal forces equal the central finite differences of the energy.
// Without the frame terms the contact and stick tractions miss t . dR^T d and the
// interface creates energy as the faces turn. Hexahedra and wedges, degree 1 and 2,
// nodal and Gauss points, matching and non-matching meshes.
#include "test_tools.h"

#include <plydem/interface/interface_kernel.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace plydem;
using namespace plydem::test;

namespace
{
/// Energy and forces of the whole interface at @p u, from copies of the histories.
double
energy(const InterfacePoints &ip,
       const CohesiveParameters &c,
       const std::vector<CohesiveState> &state,
       const std::vector<double> &u,
       std::vector<double> *force = nullptr)
{
  std::vector<CohesiveState> s = state;
  std::vector<double> f(u.size(), 0.0);
  const InterfaceTotals t =
      add_debonding_interface_forces(ip, c, s.data(), 0, ip.n_points, u.data(), f.data());
  if (force)
    *force = f;
  return t.stored;
}

void
check_gradient(const std::string &cell, unsigned int degree, bool nodal, bool matching)
{
  const std::string text =
      "subsection Laminate\n set Length x = 2e-3\n set Length y = 2e-3\n set Layup = 0/90\n"
      " set Ply thickness = 0.5e-3\n set Material = AS4/PEEK\nend\n"
      "subsection Mesh\n set Cell type = " +
      cell + "\n set Polynomial degree = " + std::to_string(degree) +
      "\n set Cells in x = 2\n set Cells in y = 2\n" +
      (matching ? std::string() : " set Ply cells in x = 2, 3\n") +
      " set Random distortion = 0.2\nend\n"
      "subsection Interfaces\n set Law = benzeggagh-kenane\n set Normal strength = 50e6\n"
      " set Shear strength = 60e6\n set Mode I fracture energy = 969\n"
      " set Mode II fracture energy = 1719\n set Normal stiffness = 1e15\n"
      " set Friction coefficient = 0.5\n set Quadrature = " +
      std::string(nodal ? "nodal" : "gauss") + "\nend\n";
  const Scene scene = read_scene_from_string(text, "interface frame");
  const Model model(scene);
  const auto &mi = model.interfaces[0];
  InterfacePoints ip = mi.paired.points;
  const CohesiveParameters &c = mi.cohesive;
  // A large rotation about (1, 2, 3) / |.| by 0.4 rad, a 1 % strain and a small random
  // field on top; the upper ply pressed down into the lower one and sheared.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  const double axis[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
  const double angle = 0.4, ca = std::cos(angle), sa = std::sin(angle);
  std::vector<double> u(3 * model.n_nodes);
  const unsigned int upper = model.plies[1]->node_offset;
  for (unsigned int n = 0; n < model.n_nodes; ++n)
  {
    double x[3] = {1.01 * model.X[3 * n], 0.995 * model.X[3 * n + 1], model.X[3 * n + 2]};
    if (n >= upper)
    {
      x[2] -= 2e-7;               // penetration: contact
      x[0] += 3e-6 + 1e-4 * x[1]; // shear and a twist between the plies
    }
    // Rodrigues: x cos a + (k x x) sin a + k (k . x)(1 - cos a)
    const double kx = axis[0] * x[0] + axis[1] * x[1] + axis[2] * x[2];
    const double cr[3] = {axis[1] * x[2] - axis[2] * x[1], axis[2] * x[0] - axis[0] * x[2],
                          axis[0] * x[1] - axis[1] * x[0]};
    for (int d = 0; d < 3; ++d)
      u[3 * n + d] =
          x[d] * ca + cr[d] * sa + axis[d] * kx * (1 - ca) - model.X[3 * n + d] + 2e-8 * unit(rng);
  }
  // Histories: alternately damaged (unloading: the damage above the 0.98 that the
  // shear gap of 3 um drives) and debonded with a stored slip well inside the cone and
  // a tangential offset as a re-pairing leaves it, so that the separation carries a
  // lever arm of up to 50 um.
  std::vector<CohesiveState> state(ip.n_points);
  ip.separated = true;
  for (unsigned int p = 0; p < ip.n_points; ++p)
  {
    if (p % 2 == 1)
      for (int d = 1; d < 3; ++d)
        ip.offset[3 * p + d] += 5e-5 * unit(rng);
    const InterfacePointState st = interface_point_state(ip, c, state[p], p, u.data());
    if (p % 2 == 0)
      state[p].damage_driver = 0.99;
    else
    {
      state[p].debonded = true;
      // Stick: the elastic tangential traction at a quarter of mu p.
      const double pressure = std::max(0.0, -c.contact_normal * st.gap[0]);
      for (int k = 0; k < 2; ++k)
        state[p].slip[k] =
            st.gap[1 + k] - 0.25 * c.friction * pressure / c.contact_shear * (k == 0 ? 0.8 : 0.6);
    }
    for (int d = 0; d < 3; ++d)
      state[p].last_gap[d] = st.gap[d];
  }
  std::vector<double> f;
  const double U = energy(ip, c, state, u, &f);
  double fmax = 0, err = 0;
  for (const double v : f)
    fmax = std::max(fmax, std::abs(v));
  const double h = 1e-11;
  for (std::size_t i = 0; i < u.size(); ++i)
  {
    std::vector<double> up = u, um = u;
    up[i] += h;
    um[i] -= h;
    const double fd = (energy(ip, c, state, up) - energy(ip, c, state, um)) / (2 * h);
    err = std::max(err, std::abs(fd - f[i]));
  }
  const std::string name = cell + fmt(", degree %g", degree) + (nodal ? ", nodal" : ", Gauss") +
                           (matching ? ", matching" : ", non-matching");
  check(U > 0 && fmax > 0, name + ": the interface stores energy and carries forces");
  // 1e-6: central differences of step 1e-11 m on gaps of 1e-7 m and lever arms of 5e-5 m.
  check_below(name + ": largest |force - dU/du| / largest force", err / fmax, 1e-6);
}
} // namespace

int
main()
{
  check_gradient("hexahedron", 1, true, true);
  check_gradient("hexahedron", 1, false, false);
  check_gradient("hexahedron", 2, true, false);
  check_gradient("hexahedron", 2, false, true);
  check_gradient("wedge", 1, true, false);
  check_gradient("wedge", 2, false, true);
  return finish();
}
