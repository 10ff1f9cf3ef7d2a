#include <plydem/driver/advisor.h>
#include <plydem/driver/run.h>
#include <plydem/fracture/crack_law.h>
#include <plydem/scene/scene.h>
#include <plydem/scene/time_function.h>
#include <plydem/solver/explicit_solver.h>
#include <plydem/solver/lowest_mode.h>
#include <plydem/solver/model.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace plydem
{
namespace
{
/// Samples of a motion @p g prescribed over [0, @p end_time] on n + 1 equal steps (for a
/// velocity, its integral by the trapezoidal rule), shared by the lag and the start.
constexpr unsigned int motion_samples = 100000;

std::vector<double>
sampled_motion(const TimeFunction &g, const bool velocity, const double end_time)
{
  const unsigned int n = motion_samples;
  const double h = end_time / n;
  std::vector<double> x(n + 1);
  x[0] = velocity ? 0 : g(0);
  for (unsigned int k = 1; k <= n; ++k)
    x[k] = velocity ? x[k - 1] + 0.5 * h * (g((k - 1) * h) + g(k * h)) : g(k * h);
  return x;
}
} // namespace

double
quasi_static_lag(const TimeFunction &g,
                 const bool velocity,
                 const double end_time,
                 const double frequency)
{
  const unsigned int n = motion_samples;
  const double h = end_time / n, omega = 2 * M_PI * frequency;
  const std::vector<double> x = sampled_motion(g, velocity, end_time);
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

double
full_speed_periods(const TimeFunction &g,
                   const bool velocity,
                   const double end_time,
                   const double frequency)
{
  const unsigned int n = motion_samples;
  const double h = end_time / n;
  const std::vector<double> x = sampled_motion(g, velocity, end_time);
  // The speed over each sample interval.
  std::vector<double> v(n);
  for (unsigned int k = 0; k < n; ++k)
    v[k] = std::abs(x[k + 1] - x[k]) / h;
  const double top = *std::max_element(v.begin(), v.end());
  if (!(top > 0))
    return std::numeric_limits<double>::infinity();
  unsigned int k = 0;
  while (v[k] < 0.9 * top)
    ++k;
  return k * h * frequency;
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
    if (is_driven(c) && !seen[c.condition])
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
  const unsigned int cap =
      static_cast<unsigned int>(std::clamp(4e8 / (3.0 * model.n_nodes), 300.0, 6000.0));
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
    const double start = full_speed_periods(*d.function, d.velocity, T, mode.frequency);
    out << "    " << d.what << ": " << T * mode.frequency << " periods to the end time, "
        << start << " to 90 % of its full speed; the lowest mode lags the prescribed history by "
        << 100 * lag << " % of its range";
    if (scene.time.dynamic)
      out << " (a dynamic scene, 'Time / Response = dynamic')";
    else if (lag > quasi_static_lag_warning)
      out << "  WARNING: too fast to be quasi-static (a lag above " << 100 * quasi_static_lag_warning
          << " %): inertia moves what the test reads by a quarter to a half of the lag; a slower "
             "loading lowers it";
    else if (start < full_speed_warning)
      out << "  WARNING: too abrupt a start to be quasi-static (full speed within "
          << full_speed_warning
          << " periods of the lowest mode): the start rings the structure, which moves the "
             "load read before the peak by 1 % or more; a start over a few periods (e.g. "
             "expr(t < t0 ? t * t / (2 t0) : t - t0 / 2)) lowers it";
    else
      out << " (quasi-static)";
    out << "\n";
  }
}
} // namespace plydem

