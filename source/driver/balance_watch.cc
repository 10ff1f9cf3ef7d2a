#include <plydem/driver/balance_watch.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace plydem
{
double
BalanceWatch::level(const std::size_t k)
{
  return first_level * std::ldexp(1.0, int(k));
}

bool
BalanceWatch::observe(const double time,
                      const double balance,
                      const double largest,
                      const ForceTotals &totals)
{
  balance_now = balance;
  largest_now = largest;
  const double fraction = largest > 0 ? std::abs(balance) / largest : 0.0;
  // Fallen more than a level below the highest passed: that growth is over.
  while (!levels.empty() && fraction < 0.5 * level(levels.size() - 1))
    levels.pop_back();
  base = std::min(base, levels.empty() ? std::size_t(0) : levels.size() - 1);
  if (!levels.empty())
  {
    kink_since_base += totals.contact_error;
    worst_.merge(totals.worst_kink);
  }
  const std::size_t before = levels.size();
  while (fraction >= level(levels.size()))
    levels.push_back(time);
  // A first level, or several in one step (a jump, such as the first steps of a run
  // against a still small largest energy): the growth is counted from here.
  if (levels.size() > before && (before == 0 || levels.size() > before + 1))
  {
    base = levels.size() - 1;
    balance_at_base = balance;
    kink_since_base = 0;
    worst_ = ContactKinkMark();
  }
  if (reported_ || levels.size() == before || levels.size() < base + report_level + 1)
    return false;
  reported_ = true;
  return true;
}

std::vector<double>
BalanceWatch::doubling_times() const
{
  std::vector<double> d;
  for (std::size_t k = base + 1; k < levels.size(); ++k)
    d.push_back(levels[k] - levels[k - 1]);
  return d;
}

bool
BalanceWatch::exponential() const
{
  const std::vector<double> d = doubling_times();
  if (d.size() < 3)
    return false;
  for (std::size_t k = d.size() - 2; k < d.size(); ++k)
    if (!(d[k] > 0) || d[k] > 1.5 * d[k - 1])
      return false;
  return true;
}

std::string
BalanceWatch::report(const std::string &place) const
{
  std::ostringstream s;
  s << "energy balance error " << format_number(100 * std::abs(balance_now) / largest_now)
    << " % of the largest energy of the run at t = " << format_number(levels.back())
    << " s; it passed";
  for (std::size_t k = base; k < levels.size(); ++k)
    s << (k > base ? ", " : " ") << format_number(100 * level(k)) << " %";
  s << " at t =";
  for (std::size_t k = base; k < levels.size(); ++k)
    s << (k > base ? ", " : " ") << format_number(levels[k]);
  s << " s: " << (exponential() ? "growing exponentially (steady doubling times)" : "growing")
    << "; the contact kinks of the interfaces (steps across zero gap between two stiffnesses) "
       "created "
    << format_number(kink_since_base) << " J of the "
    << format_number(balance_now - balance_at_base)
    << " J it changed by since t = " << format_number(since()) << " s";
  if (!place.empty())
    s << ", the most in one step at " << place;
  s << " (a smaller 'Interfaces / Released contact fraction' or 'Contact stiffness', or a "
       "smaller 'Time / Safety factor', resolves the contact better)";
  return s.str();
}
} // namespace plydem
