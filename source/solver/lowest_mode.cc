#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/lowest_mode.h>
#include <plydem/solver/model.h>
#include <plydem/solver/state.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace plydem
{
namespace
{
/// y = M^-1/2 K M^-1/2 x on the free degrees of freedom: K u from the internal forces
/// of a small displacement u (the kernel is total-Lagrangian, so the force is linear in
/// u to round-off at this size), less those at u = 0.
class ScaledStiffness
{
public:
  ScaledStiffness(const Model &model, ExplicitSolver &solver)
      : solver(solver), base(initial_state(model, 1.0)), n(3 * model.n_nodes),
        inv_sqrt_m(n, 0.0), f0(n, 0.0), f(n, 0.0)
  {
    for (std::size_t i = 0; i < n; ++i)
      inv_sqrt_m[i] = 1 / std::sqrt(model.mass[i / 3]);
    for (const Constraint &c : model.constraints)
      inv_sqrt_m[c.dof] = 0;
    std::fill(base.u.begin(), base.u.end(), 0.0);
    // Pre-cracked points stay open in a quasi-static opening: no contact (which would
    // also make the operator piecewise linear).
    for (InterfaceState &is : base.interfaces)
      for (CohesiveState &p : is.points)
        p.past_edge = p.past_edge || p.debonded;
    State s = base;
    solver.compute_forces(s, f0);
    // A displacement of 1e-10 of the model's size: far below any strength and above
    // the round-off of the forces.
    double lo = 1e300, hi = -1e300;
    for (const double x : model.X)
      lo = std::min(lo, x), hi = std::max(hi, x);
    amplitude = 1e-10 * std::max(hi - lo, 1e-6);
  }

  std::size_t
  size() const
  {
    return n;
  }
  bool
  free(const std::size_t i) const
  {
    return inv_sqrt_m[i] > 0;
  }

  /// M^-1/2 times the forces on the free dofs of the driven constraints' pattern
  /// (each at its value): what the loading excites; zero without driven constraints.
  std::vector<double>
  driven_load(const Model &model)
  {
    State s = base;
    double largest = 0;
    for (const Constraint &c : model.constraints)
      if (c.kind != Constraint::Kind::zero)
        largest = std::max(largest, std::abs(c.value));
    std::vector<double> y(n, 0.0);
    if (!(largest > 0))
      return y;
    for (const Constraint &c : model.constraints)
      if (c.kind != Constraint::Kind::zero)
        s.u[c.dof] = amplitude * c.value / largest;
    solver.compute_forces(s, f);
    for (std::size_t i = 0; i < n; ++i)
      y[i] = -(f[i] - f0[i]) * inv_sqrt_m[i];
    return y;
  }

  void
  apply(const std::vector<double> &x, std::vector<double> &y)
  {
    double largest = 0;
    for (std::size_t i = 0; i < n; ++i)
      largest = std::max(largest, std::abs(x[i] * inv_sqrt_m[i]));
    const double scale = largest > 0 ? amplitude / largest : 0;
    State s = base;
    for (std::size_t i = 0; i < n; ++i)
      s.u[i] = scale * x[i] * inv_sqrt_m[i];
    solver.compute_forces(s, f);
    for (std::size_t i = 0; i < n; ++i)
      y[i] = scale > 0 ? (f[i] - f0[i]) / scale * inv_sqrt_m[i] : 0;
  }

private:
  ExplicitSolver &solver;
  State base;
  const std::size_t n;
  std::vector<double> inv_sqrt_m, f0, f;
  double amplitude = 0;
};

/// Sturm count: eigenvalues of the symmetric tridiagonal (a, b) below @p x.
unsigned int
count_below(const std::vector<double> &a, const std::vector<double> &b, const double x)
{
  unsigned int count = 0;
  double d = 1;
  for (std::size_t k = 0; k < a.size(); ++k)
  {
    const double off = k > 0 ? b[k - 1] * b[k - 1] : 0;
    d = a[k] - x - (k > 0 ? off / d : 0);
    if (d == 0)
      d = 1e-300;
    if (d < 0)
      ++count;
  }
  return count;
}

/// The smallest eigenvalue of the tridiagonal (a, b) by bisection, and the last
/// component of its unit eigenvector by two inverse iterations (Thomas algorithm).
std::pair<double, double>
smallest_ritz(const std::vector<double> &a, const std::vector<double> &b)
{
  const std::size_t m = a.size();
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < m; ++k)
  {
    const double r = (k > 0 ? std::abs(b[k - 1]) : 0) + (k + 1 < m ? std::abs(b[k]) : 0);
    lo = std::min(lo, a[k] - r), hi = std::max(hi, a[k] + r);
  }
  for (int it = 0; it < 200 && hi - lo > 1e-14 * std::max(std::abs(lo), std::abs(hi)); ++it)
  {
    const double mid = 0.5 * (lo + hi);
    (count_below(a, b, mid) >= 1 ? hi : lo) = mid;
  }
  const double theta = 0.5 * (lo + hi);
  const double shift = theta - 1e-10 * std::max(std::abs(theta), 1e-300) - 1e-300;
  std::vector<double> y(m, 1.0), c(m), d(m);
  for (int it = 0; it < 2; ++it)
  {
    // (T - shift) z = y; then y = z / |z|.
    double denom = a[0] - shift;
    c[0] = m > 1 ? b[0] / denom : 0;
    d[0] = y[0] / denom;
    for (std::size_t k = 1; k < m; ++k)
    {
      denom = a[k] - shift - b[k - 1] * c[k - 1];
      c[k] = k + 1 < m ? b[k] / denom : 0;
      d[k] = (y[k] - b[k - 1] * d[k - 1]) / denom;
    }
    for (std::size_t k = m; k-- > 0;)
      y[k] = d[k] - (k + 1 < m ? c[k] * y[k + 1] : 0);
    double norm = 0;
    for (const double v : y)
      norm += v * v;
    norm = std::sqrt(norm);
    for (double &v : y)
      v /= norm;
  }
  return {theta, y[m - 1]};
}

double
dot(const std::vector<double> &x, const std::vector<double> &y)
{
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    s += x[i] * y[i];
  return s;
}
} // namespace

