#pragma once
/// @file Small text helpers of the scene reader.
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace plydem
{
/// The whole of @p text as a number; false if it is not one (nothing else allowed).
bool
parse_number(const std::string &text, double &value);

/// @p x in engineering notation with 4 significant digits ("1.234e-05"), as every
/// message and log line prints numbers.
std::string
format_number(double x);

/// Splits at @p separator and trims blanks; a trailing separator gives an empty item.
std::vector<std::string>
split_trimmed(const std::string &text, char separator);

/// @p text as it may appear in a message: bytes that are neither printable ASCII nor
/// part of a valid UTF-8 character as \xNN, and cut to about @p max_length characters
/// ("..." and the full length follow), so that a message never carries raw binary or
/// a whole file.
std::string
printable(const std::string &text, std::size_t max_length = 80);

/// A whole message (from deal.II or muParser) made printable the same way line by
/// line; every <...> span is cut like a value and every line to 240 characters.
std::string
printable_message(const std::string &message);

/// Keeps std::cerr silent while it lives: deal.II's FunctionParser prints muParser's
/// own report of a malformed expression (message, formula, token, position, code)
/// there before it throws, and the reader says what is wrong itself.
class SilentStderr
{
public:
  SilentStderr();
  ~SilentStderr();
  SilentStderr(const SilentStderr &) = delete;
  SilentStderr &
  operator=(const SilentStderr &) = delete;

private:
  std::unique_ptr<std::streambuf> sink;
  std::streambuf *saved;
};
} // namespace plydem
