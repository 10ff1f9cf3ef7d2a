#pragma once
/**
 * @file
 * A watch on the energy balance error of a run: it notes when the error passes 0.01 %,
 * 0.02 %, 0.04 % ... of the largest energy of the run, and after four doublings (at
 * 0.16 % for a growth from the first level) says how fast it has grown, what the contact
 * kinks of the interfaces contributed since it began to grow, and where their largest
 * was (doc/theory.md §6, "Watching the balance"). An error that falls more than a level
 * below the highest it passed ends that growth; several levels in one step (the first
 * steps of a run, whose largest energy is still small) are a jump, not a growth. An error that
 * doubles at a steady pace grows exponentially: it is named as such long before it reaches the 1 %
 * of the end-of-run warning.
 */
#include <plydem/solver/explicit_solver.h>

#include <string>
#include <vector>

namespace plydem
{
class BalanceWatch
{
public:
  /// The first level, as a fraction of the largest energy of the run.
  static constexpr double first_level = 1e-4;
  /// Doublings after which the watch reports (and the lowest level it reports at:
  /// first_level x 2^4 = 0.16 %).
  static constexpr std::size_t report_level = 4;

  /// After each step: the step's time, the energy balance error and the largest energy
  /// of the run so far (J, the same on every rank), the step's contact-kink excess (J,
  /// summed over the ranks) and this rank's largest at one point. Returns true once, at
  /// the step the error has doubled report_level times: then call report().
  bool
  observe(double time, double balance, double largest, const ForceTotals &totals);

  /// The report: levels, doubling times, whether the growth is steady (exponential),
  /// the contact kinks' share of the error since the first level, and @p place, where
  /// their largest was (empty: none).
  std::string
  report(const std::string &place) const;

  /// The largest contact kink at one point since the growth began (this rank's).
  const ContactKinkMark &
  worst() const
  {
    return worst_;
  }

  /// The doubling times between the levels reached so far, s.
  std::vector<double>
  doubling_times() const;

  /// The growth is steady: none of the last three doublings took more than 1.5 times
  /// the one before (a drift that grows like t or t^2 takes 2 or 1.4 times longer for
  /// each doubling; an exponential the same time).
  bool
  exponential() const;

  bool
  reported() const
  {
    return reported_;
  }

  /// Time of the level the growth is counted from, s; valid once a level is passed.
  double
  since() const
  {
    return levels.empty() ? 0.0 : levels[base];
  }

private:
  /// first_level x 2^k.
  static double
  level(std::size_t k);

  /// The time each level was passed, while the error stays above half the highest.
  std::vector<double> levels;
  /// The level the growth is counted from: the first, or the highest of a jump (several
  /// levels in one step).
  std::size_t base = 0;
  double balance_at_base = 0, balance_now = 0, largest_now = 0;
  double kink_since_base = 0; ///< J
  ContactKinkMark worst_;
  bool reported_ = false;
};
} // namespace plydem