LowestMode
lowest_mode(const Model &model, const unsigned int max_iterations, const unsigned int threads)
{
  ExplicitSolver solver(model, threads);
  ScaledStiffness op(model, solver);
  const std::size_t n = op.size();
  // Start from what the driven constraints push on: the Krylov space then holds the
  // modes the loading excites (a symmetric opening leaves out the antisymmetric ones).
  // Without driven constraints, a fixed pseudo-random start (the same report each time).
  std::vector<double> q = op.driven_load(model), q_prev(n, 0.0), w(n, 0.0);
  if (!(dot(q, q) > 0))
  {
    std::uint64_t seed = 0x9e3779b97f4a7c15ull;
    for (std::size_t i = 0; i < n; ++i)
    {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      q[i] = op.free(i) ? static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5 : 0;
    }
  }
  const double q_norm = std::sqrt(dot(q, q));
  LowestMode result;
  if (!(q_norm > 0))
    return result;
  for (double &v : q)
    v /= q_norm;
  std::vector<double> alpha, beta;
  double beta_prev = 0, lambda_max = 0;
  for (unsigned int j = 0; j < max_iterations; ++j)
  {
    op.apply(q, w);
    for (std::size_t i = 0; i < n; ++i)
      w[i] -= beta_prev * q_prev[i];
    const double a = dot(q, w);
    for (std::size_t i = 0; i < n; ++i)
      w[i] -= a * q[i];
    // One step of local re-orthogonalisation keeps the three-term recurrence honest
    // for the extreme Ritz values (the others may duplicate; they are not used).
    const double again = dot(q, w);
    for (std::size_t i = 0; i < n; ++i)
      w[i] -= again * q[i];
    const double b = std::sqrt(dot(w, w));
    alpha.push_back(a + again);
    lambda_max = std::max(lambda_max, std::abs(a + again) + b + beta_prev);
    result.iterations = j + 1;
    const bool last = j + 1 == max_iterations || b <= 1e-14 * lambda_max;
    if ((j + 1) % 10 == 0 || last)
    {
      const auto [theta, s_last] = smallest_ritz(alpha, beta);
      result.rigid = theta < 1e-12 * lambda_max;
      result.residual = std::abs(b * s_last) / std::max(std::abs(theta), 1e-300);
      result.frequency = std::sqrt(std::max(theta, 0.0)) / (2 * M_PI);
      // Within 2 % in the eigenvalue: 1 % in the frequency.
      result.converged = !result.rigid && result.residual < 0.02;
      if (result.converged || result.rigid || last)
        break;
    }
    beta.push_back(b);
    beta_prev = b;
    for (std::size_t i = 0; i < n; ++i)
    {
      q_prev[i] = q[i];
      q[i] = w[i] / b;
    }
  }
  return result;
}
} // namespace plydem
