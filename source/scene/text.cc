#include <plydem/scene/text.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace plydem
{
bool
parse_number(const std::string &text, double &value)
{
  std::size_t used = 0;
  try
  {
    value = std::stod(text, &used);
  }
  catch (...)
  {
    return false;
  }
  // Infinities and NaN are no input values (they arrive as "inf", "nan" or overflow).
  return used == text.size() && used > 0 && std::isfinite(value);
}

std::string
format_number(const double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::vector<std::string>
split_trimmed(const std::string &text, const char separator)
{
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, separator))
  {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
  }
  if (!text.empty() && text.back() == separator)
    out.push_back("");
  return out;
}
} // namespace plydem

namespace plydem
{
namespace
{
/// Length of the valid UTF-8 character at @p i, 0 if the bytes there are none.
std::size_t
utf8_length(const std::string &s, const std::size_t i)
{
  const auto c = static_cast<unsigned char>(s[i]);
  const std::size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
  if (n == 0 || i + n > s.size())
    return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80)
      return 0;
  return n;
}

/// Escapes what is not printable; keeps newlines when @p keep_newlines.
std::string
escape(const std::string &s, const bool keep_newlines)
{
  static const char hex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < s.size();)
  {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c >= 0x20 && c < 0x7f) || (keep_newlines && c == '\n'))
    {
      out += s[i++];
      continue;
    }
    if (const std::size_t n = c >= 0x80 ? utf8_length(s, i) : 0; n > 0)
    {
      out += s.substr(i, n);
      i += n;
      continue;
    }
    out += c == '\t' ? std::string("\\t") : std::string("\\x") + hex[c >> 4] + hex[c & 15];
    ++i;
  }
  return out;
}

std::string
cut(const std::string &escaped, const std::size_t original_length, const std::size_t max_length)
{
  if (escaped.size() <= max_length)
    return escaped;
  std::size_t n = max_length;
  // Do not split a UTF-8 character or an escape.
  while (n > 0 && (static_cast<unsigned char>(escaped[n]) & 0xc0) == 0x80)
    --n;
  if (const auto bs = escaped.rfind('\\', n); bs != std::string::npos && n - bs < 4)
    n = bs;
  return escaped.substr(0, n) + "... (" + std::to_string(original_length) + " bytes)";
}
} // namespace

std::string
printable(const std::string &text, const std::size_t max_length)
{
  return cut(escape(text, false), text.size(), max_length);
}

std::string
printable_message(const std::string &message)
{
  std::string out, previous;
  std::istringstream in(message);
  for (std::string line; std::getline(in, line); previous = line)
  {
    // deal.II puts the value of a pattern mismatch on a line of its own.
    if (previous.find("The entry value") != std::string::npos)
    {
      const auto b = line.find_first_not_of(' ');
      out += line.substr(0, b == std::string::npos ? 0 : b) +
             printable(b == std::string::npos ? "" : line.substr(b)) + "\n";
      continue;
    }
    std::string l;
    // Values that deal.II quotes as <value>: cut each like a value.
    for (std::size_t pos = 0; pos < line.size();)
    {
      const auto open = line.find('<', pos);
      const auto close = open == std::string::npos ? open : line.find('>', open + 1);
      if (close == std::string::npos)
      {
        l += escape(line.substr(pos), false);
        break;
      }
      l += escape(line.substr(pos, open + 1 - pos), false) +
           printable(line.substr(open + 1, close - open - 1)) + ">";
      pos = close + 1;
    }
    out += cut(l, line.size(), 240) + "\n";
  }
  if (!message.empty() && message.back() != '\n' && !out.empty())
    out.pop_back();
  return out;
}

SilentStderr::SilentStderr() : sink(std::make_unique<std::stringbuf>()), saved(std::cerr.rdbuf())
{
  std::cerr.rdbuf(sink.get());
}

SilentStderr::~SilentStderr()
{
  std::cerr.rdbuf(saved);
}
} // namespace plydem
