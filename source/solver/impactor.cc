#include <plydem/solver/impactor.h>

#include <cmath>

namespace plydem
{
namespace
{
/// A ball of radius R about @p c: penetration R - |x - c| along (x - c) / |x - c|.
double
into_ball(const double *c, const double R, const double *x, double *n)
{
  const double d[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
  const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (r >= R)
    return 0;
  if (r > 1e-12 * R)
    for (unsigned int i = 0; i < 3; ++i)
      n[i] = d[i] / r;
  else
  {
    n[0] = n[1] = 0;
    n[2] = -1;
  }
  return R - r;
}

/// Inside a vertical cylinder of radius R about the axis (a0, a1): R - r, outwards.
double
into_side(const double *axis, const double R, const double *x, double *n)
{
  const double dx = x[0] - axis[0], dy = x[1] - axis[1];
  const double r = std::hypot(dx, dy);
  if (r >= R)
    return 0;
  if (r > 1e-12 * R)
  {
    n[0] = dx / r;
    n[1] = dy / r;
  }
  else
    n[0] = 1, n[1] = 0;
  n[2] = 0;
  return R - r;
}

/// A vertical cylinder of radius R about the axis (a0, a1) above z = bottom: the
/// penetration through the nearer of its bottom (down) and its side (outwards).
double
into_flat(const double *axis, const double R, const double bottom, const double *x, double *n)
{
  const double dx = x[0] - axis[0], dy = x[1] - axis[1];
  const double r = std::hypot(dx, dy);
  const double through_bottom = x[2] - bottom, through_side = R - r;
  if (through_bottom <= 0 || through_side <= 0)
    return 0;
  if (through_bottom <= through_side || r <= 1e-12 * R)
  {
    n[0] = n[1] = 0;
    n[2] = -1;
    return through_bottom;
  }
  n[0] = dx / r;
  n[1] = dy / r;
  n[2] = 0;
  return through_side;
}
} // namespace

double
impactor_penetration(const ImpactorSpec &s, const double tip_z, const double *x, double *n)
{
  const double R = s.radius;
  switch (s.shape)
  {
    case ImpactorSpec::Shape::hemisphere:
    {
      // Below the centre the nose is a ball; above it the shank, a cylinder of radius R
      // (the penetration is continuous across z = centre).
      const double c[3] = {s.axis[0], s.axis[1], tip_z + R};
      if (x[2] <= c[2])
        return into_ball(c, R, x, n);
      return into_side(s.axis.data(), R, x, n);
    }
    case ImpactorSpec::Shape::flat:
      return into_flat(s.axis.data(), R, tip_z, x, n);
    case ImpactorSpec::Shape::cylinder:
    {
      // A disc in the plane normal to the axis, within its length; out through the
      // nearer of the round side and the flat end (continuous, like the flat nose).
      const unsigned int along = s.along_x ? 0 : 1;
      const double offset = x[along] - s.axis[along];
      const double through_end = 0.5 * s.length - std::abs(offset);
      double c[3] = {s.axis[0], s.axis[1], tip_z + R};
      c[along] = x[along];
      const double through_side = into_ball(c, R, x, n);
      if (through_end <= 0 || through_side <= 0)
        return 0;
      if (through_side <= through_end)
        return through_side;
      n[0] = n[1] = n[2] = 0;
      n[along] = offset >= 0 ? 1 : -1;
      return through_end;
    }
    case ImpactorSpec::Shape::none:
      break;
  }
  return 0;
}

bool
in_footprint(const ImpactorSpec &s, const double *x, const double margin)
{
  const double dx = x[0] - s.axis[0], dy = x[1] - s.axis[1];
  if (s.shape == ImpactorSpec::Shape::cylinder)
  {
    const double along = s.along_x ? dx : dy, across = s.along_x ? dy : dx;
    return std::abs(along) <= 0.5 * s.length + margin && std::abs(across) <= s.radius + margin;
  }
  return std::hypot(dx, dy) <= s.radius + margin;
}

ContactTotals
add_impactor_forces(const ImpactorContact &contact,
                    const double tip_z,
                    const double *X,
                    const double *u,
                    double *force,
                    const unsigned char *skip,
                    double *each)
{
  ContactTotals t;
  const std::size_t n_nodes = contact.nodes.size();
  for (std::size_t k = 0; k < n_nodes; ++k)
  {
    if (skip != nullptr && skip[k] != 0)
      continue;
    const std::size_t i = 3 * static_cast<std::size_t>(contact.nodes[k]);
    const double x[3] = {X[i] + u[i], X[i + 1] + u[i + 1], X[i + 2] + u[i + 2]};
    double n[3];
    const double p = impactor_penetration(contact.spec, tip_z, x, n);
    if (each != nullptr)
      each[3 * k] = each[3 * k + 1] = each[3 * k + 2] = 0;
    if (p <= 0)
      continue;
    const double kp = contact.stiffness[k] * p;
    for (unsigned int d = 0; d < 3; ++d)
      force[i + d] -= kp * n[d];
    t.force_z -= kp * n[2];
    t.energy += 0.5 * kp * p;
    ++t.nodes;
    if (each != nullptr)
    {
      each[3 * k] = kp * n[2];
      each[3 * k + 1] = 0.5 * kp * p;
      each[3 * k + 2] = 1; // in contact
    }
  }
  return t;
}

ContactTotals
sum_impactor_contact(const std::vector<double> &each)
{
  // The order and operations of add_impactor_forces(): the same sums on any rank count.
  ContactTotals t;
  for (std::size_t k = 0; 3 * k < each.size(); ++k)
    if (each[3 * k + 2] > 0)
    {
      t.force_z -= each[3 * k];
      t.energy += each[3 * k + 1];
      ++t.nodes;
    }
  return t;
}
} // namespace plydem
