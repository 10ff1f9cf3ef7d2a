// The face shape functions of the re-pairing path (face_geometry.h face_shape, no
// element library) against deal.II's FE_Q and FE_WedgeP of degree 1 and 2 on the bottom
// face z = 0 of the unit cell: values and both derivatives at scattered points.
#include <plydem/interface/face_geometry.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_wedge_p.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

int
main()
{
  using namespace dealii;
  int failures = 0;
  for (const bool wedge : {false, true})
    for (const unsigned int degree : {1u, 2u})
    {
      std::unique_ptr<FiniteElement<3>> fe;
      if (wedge)
        fe = std::make_unique<FE_WedgeP<3>>(degree);
      else
        fe = std::make_unique<FE_Q<3>>(degree);
      std::vector<unsigned int> nodes;
      std::vector<double> unit;
      for (unsigned int a = 0; a < fe->n_dofs_per_cell(); ++a)
        if (std::abs(fe->get_unit_support_points()[a][2]) < 1e-12)
        {
          nodes.push_back(a);
          unit.push_back(fe->get_unit_support_points()[a][0]);
          unit.push_back(fe->get_unit_support_points()[a][1]);
        }
      const unsigned int n = nodes.size();
      std::vector<double> N(n), dr(n), ds(n);
      double worst = 0;
      for (unsigned int i = 0; i < 7; ++i)
        for (unsigned int j = 0; j < 7; ++j)
        {
          // Points inside and (for re-pairing) a little outside the face.
          const double r = -0.1 + 1.2 * i / 6, s = -0.1 + 1.2 * j / 6;
          if (wedge && r + s > 1.1)
            continue;
          plydem::face_shape(n, unit.data(), degree, wedge, r, s, N.data(), dr.data(), ds.data());
          for (unsigned int b = 0; b < n; ++b)
          {
            const Point<3> q(r, s, 0);
            const Tensor<1, 3> g = fe->shape_grad(nodes[b], q);
            worst = std::max({worst, std::abs(N[b] - fe->shape_value(nodes[b], q)),
                              std::abs(dr[b] - g[0]), std::abs(ds[b] - g[1])});
          }
        }
      const bool ok = worst < 1e-12;
      failures += !ok;
      std::printf("%s: %s degree %u face shape functions and derivatives match deal.II to %.2g "
                  "(tolerance 1e-12, round-off)\n",
                  ok ? "PASS" : "FAIL", wedge ? "wedge" : "hexahedron", degree, worst);
    }
  std::printf("%s\n", failures ? "FAILED" : "OK");
  return failures ? 1 : 0;
}
