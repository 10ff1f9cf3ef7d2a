#include <plydem/driver/advisor.h>
#include <plydem/scene/scene.h>
#include <plydem/scene/time_function.h>
#include <plydem/solver/lowest_mode.h>
#include <plydem/solver/model.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

namespace plydem
{
double
quasi_static_lag(const TimeFunction &g, const bool velocity, const double end_time, const double frequency)
{
  // Samples of the motion; for a velocity, its integral by the trapezoidal rule.
  constexpr unsigned int n = 100000;
  const double h = end_time / n, omega = 2 * M_PI * frequency;
  std::vector<double> x(n + 1);
  x[0] = velocity ? 0 : g(0);
  for (unsigned int k = 1; k <= n; ++k)
    x[k] = velocity ? x[k - 1] + 0.5 * h * (g((k - 1) * h) + g(k * h)) : g(k * h);
  double range = 0;
  for (const double v : x)
    range = std::max(range, std::abs(v - x[0]));
  if (!(range > 0) || !(omega > 0))
    return 0;
  // Counted once the motion has passed a tenth of its range: relative to the motion
  // itself there (a response is read where the load is, not at its first micrometre).
  const double from = 0.1 * range;
  // y = x_structure - g: y'' + omega^2 y = -g'', and g'' of a piecewise-linear g is a
  // sum of kinks, each a jump of y' by minus the change of slope. The structure starts
  // at rest; between kinks y turns through omega h exactly.
  const double c = std::cos(omega * h), s = std::sin(omega * h);
  double y = 0, dy = 0, slope = 0, largest = 0;
  for (unsigned int k = 0; k < n; ++k)
  {
    const double next = (x[k + 1] - x[k]) / h;
    dy -= next - slope;
    slope = next;
    const double y1 = y * c + dy / omega * s;
    dy = -y * omega * s + dy * c;
    y = y1;
    const double moved = std::abs(x[k + 1] - x[0]);
    if (moved >= from)
      largest = std::max(largest, std::abs(y) / moved);
  }
  return largest;
}

namespace
{
/// One driven loading: where it comes from and its time function. Loads are left out:
/// a force history is how an impact is modelled, not a quasi-static test.
struct Driven
{
  std::string what;
  const TimeFunction *function;
  bool velocity;
};

std::vector<Driven>
driven_loadings(const Scene &scene, const Model &model)
{
  std::vector<Driven> out;
  std::vector<bool> seen(scene.boundary_conditions.size(), false);
  for (const Constraint &c : model.constraints)
    if (c.kind != Constraint::Kind::zero && c.value != 0 && !seen[c.condition])
    {
      seen[c.condition] = true;
      out.push_back({scene.boundary_conditions[c.condition].section + " (" +
                         (c.kind == Constraint::Kind::velocity ? "velocity" : "displacement") + ")",
                     &model.time_functions[c.time_function], c.kind == Constraint::Kind::velocity});
    }
  return out;
}
} // namespace

void
report_loading_rate(const Scene &scene, const Model &model, std::ostream &out)
{
  const std::vector<Driven> driven = driven_loadings(scene, model);
  if (driven.empty())
    return;
  // Lanczos needs about sqrt(lambda_max / lambda_1) iterations; a cap that keeps the
  // estimate within seconds on large models (an unconverged estimate is an upper bound
  // of the frequency: a warning it gives stands, its absence is weaker).
  const unsigned int cap = static_cast<unsigned int>(std::clamp(4e8 / (3.0 * model.n_nodes), 300.0, 6000.0));
  const LowestMode mode = lowest_mode(model, cap);
  out << "  loading rate     ";
  if (mode.rigid)
  {
    out << "the model is free to move as a rigid body: no lowest elastic mode to compare "
           "the loading with\n";
    return;
  }
  out << "lowest natural frequency " << mode.frequency << " Hz, period " << 1 / mode.frequency
      << " s (Lanczos, " << mode.iterations << " iterations, "
      << (mode.converged ? "within 1 %" : "not converged: an upper bound") << ")\n";
  for (const Driven &d : driven)
  {
    const double T = scene.time.end_time;
    const double lag = quasi_static_lag(*d.function, d.velocity, T, mode.frequency);
    out << "    " << d.what << ": " << T * mode.frequency << " periods to the end time; the "
        << "lowest mode lags the prescribed history by " << 100 * lag << " % of its range";
    if (lag > quasi_static_lag_warning)
      out << "  WARNING: too fast to be quasi-static (above " << 100 * quasi_static_lag_warning
          << " %): inertia adds to the response; a slower or smoother start (e.g. "
             "expr(t < t0 ? t * t / (2 t0) : t - t0 / 2) with t0 of a few periods) lowers it";
    else
      out << " (quasi-static)";
    out << "\n";
  }
}
} // namespace plydem
