#pragma once
/**
 * @file
 * Scalar amplitude functions of time used by loads and boundary conditions.
 *
 * Syntax (the "Time function" entries):
 *   constant                 1
 *   ramp(t1)                 t/t1 up to t1, then 1
 *   triangle(tp, te)         0 at t=0, 1 at tp, 0 at te and after
 *   table(t0:a0, t1:a1, ...) piecewise linear, constant outside the table
 *   expr(EXPRESSION)         any deal.II FunctionParser expression in t
 */
#include <memory>
#include <string>
#include <vector>

namespace plydem
{
class TimeFunction
{
public:
  /// Parses @p text; throws ExcMessage naming @p entry when it is malformed.
  TimeFunction(const std::string &text, const std::string &entry);
  ~TimeFunction();
  TimeFunction(TimeFunction &&) noexcept;
  TimeFunction &
  operator=(TimeFunction &&) noexcept;

  double
  operator()(double t) const;

  /// Time derivative (finite difference for expressions).
  double
  derivative(double t) const;

private:
  enum class Kind
  {
    constant,
    ramp,
    triangle,
    table,
    expression
  } kind;
  std::vector<double> times, values;
  struct Parser;
  std::unique_ptr<Parser> parser;
};
} // namespace plydem
