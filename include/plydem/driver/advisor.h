#pragma once
/**
 * @file
 * What `--check` predicts of the accuracy a scene's settings buy (doc/theory.md §9,
 * the evidence in doc/performance.md "Convergence of the delamination benchmarks"):
 * the error of a delamination test's peak load that the cohesive zone's resolution and
 * the interface quadrature bring, and whether a driven loading is slow enough against
 * the structure's lowest mode to be quasi-static.
 */
#include <iosfwd>

namespace plydem
{
class Model;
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

/// `--check`'s section on the driven loadings (displacement and velocity boundary
/// conditions, loads) of @p model: the lowest frequency (solver/lowest_mode.h), and each
/// loading's duration in periods and its lag, with a warning where the loading is too
/// fast to be quasi-static. Nothing for a scene without such loadings.
void
report_loading_rate(const Scene &scene, const Model &model, std::ostream &out);

/// A lag of the lowest mode above this is warned about: the peak and growth of the
/// convergence study's DCB move by more than about 1 % beyond it (doc/performance.md).
constexpr double quasi_static_lag_warning = 0.01;
} // namespace plydem
