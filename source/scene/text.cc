#include <plydem/scene/text.h>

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
  return used == text.size() && used > 0;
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