namespace plydem
{
namespace
{
/// One row of the study's evidence: at zone/cell ratio R, the lowest and highest peak
/// error over its materials.
struct BandRow
{
  double R, low, high;
};

/// The evidence of one scheme and mode (bench/convergence_study.py, doc/performance.md).
struct Evidence
{
  unsigned int degree;
  bool nodal, reduced, mode_two;
  std::vector<BandRow> rows;
  const char *source;
};


// The tables of bench/results/convergence.csv (doc/performance.md, "Convergence of the
// delamination benchmarks"): per R, the smallest and largest error of the peak against
// each case's converged answer (DCB materials A, B and C in mode I, the ENF in mode II),
// widened by a margin of 1 % for what lies between the runs; and where the converged
// answers lie against corrected beam theory.
#include "advisor_evidence.inc"

const std::vector<Evidence> &
evidence()
{
  return evidence_table;
}
} // namespace

BeamTheoryGap
beam_theory_gap(const bool mode_two)
{
  return beam_theory_gap_table[mode_two ? 1 : 0];
}

PeakErrorBand
against_beam_theory(const PeakErrorBand &band, const BeamTheoryGap &gap)
{
  PeakErrorBand b = band;
  b.low = (1 + band.low) * (1 + gap.low) - 1;
  b.high = std::isinf(band.high) ? band.high : (1 + band.high) * (1 + gap.high) - 1;
  b.extrapolated_from = 0; // said once, on the discretisation band
  return b;
}

PeakErrorBand
peak_error_band(const double R, const ZoneScheme &scheme, const bool mode_two)
{
  PeakErrorBand band;
  if (scheme.wedge || !(R > 0))
    return band;
  const Evidence *e = nullptr;
  for (const Evidence &x : evidence())
    if (x.degree == scheme.degree && x.nodal == scheme.nodal && x.reduced == scheme.reduced &&
        x.mode_two == mode_two)
      e = &x;
  if (!e || e->rows.empty())
    return band;
  band.evidence = true;
  band.source = e->source;
  const auto &r = e->rows;
  if (R < r.front().R)
  {
    // Fewer points in the zone than the study ran: worse than its coarsest row.
    band.below_range = true;
    band.low = r.front().low;
    band.high = std::numeric_limits<double>::infinity();
    return band;
  }
  if (R >= r.back().R)
  {
    band.low = r.back().low;
    band.high = r.back().high;
    if (R > r.back().R)
      band.extrapolated_from = r.back().R;
    return band;
  }
  std::size_t i = 0;
  while (R >= r[i + 1].R)
    ++i;
  // Linear in log R between the two rows about R.
  const double w = std::log(R / r[i].R) / std::log(r[i + 1].R / r[i].R);
  band.low = (1 - w) * r[i].low + w * r[i + 1].low;
  band.high = (1 - w) * r[i].high + w * r[i + 1].high;
  return band;
}

namespace
{
std::string
percent(const double x)
{
  if (std::isinf(x))
    return x > 0 ? "+inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f", 100 * x);
  return buf;
}

/// @p b as text, against @p reference ("the converged answer", "corrected beam theory").
std::string
band_text(const PeakErrorBand &b, const std::string &reference = "the converged answer")
{
  if (!b.evidence)
    return "no evidence for this discretisation in the convergence study";
  if (b.below_range)
    return "beyond the convergence study (fewer points in the zone than it ran): above " +
           percent(b.low) + " % from " + reference;
  return "[" + percent(b.low) + ", " + percent(b.high) + "] % from " + reference +
         (b.extrapolated_from > 0
              ? " (more cells in the zone than the study ran: its band at R = " +
                    format_number(b.extrapolated_from) + ", extrapolated)"
              : std::string());
}

bool
acceptable(const PeakErrorBand &b)
{
  return b.evidence && !b.below_range &&
         std::max(std::abs(b.low), std::abs(b.high)) <= peak_error_warning;
}

/// The cohesive zone lengths (Turon et al. 2007, M = 1) of both modes and the cell
/// length along the crack of interface @p mi, with its scheme.
struct ZoneGeometry
{
  double length[2] = {0, 0};
  /// The smallest cell along the crack (the mean on a uniform grid): the advice is for
  /// it, since a mesh that is not uniform is refined where damage is expected.
  double finest = 0;
  /// The largest (the same on a uniform grid), said beside it.
  double cell = 0;
  ZoneScheme scheme;
};

} // namespace

