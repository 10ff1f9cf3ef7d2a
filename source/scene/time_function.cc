#include <plydem/scene/text.h>
#include <plydem/scene/time_function.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/point.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace plydem
{
struct TimeFunction::Parser
{
  dealii::FunctionParser<1> function;
};

namespace
{
std::string
trim(const std::string &s)
{
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::vector<std::string>
split(const std::string &s, const char sep)
{
  return split_trimmed(s, sep);
}

double
to_number(const std::string &s, const std::string &entry, const std::string &text)
{
  double v = 0;
  AssertThrow(parse_number(s, v), dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                                     "': '" + printable(s) + "' is not a number"));
  return v;
}
} // namespace

TimeFunction::TimeFunction(const std::string &text_in, const std::string &entry)
{
  const std::string text = trim(text_in);
  const std::string usage = "; allowed: constant, ramp(t1), triangle(tp, te), "
                            "table(t0:a0, t1:a1, ...), expr(EXPRESSION in t)";
  const auto open = text.find('(');
  const std::string name = trim(text.substr(0, open));
  std::string args;
  if (open != std::string::npos)
  {
    AssertThrow(text.back() == ')',
                dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                   "': missing closing ')'" + usage));
    args = text.substr(open + 1, text.size() - open - 2);
  }
  if (name == "constant" && open == std::string::npos)
    kind = Kind::constant;
  else if (name == "ramp" || name == "triangle")
  {
    kind = name == "ramp" ? Kind::ramp : Kind::triangle;
    for (const auto &a : split(args, ','))
      times.push_back(to_number(a, entry, text));
    const std::size_t n = kind == Kind::ramp ? 1 : 2;
    AssertThrow(times.size() == n && times[0] > 0 && (n == 1 || times[1] > times[0]),
                dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                   "': ramp needs one time t1 > 0, triangle two times "
                                   "0 < tp < te"));
  }
  else if (name == "table")
  {
    kind = Kind::table;
    for (const auto &pair : split(args, ','))
    {
      const auto tv = split(pair, ':');
      AssertThrow(tv.size() == 2, dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                                     "': table items are time:value pairs"));
      times.push_back(to_number(tv[0], entry, text));
      values.push_back(to_number(tv[1], entry, text));
    }
    AssertThrow(!times.empty() && std::is_sorted(times.begin(), times.end()),
                dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                   "': table needs at least one pair, times increasing"));
  }
  else if (name == "expr")
  {
    kind = Kind::expression;
    parser = std::make_unique<Parser>();
    try
    {
      const SilentStderr quiet;
      parser->function.initialize("t", args, {{"pi", M_PI}});
      (void)parser->function.value(dealii::Point<1>(0.0));
    }
    catch (std::exception &e)
    {
      AssertThrow(false, dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                            "': cannot parse the expression in t"));
    }
  }
  else
    AssertThrow(false, dealii::ExcMessage("entry '" + entry + "' = '" + printable(text) +
                                          "': unknown time function" + usage));
}

TimeFunction::~TimeFunction() = default;
TimeFunction::TimeFunction(TimeFunction &&) noexcept = default;
TimeFunction &
TimeFunction::operator=(TimeFunction &&) noexcept = default;

double
TimeFunction::operator()(const double t) const
{
  switch (kind)
  {
    case Kind::constant:
      return 1.0;
    case Kind::ramp:
      return t <= 0 ? 0.0 : std::min(1.0, t / times[0]);
    case Kind::triangle:
      if (t <= 0 || t >= times[1])
        return 0.0;
      return t <= times[0] ? t / times[0] : (times[1] - t) / (times[1] - times[0]);
    case Kind::table:
    {
      if (t <= times.front())
        return values.front();
      if (t >= times.back())
        return values.back();
      const auto it = std::upper_bound(times.begin(), times.end(), t);
      const auto i = static_cast<std::size_t>(it - times.begin());
      const double s = (t - times[i - 1]) / (times[i] - times[i - 1]);
      return (1 - s) * values[i - 1] + s * values[i];
    }
    case Kind::expression:
      return parser->function.value(dealii::Point<1>(t));
  }
  return 0.0;
}

double
TimeFunction::derivative(const double t) const
{
  const double h = 1e-9 * std::max(1.0, std::abs(t)) + 1e-12;
  return ((*this)(t + h) - (*this)(t - h)) / (2 * h);
}
} // namespace plydem
