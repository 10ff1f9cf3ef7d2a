#pragma once
/**
 * @file
 * What `--check` predicts of the accuracy a scene's settings buy (doc/theory.md §13,
 * the evidence in doc/performance.md "Convergence of the delamination benchmarks"):
 * the error of a delamination test's peak load that the cohesive zone's resolution and
 * the interface quadrature bring, and whether a driven loading is slow enough against
 * the structure's lowest mode to be quasi-static.
 */
#include <array>
#include <iosfwd>
#include <map>
#include <string>

namespace plydem
{
class Model;
struct ModelInterface;
struct Scene;
class TimeFunction;

/// How far the structure's lowest mode, of @p frequency Hz, lags behind a motion
/// @p g(t) prescribed from rest over [0, @p end_time] (its integral for a prescribed
/// @p velocity): the largest |x - g| / |g - g(0)| of the oscillator
/// x'' = omega^2 (g - x) started at rest, once g has moved a tenth of its range,
/// integrated exactly for g piecewise linear between 10^5 samples. A constant velocity
/// from t = 0 lags by 1 / (omega t) at time t; a smooth start takes most of that away.
double
quasi_static_lag(const TimeFunction &g, bool velocity, double end_time, double frequency);

/// How many periods of a mode of @p frequency Hz a motion @p g(t) prescribed from rest
/// over [0, @p end_time] (a velocity where @p velocity) takes to reach 90 % of its
/// largest speed: 0 for a velocity that jumps at t = 0; infinity for no motion.
double
full_speed_periods(const TimeFunction &g, bool velocity, double end_time, double frequency);

/// `--check`'s section on the driven loadings (displacement and velocity boundary
/// conditions, loads) of @p model: the lowest frequency (solver/lowest_mode.h), and each
/// loading's duration in periods and its lag, with a warning where the loading is too
/// fast to be quasi-static. Nothing for a scene without such loadings.
void
report_loading_rate(const Scene &scene, const Model &model, std::ostream &out);

/// The smallest and the largest in-plane size of interface @p mi's faces (a triangle of
/// area A counts as sqrt(2 A) wide, half a square; a quadrilateral sqrt(A)): the cells
/// along a crack on a mesh that is not uniform.
std::array<double, 2>
interface_cell_sizes(const Model &model, const ModelInterface &mi);

/// How a debonding interface is discretised along the crack, for the evidence of the
/// convergence study (bench/convergence_study.py).
struct ZoneScheme
{
  unsigned int degree = 2;
  bool nodal = true;    ///< nodal (Newton-Cotes) interface points, else Gauss points
  bool reduced = false; ///< one-point cells
  bool wedge = false;
};

/// A predicted range of a delamination test's peak load, as fractions (+0.1: 10 %
/// above): its discretisation error against the converged answer of the same test
/// (same material and strength, cells fine enough that the peak no longer moves), the
/// error a user can act on.
struct PeakErrorBand
{
  double low = 0, high = 0;
  /// The study has runs of this scheme (else: nothing is claimed).
  bool evidence = false;
  /// R below the study's smallest for the scheme: at least @p low, no upper bound.
  bool below_range = false;
  /// R above the study's largest: the largest row's band, extrapolated (to it).
  double extrapolated_from = 0;
  /// The study's runs it comes from, e.g. "DCB-A/B/C, ENF at R 1-1.7".
  const char *source = "";
};

/// Where the converged answers of the study's tests of one mode lie against corrected
/// beam theory, as fractions: beam theory's own gap, which no discretisation removes
/// (in mode II the long process zone of a slender beam: the ENF's converged peaks lie
/// below it).
struct BeamTheoryGap
{
  double low = 0, high = 0;
  const char *source = "";
};

/// The discretisation band for cohesive zone length / cell length @p zone_per_cell
/// along the crack, for @p scheme, in mode I (DCB) or mode II (ENF): the envelope of the
/// convergence study's errors against each case's converged answer at the two nearest R
/// it ran (interpolated in log R), widened by the scatter between its materials.
/// doc/performance.md "Convergence of the delamination benchmarks" has the table it is
/// read from.
PeakErrorBand
peak_error_band(double zone_per_cell, const ZoneScheme &scheme, bool mode_two);

/// Beam theory's own gap in mode I (DCB) or mode II (ENF).
BeamTheoryGap
beam_theory_gap(bool mode_two);

/// @p band carried over to corrected beam theory: (1 + e)(1 + g) - 1 over the
/// discretisation band and @p gap, what a run of a DCB or ENF is expected to give
/// against the formula.
PeakErrorBand
against_beam_theory(const PeakErrorBand &band, const BeamTheoryGap &gap);

/// A discretisation band whose larger magnitude exceeds this is warned about in
/// `--check`, with what would bring it within: the peak would then be off the same
/// test's converged answer by more than the scatter of measured toughness (doc/theory.md
/// §13).
constexpr double peak_error_warning = 0.05;

/// The costs (steps, cells) of the variants of a scene that report_zone_advice() has
/// built models for, by variant: one `--check` builds each once for all interfaces (the
/// refined meshes are the same for every interface; a 4 x refinement of the drop-weight
/// coupon is a model of 393 216 cells).
struct AdviceCosts
{
  std::map<std::string, std::array<double, 2>> built;
};

/// `--check`'s advice for debonding interface @p k (a Model interface between plies) of
/// a run of @p steps steps:
/// the band of each mode's zone, and, where it is warned about, the bands and costs
/// (steps, cells) of Gauss points, a lower strength (Turon et al. 2007) and refined
/// cells.
void
report_zone_advice(const Scene &scene,
                   const Model &model,
                   unsigned int k,
                   double steps,
                   AdviceCosts &costs,
                   std::ostream &out);

/// After a run: where the damage of debonding interface @p k reached cells of @p cell m
/// (io/output.h largest_damaged_cell) in which a mode's zone spans fewer cells than the
/// study's smallest acceptable R, the log's warning, with the band there (empty: none).
std::string
damage_resolution_warning(const Scene &scene, const Model &model, unsigned int k, double cell);

/// A lag of the lowest mode above this is warned about: in bench/loading_rate_study.py
/// what a driven test reads moves by 0.23-0.5 x the lag (the ENF's stiffness: 0.4 % at a
/// lag of 1.9 %, 3.1 % at 7.7 %), so by about 1 % from here (doc/performance.md, "The
/// loading rate").
constexpr double quasi_static_lag_warning = 0.03;

/// A driven motion that reaches its full speed within this many periods of the lowest
/// mode is warned about: the start rings modes the lag does not follow (the study's
/// DCB-A: 1.6 periods move its peak by 1.7 %, 4 periods by 0.6 %, a velocity from t = 0
/// makes the read peak the inertial spike, 4.9 x the true one).
constexpr double full_speed_warning = 3;
} // namespace plydem