std::array<double, 2>
interface_cell_sizes(const Model &model, const ModelInterface &mi)
{
  const auto &pi = mi.paired;
  const unsigned int nc = pi.corners_per_face;
  double h_min = std::numeric_limits<double>::infinity(), h_max = 0;
  for (std::size_t f = 0; nc > 0 && f < pi.face_corners.size() / nc; ++f)
  {
    const double *p0 = &model.X[3 * pi.face_corners[f * nc]];
    double area = 0;
    for (unsigned int k = 1; k + 1 < nc; ++k)
    {
      const double *p1 = &model.X[3 * pi.face_corners[f * nc + k]],
                   *p2 = &model.X[3 * pi.face_corners[f * nc + k + 1]];
      area += 0.5 * std::abs((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]));
    }
    const double h = std::sqrt(nc == 3 ? 2 * area : area);
    h_min = std::min(h_min, h);
    h_max = std::max(h_max, h);
  }
  return {{h_min, h_max}};
}

namespace
{
ZoneGeometry
zone_geometry(const Scene &scene, const Model &model, const ModelInterface &mi)
{
  ZoneGeometry z;
  const Ply &a = *model.plies[mi.paired.below], &b = *model.plies[mi.paired.above];
  const double E2 = std::min(a.material.E2, b.material.E2);
  const auto &c = mi.cohesive;
  z.length[0] = E2 * c.G_Ic / (c.strength_normal * c.strength_normal);
  z.length[1] = E2 * c.G_IIc / (c.strength_shear * c.strength_shear);
  const auto &sp = scene.plies[mi.paired.slave_is_below ? mi.paired.below : mi.paired.above];
  const RegionSpec &r = scene.regions;
  double h = std::numeric_limits<double>::infinity();
  // Imported, fibre-aligned and graded meshes: their faces' smallest and largest sizes.
  if (sp.on_grid() && scene.mesh.grading.kind == GradingSpec::Kind::none)
  {
    // Mean cells along x and y; a direction of one cell is a strip (no front runs
    // along it).
    if (sp.cells_x > 1)
      h = std::min(h, (r.on ? r.x1 - r.x0 : scene.length_x) / sp.cells_x);
    if (sp.cells_y > 1)
      h = std::min(h, (r.on ? r.y1 - r.y0 : scene.length_y) / sp.cells_y);
  }
  z.cell = z.finest = h;
  if (!std::isfinite(h))
  {
    const auto [h_min, h_max] = interface_cell_sizes(model, mi);
    z.cell = h_max;
    z.finest = h_min;
  }
  z.scheme.degree = scene.mesh.degree;
  z.scheme.nodal = scene.interfaces[mi.paired.below].nodal_quadrature;
  z.scheme.reduced = scene.mesh.reduced_integration;
  z.scheme.wedge = scene.mesh.cell_type == CellType::wedge;
  return z;
}

/// The current run's cost, for the fixes' ratios.
struct Cost
{
  double steps = 0, cells = 0;
};

/// Steps and cells of the model of @p scene (zero where it cannot be built).
Cost
cost_of_model(const Scene &scene)
{
  // A variant the scene's own entries do not fit (a region that selects a line of
  // nodes the refined grid lacks, a fixed step the finer cells make unstable) has no
  // cost to quote; the advice still stands.
  try
  {
    const Model m(scene);
    return {std::ceil(scene.time.end_time / choose_time_step(m)), static_cast<double>(m.n_cells())};
  }
  catch (const std::exception &)
  {
    return {};
  }
}

/// Steps and cells of @p scene as a run would take them; zero where the model would
/// have more than 10^6 cells (not built for an estimate).
Cost
cost_of(const Scene &scene, const double cells, const std::string &variant, AdviceCosts &costs)
{
  if (cells > 1e6)
    return {};
  if (const auto it = costs.built.find(variant); it != costs.built.end())
    return {it->second[0], it->second[1]};
  // Fibre-aligned ply meshes are made through Gmsh, most of a minute for the drop-weight
  // coupon's: a variant of such a scene is not built (its cost is said to be unknown).
  if (std::any_of(scene.plies.begin(), scene.plies.end(),
                  [](const PlySpec &p) { return p.fibre_aligned; }))
    return {};
  Cost c = cost_of_model(scene);
  costs.built[variant] = {{c.steps, c.cells}};
  return c;
}

/// The smallest R of the study from which every larger one it ran is acceptable for
/// @p scheme and the mode; 0 where none is.
double
acceptable_zone(const ZoneScheme &scheme, const bool mode_two)
{
  for (const Evidence &e : evidence())
    if (e.degree == scheme.degree && e.nodal == scheme.nodal && e.reduced == scheme.reduced &&
        e.mode_two == mode_two)
    {
      double target = 0;
      for (std::size_t i = e.rows.size(); i-- > 0;)
      {
        const PeakErrorBand b{e.rows[i].low, e.rows[i].high, true, false, 0, e.source};
        if (!acceptable(b))
          break;
        target = e.rows[i].R;
      }
      return target;
    }
  return 0;
}

void
print_fix(const std::string &what,
          const PeakErrorBand &band,
          const Cost &cost,
          const Cost &now,
          std::ostream &out)
{
  out << "        " << what << ": " << band_text(band);
  if (cost.steps > 0)
    out << ", " << cost.steps << " steps (" << cost.steps / now.steps << " x) on " << cost.cells
        << " cells (" << cost.cells / now.cells << " x)";
  else
    out << ", cost not estimated (the variant's model was not built)";
  out << (acceptable(band) ? "" : "  (still beyond)") << "\n";
}

/// The alternatives to a warned-about band of interface @p k in @p mode: Gauss points,
/// the strength that gives the first acceptable R of the study, two and four times
/// the cells along the crack.
void
report_fixes(const Scene &scene,
             const unsigned int k,
             const ZoneGeometry &z,
             const int mode,
             const Cost &now,
             AdviceCosts &costs,
             std::ostream &out)
{
  const unsigned int slot = k;
  const double R = z.length[mode] / z.finest;
  if (z.scheme.nodal)
  {
    Scene gauss = scene;
    gauss.interfaces[slot].nodal_quadrature = false;
    ZoneScheme s = z.scheme;
    s.nodal = false;
    print_fix("Gauss interface points ('Interfaces / Quadrature = gauss')",
              peak_error_band(R, s, mode == 1),
              cost_of(gauss, now.cells, "gauss " + std::to_string(slot), costs), now, out);
  }
  if (const double target = acceptable_zone(z.scheme, mode == 1); target > R)
  {
    const InterfaceSpec &is = scene.interfaces[slot];
    const double tau = mode == 0 ? is.normal_strength : is.shear_strength;
    const double lowered = tau * std::sqrt(R / target);
    print_fix("strength " + format_number(lowered) + " Pa ('" +
                  std::string(mode == 0 ? "Normal" : "Shear") +
                  " strength', Turon et al. 2007: a zone of " + format_number(target) +
                  " cells)",
              peak_error_band(target, z.scheme, mode == 1), now, now, out);
  }
  bool any_within = false;
  for (const unsigned int f : {2u, 4u})
  {
    Scene fine = scene;
    bool any = false;
    for (PlySpec &p : fine.plies)
      if (p.mesh_file.empty())
      {
        p.cells_x *= p.cells_x > 1 ? f : 1;
        p.cells_y *= p.cells_y > 1 ? f : 1;
        any = true;
      }
    if (!any)
      break;
    const PeakErrorBand b = peak_error_band(f * R, z.scheme, mode == 1);
    print_fix(std::to_string(f) + " x the cells along the crack", b,
              cost_of(fine, now.cells * f * f, "cells x " + std::to_string(f), costs), now, out);
    any_within = any_within || acceptable(b);
  }
  if (!any_within)
    out << "        (refinement alone does not bring it within the study's evidence: take "
           "one of the other fixes, or both)\n";
}
} // namespace

