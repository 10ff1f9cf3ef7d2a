// The advisor of `plydem --check` (driver/advisor.h): the lag of the lowest mode behind
// a prescribed motion against its closed form, the quasi-static verdict on known
// histories and the periods to full speed, and the peak bands read from the
// convergence study's tables.
#include "test_tools.h"

#include <plydem/driver/advisor.h>
#include <plydem/scene/time_function.h>

#include <algorithm>
#include <cmath>

using namespace plydem;
using namespace plydem::test;

int
main()
{
  // A constant velocity from rest, x = t over [0, T]: the oscillator lags by
  // y = -sin(omega t) / omega, so |y| / t is largest at the first t counted, 0.1 T; at
  // omega 0.1 T = pi / 2 that is 2 / pi. The same as a prescribed displacement ramp and
  // as a prescribed constant velocity.
  const double T = 8e-3, f = 2.5 / T;
  const TimeFunction ramp("ramp(8e-3)", "test"), velocity("constant", "test");
  check_relative("ramp from rest at omega 0.1 T = pi/2: lag", quasi_static_lag(ramp, false, T, f),
                 2 / M_PI, 1e-4);
  // 1e-3: the summed velocity may reach a tenth of the range one sample (of 10^5) later.
  check_relative("constant velocity, the same motion: lag", quasi_static_lag(velocity, true, T, f),
                 2 / M_PI, 1e-3);
  // Ten times the frequency: 1 / (omega 0.1 T) at the largest |sin| near 0.1 T, within
  // a part in a thousand of 1 / (omega t) at its first peak past 0.1 T.
  const double lag10 = quasi_static_lag(ramp, false, T, 10 * f);
  const double t1 = (2 * M_PI * 10 * f * 0.1 * T + M_PI) / (2 * M_PI * 10 * f); // within a period
  check(lag10 < 1 / (2 * M_PI * 10 * f * 0.1 * T) && lag10 > 1 / (2 * M_PI * 10 * f * t1),
        fmt("ramp at 10 x the frequency: lag %.5f between 1/(omega t) at 0.1 T and half a period later", lag10));
  // A smooth start (zero velocity at t = 0, constant acceleration over t0 = 5 periods):
  // the residual vibration is that of a ramp of acceleration, far below the abrupt one,
  // and below the warning.
  const double t0 = 5 / f;
  const TimeFunction smooth("expr(t < " + std::to_string(t0) + " ? t * t / " + std::to_string(2 * t0) +
                                " : t - " + std::to_string(t0 / 2) + ")",
                            "test");
  const double lag_smooth = quasi_static_lag(smooth, false, T, 10 * f);
  check(lag_smooth < 0.1 * lag10 && lag_smooth < quasi_static_lag_warning,
        fmt("smooth start over 5 periods: lag %.2g, below a tenth of the abrupt one %.2g and the warning",
            lag_smooth, lag10));
  // A motion that never moves has no lag.
  check(quasi_static_lag(TimeFunction("constant", "test"), false, T, f) == 0, "no motion: no lag");
  // Full speed: at once for a ramp of displacement and for a constant velocity; at
  // 0.9 t0 for a constant acceleration over t0 (5 periods of f: 4.5), to a sample.
  check(full_speed_periods(ramp, false, T, f) == 0 && full_speed_periods(velocity, true, T, f) == 0,
        "a ramp and a constant velocity reach full speed at once");
  const double t4 = T / 4, f5 = 5 / t4;
  const TimeFunction quadratic("expr(t < " + std::to_string(t4) + " ? t * t / " + std::to_string(2 * t4) +
                                   " : t - " + std::to_string(t4 / 2) + ")",
                               "test");
  check_relative("quadratic start over 5 periods: full speed after 4.5",
                 full_speed_periods(quadratic, false, T, f5), 4.5, 1e-3);
  check(full_speed_periods(quadratic, false, T, f5) > full_speed_warning &&
            full_speed_periods(quadratic, false, T, f5 / 2) < full_speed_warning,
        "a start over 5 periods is not warned about, one over 2.5 is");
  // The smooth ramp of the ENF and the 6.1 beams, t/T - sin(2 pi t/T) / (2 pi): speed
  // (1 - cos(2 pi t/T)) / T, 90 % of its top at 2 pi t/T = acos(-0.8).
  const TimeFunction sine("expr(t < 8e-3 ? t / 8e-3 - sin(2 * pi * t / 8e-3) / (2 * pi) : 1)", "test");
  check_relative("sine ramp: full speed at acos(-0.8) / (2 pi) of its length",
                 full_speed_periods(sine, false, T, f), std::acos(-0.8) / (2 * M_PI) * T * f, 1e-3);
  // The peak bands (the convergence study's tables): against the converged answer, a
  // degree-2 zone of 1.7 cells is within the warning with Gauss points and beyond it
  // with nodal points (their overshoot); one of 0.5 cells is beyond with either. Beam
  // theory's own gap: mode I about it, mode II below it. Carried over to beam theory,
  // a band is (1 + e)(1 + g) - 1 at both ends.
  ZoneScheme gauss{2, false, false, false}, nodal{2, true, false, false};
  const PeakErrorBand g17 = peak_error_band(1.7, gauss, false), n17 = peak_error_band(1.7, nodal, false),
                      g05 = peak_error_band(0.5, gauss, false);
  check(g17.evidence && std::max(std::abs(g17.low), std::abs(g17.high)) <= peak_error_warning &&
            n17.high > peak_error_warning && g05.low > 0 && g05.high > peak_error_warning,
        fmt("bands at R 1.7: Gauss [%.3f, %.3f], nodal [%.3f, %.3f]; Gauss at R 0.5 [%.3f, %.3f]", g17.low,
            g17.high, n17.low, n17.high, g05.low, g05.high));
  const BeamTheoryGap gap1 = beam_theory_gap(false), gap2 = beam_theory_gap(true);
  check(gap1.low < 0 && gap1.high > 0 && gap2.high < 0,
        fmt("beam theory's gap: mode I [%.3f, %.3f] about it, mode II [%.3f, %.3f] below", gap1.low, gap1.high,
            gap2.low, gap2.high));
  const PeakErrorBand carried = against_beam_theory(g17, gap1);
  check_relative("band carried to beam theory, low end", carried.low, (1 + g17.low) * (1 + gap1.low) - 1, 1e-12);
  check_relative("band carried to beam theory, high end", carried.high, (1 + g17.high) * (1 + gap1.high) - 1,
                 1e-12);
  // Beyond the study's smallest R no upper bound is claimed, before or after carrying.
  const PeakErrorBand below = peak_error_band(0.2, gauss, false);
  check(below.below_range && std::isinf(against_beam_theory(below, gap1).high),
        "below the study's range: no upper bound");
  return finish();
}
