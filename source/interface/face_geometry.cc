#include <plydem/interface/face_geometry.h>

#include <cmath>

namespace plydem
{
void
face_shape(const unsigned int n,
           const double *unit,
           const unsigned int degree,
           const bool triangle,
           const double r,
           const double s,
           double *N,
           double *dN_dr,
           double *dN_ds)
{
  auto near = [](double a, double b) { return std::abs(a - b) < 1e-9; };
  if (!triangle)
  {
    // Tensor product of the 1D Lagrange polynomials through 0, 1 or 0, 1/2, 1.
    const double nodes[3] = {0, degree == 2 ? 0.5 : 1, 1};
    const unsigned int nn = degree == 2 ? 3 : 2;
    auto lagrange = [&](double x, double xb, double &d)
    {
      double v = 1;
      d = 0;
      for (unsigned int m = 0; m < 3; ++m)
      {
        if ((nn == 2 && m == 1) || near(nodes[m], xb))
          continue;
        const double f = (x - nodes[m]) / (xb - nodes[m]);
        d = d * f + v / (xb - nodes[m]);
        v *= f;
      }
      return v;
    };
    for (unsigned int b = 0; b < n; ++b)
    {
      double dr, ds;
      const double lr = lagrange(r, unit[2 * b], dr), ls = lagrange(s, unit[2 * b + 1], ds);
      N[b] = lr * ls;
      dN_dr[b] = dr * ls;
      dN_ds[b] = lr * ds;
    }
    return;
  }
  // Triangles: barycentric coordinates l0 = 1 - r - s, l1 = r, l2 = s.
  const double l[3] = {1 - r - s, r, s}, lr[3] = {-1, 1, 0}, ls[3] = {-1, 0, 1};
  auto vertex = [&](double rb, double sb) { return near(rb, 1) ? 1 : (near(sb, 1) ? 2 : 0); };
  for (unsigned int b = 0; b < n; ++b)
  {
    const double rb = unit[2 * b], sb = unit[2 * b + 1];
    const bool corner = (near(rb, 0) || near(rb, 1)) && (near(sb, 0) || near(sb, 1));
    if (degree == 1 || corner)
    {
      const int i = vertex(rb, sb);
      const double f = degree == 1 ? 1 : 4 * l[i] - 1;
      N[b] = degree == 1 ? l[i] : l[i] * (2 * l[i] - 1);
      dN_dr[b] = f * lr[i];
      dN_ds[b] = f * ls[i];
    }
    else
    {
      // Mid-edge node between vertices i and j.
      const int i = near(sb, 0) ? 0 : (near(rb, 0) ? 0 : 1), j = near(sb, 0) ? 1 : 2;
      N[b] = 4 * l[i] * l[j];
      dN_dr[b] = 4 * (lr[i] * l[j] + l[i] * lr[j]);
      dN_ds[b] = 4 * (ls[i] * l[j] + l[i] * ls[j]);
    }
  }
}

bool
project_on_face(const unsigned int n,
                const double *unit,
                const unsigned int degree,
                const bool triangle,
                const double *xyz,
                const std::array<double, 3> &x,
                double &r,
                double &s,
                double &distance)
{
  double N[9], dNr[9], dNs[9];
  r = s = triangle ? 1.0 / 3 : 0.5;
  const auto residual = [&](double res[3], double dr[3], double ds[3])
  {
    face_shape(n, unit, degree, triangle, r, s, N, dNr, dNs);
    for (unsigned int d = 0; d < 3; ++d)
    {
      res[d] = -x[d];
      dr[d] = ds[d] = 0;
      for (unsigned int b = 0; b < n; ++b)
      {
        res[d] += N[b] * xyz[3 * b + d];
        dr[d] += dNr[b] * xyz[3 * b + d];
        ds[d] += dNs[b] * xyz[3 * b + d];
      }
    }
  };
  const auto dot = [](const double *a, const double *b)
  { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  double res[3], dr[3], ds[3];
  for (unsigned int it = 0; it < 30; ++it)
  {
    residual(res, dr, ds);
    const double a = dot(dr, dr), bb = dot(dr, ds), dd = dot(ds, ds), det = a * dd - bb * bb;
    const double gr = dot(dr, res), gs = dot(ds, res);
    const double du = -(dd * gr - bb * gs) / det, dv = -(-bb * gr + a * gs) / det;
    r += du;
    s += dv;
    if (std::abs(du) + std::abs(dv) < 1e-14)
      break;
  }
  residual(res, dr, ds);
  distance = std::sqrt(dot(res, res));
  const double tol = 1e-9;
  return triangle ? (r >= -tol && s >= -tol && r + s <= 1 + tol)
                  : (r >= -tol && r <= 1 + tol && s >= -tol && s <= 1 + tol);
}
} // namespace plydem