std::string
damage_resolution_warning(const Scene &scene,
                          const Model &model,
                          const unsigned int k,
                          const double cell)
{
  const ModelInterface &mi = model.interfaces[k];
  if (!(cell > 0) || !mi.debonding || mi.is_crack())
    return "";
  const ZoneGeometry z = zone_geometry(scene, model, mi);
  std::string text;
  for (int mode = 0; mode < 2; ++mode)
  {
    const double R = z.length[mode] / cell;
    const PeakErrorBand band = peak_error_band(R, z.scheme, mode == 1);
    if (!band.evidence || acceptable(band))
      continue;
    text += std::string(text.empty() ? "" : "; ") + "mode " + (mode == 0 ? "I" : "II") +
            ": a zone of " + format_number(R) + " cells, " + band_text(band) + " for the peak of " +
            (mode == 0 ? "a DCB" : "an ENF") + "-like test";
  }
  if (text.empty())
    return "";
  return model.interface_name(k) + ": damage reached cells of " + format_number(cell) +
         " m, too coarse for its cohesive zone there (" + text +
         "): where the delamination runs through them its front is less accurate than --check "
         "judged for the finest cells (summary.json: interfaces / largest_damaged_cell)";
}

void
report_zone_advice(const Scene &scene,
                   const Model &model,
                   const unsigned int k,
                   const double steps,
                   AdviceCosts &costs,
                   std::ostream &out)
{
  const ModelInterface &mi = model.interfaces[k];
  if (!mi.initially_debonded.empty() &&
      std::all_of(mi.initially_debonded.begin(), mi.initially_debonded.end(),
                  [](const bool d) { return d; }))
  {
    out << "      every point starts debonded ('Initial crack'): no onset for the cohesive "
           "zone to resolve\n";
    return;
  }
  const ZoneGeometry z = zone_geometry(scene, model, mi);
  if (!std::isfinite(z.cell))
    return;
  const Cost now{steps, static_cast<double>(model.n_cells())};
  const bool graded = z.cell > 1.05 * z.finest;
  for (int mode = 0; mode < 2; ++mode)
  {
    // Judged in the smallest cells, where a mesh that is not uniform is refined for the
    // damage it expects; the largest cells are said beside it.
    const double R = z.length[mode] / z.finest;
    const PeakErrorBand band = peak_error_band(R, z.scheme, mode == 1);
    const BeamTheoryGap gap = beam_theory_gap(mode == 1);
    out << "      mode " << (mode == 0 ? "I " : "II") << " peak load of "
        << (mode == 0 ? "a DCB" : "an ENF") << "-like test, for a zone of " << R << " cells"
        << (graded ? " (the smallest along the interface)" : "") << ": " << band_text(band);
    if (band.evidence)
      out << " (" << band.source << "); "
          << band_text(against_beam_theory(band, gap), "corrected beam theory")
          << " (beam theory's own gap, " << gap.source << ": [" << percent(gap.low) << ", "
          << percent(gap.high) << "] %)";
    const PeakErrorBand coarse = peak_error_band(z.length[mode] / z.cell, z.scheme, mode == 1);
    if (graded && band.evidence)
      out << "; in the largest cells, a zone of " << z.length[mode] / z.cell
          << " cells: " << band_text(coarse);
    if (!band.evidence)
    {
      out << "\n";
      continue;
    }
    if (acceptable(band))
    {
      const double R_ok = acceptable_zone(z.scheme, mode == 1);
      if (graded && !acceptable(coarse) && R_ok > 0)
        out << "  (note: beyond " << 100 * peak_error_warning
            << " % where a crack runs into cells larger than " << z.length[mode] / R_ok
            << " m, a zone of fewer than " << R_ok << " cells; the largest here are " << z.cell
            << " m: the run says whether its damage reached them)";
      out << "\n";
      continue;
    }
    out << "  WARNING: beyond " << 100 * peak_error_warning
        << " % from the converged answer; what would bring it within:\n";
    report_fixes(scene, mi.paired.below, z, mode, now, costs, out);
  }
}
} // namespace plydem
