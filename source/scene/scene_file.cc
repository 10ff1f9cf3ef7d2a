#include <plydem/scene/input_error.h>
#include <plydem/scene/scene_file.h>
#include <plydem/scene/text.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#ifndef PLYDEM_PRM_DIR
#define PLYDEM_PRM_DIR ""
#endif

namespace plydem
{
namespace
{
namespace fs = std::filesystem;

std::string
trim(const std::string &s)
{
  const auto b = s.find_first_not_of(" \t\r\n\f\v");
  const auto e = s.find_last_not_of(" \t\r\n\f\v");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

bool
starts_with(const std::string &s, const char *lower, const char *upper)
{
  return s.rfind(lower, 0) == 0 || s.rfind(upper, 0) == 0;
}

/// A statement as ParameterHandler::scan_line sees it: comment cut at the first '#',
/// tabs as blanks, trimmed.
std::string
statement(std::string line)
{
  if (const auto hash = line.find('#'); hash != std::string::npos)
    line.erase(hash);
  for (char &c : line)
    if (c == '\t')
      c = ' ';
  return trim(line);
}

/// True when @p file lies in @p root or below it (both canonical).
bool
is_under(const fs::path &file, const fs::path &root)
{
  auto f = file.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++f)
    if (f == file.end() || *f != *r)
      return false;
  return true;
}

std::string
read_file_text(const fs::path &path, const std::string &name)
{
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec)
    throw InputError("cannot read the scene file '" + printable(name) + "'");
  if (size > max_scene_bytes)
    throw InputError("the scene file '" + printable(name) + "' has " + std::to_string(size) +
                     " bytes; allowed: at most " + std::to_string(max_scene_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError("cannot open the scene file '" + printable(name) + "'");
  // Read no more than the limit: files under /proc report a size of 0.
  std::string text;
  char chunk[65536];
  while (text.size() <= max_scene_bytes && in.read(chunk, sizeof(chunk)).gcount() > 0)
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_scene_bytes)
    throw InputError("the scene file '" + printable(name) + "' has more than " +
                     std::to_string(max_scene_bytes) + " bytes; allowed: at most " +
                     std::to_string(max_scene_bytes));
  return text;
}

/// Expands one file after the other, depth first, keeping the subsection path and
/// the last place each entry was set.
class Expander
{
public:
  /// @p top is the canonical path of the top-level file (empty for a text).
  Expander(SceneText &out, std::vector<fs::path> roots, const fs::path &top)
      : out(out), roots(std::move(roots))
  {
    chain.emplace_back(top, out.name);
  }

  void
  expand(const std::string &text, const std::string &name, const fs::path &directory);

private:
  void
  include(const std::string &target,
          const std::string &name,
          unsigned int line,
          const fs::path &directory);
  void
  record_set(const std::string &rest, unsigned int text_line);
  [[noreturn]] void
  fail(const std::string &name, unsigned int line, const std::string &what) const;

  SceneText &out;
  const std::vector<fs::path> roots;
  /// Canonical paths of the files being expanded and where each was included.
  std::vector<std::pair<fs::path, std::string>> chain;
  std::vector<std::string> section;
  std::map<std::string, std::pair<std::string, unsigned int>> last_set;
};

void
Expander::fail(const std::string &name, const unsigned int line, const std::string &what) const
{
  // An included file is named with the chain of INCLUDEs that reached it.
  throw InputError("bad input in " + printable(name) + " line " + std::to_string(line) +
                   (chain.size() > 1 ? " (" + printable(chain.back().second, 240) + ")" : "") +
                   ": " + what);
}

void
Expander::expand(const std::string &text, const std::string &name, const fs::path &directory)
{
  const std::size_t base_depth = section.size();
  const bool included = chain.size() > 1;
  // Editors on Windows write a UTF-8 byte-order mark first; it is no part of a statement.
  const std::string bom = "\xEF\xBB\xBF";
  const bool has_bom = text.compare(0, bom.size(), bom) == 0;
  if (text.compare(0, 2, "\xFF\xFE") == 0 || text.compare(0, 2, "\xFE\xFF") == 0)
    fail(name, 1,
         "this file is UTF-16 (it starts with a UTF-16 byte-order mark); allowed: a "
         "parameter file in ASCII or UTF-8");
  std::vector<std::string> raw;
  {
    std::istringstream in(has_bom ? text.substr(bom.size()) : text);
    for (std::string l; std::getline(in, l);)
      raw.push_back(l);
  }
  for (std::size_t first = 0, next = 0; first < raw.size(); first = next)
  {
    // deal.II joins a line that ends in a backslash with the next one.
    std::string joined;
    for (next = first; next < raw.size(); ++next)
    {
      const std::string t = trim(raw[next]);
      const bool continued = !t.empty() && t.back() == '\\';
      joined += continued ? t.substr(0, t.size() - 1) : t;
      if (!continued)
        break;
    }
    next = std::min(next + 1, raw.size());
    const unsigned int line = first + 1, text_line = out.origin.size() + 1;
    const std::string s = statement(joined);
    if (starts_with(s, "include", "INCLUDE"))
    {
      // Every line ParameterHandler would take for an INCLUDE is expanded here, so
      // that it never opens a file itself.
      include(trim(s.substr(7)), name, line, directory);
      continue;
    }
    for (std::size_t k = first; k < next; ++k)
    {
      out.text += raw[k] + "\n";
      out.origin.push_back({name, static_cast<unsigned int>(k + 1), directory.string(),
                            included ? chain.back().second : std::string()});
    }
    if (s.empty())
      continue;
    if (starts_with(s, "subsection ", "SUBSECTION "))
      section.push_back(trim(s.substr(11)));
    else if (starts_with(s, "end", "END") && trim(s.substr(3)).empty())
    {
      if (included && section.size() == base_depth)
        fail(name, line, "'end' closes a subsection that this included file did not open");
      if (!section.empty())
        section.pop_back();
    }
    else if (starts_with(s, "set ", "SET ") && s.find('=') != std::string::npos)
      record_set(s.substr(4), text_line);
    else
      // A line that is no statement may belong to a file that is no scene at all (a
      // shell script, a key file): it is never quoted.
      fail(name, line,
           "this line is none of 'subsection NAME', 'set ENTRY = VALUE', 'end', 'INCLUDE "
           "FILE', a '#' comment or blank, so the file is not a parameter file (its content is "
           "not shown)");
  }
  if (included && section.size() > base_depth)
    fail(name, raw.size(),
         "the included file ends inside 'subsection " + printable(section.back()) +
             "'; an included file must close every subsection it opens");
}

void
Expander::record_set(const std::string &rest, const unsigned int text_line)
{
  const auto eq = rest.find('=');
  if (eq == std::string::npos)
    return; // deal.II reports the malformed statement
  std::string key;
  for (const auto &s : section)
    key += s + " / ";
  key += trim(rest.substr(0, eq));
  const std::string value = trim(rest.substr(eq + 1));
  const auto it = last_set.find(key);
  if (it != last_set.end())
    out.overridden.push_back(
        {key, it->second.first, out.place(it->second.second), value, out.place(text_line)});
  last_set[key] = {value, text_line};
  out.last_line[key] = text_line;
}

void
Expander::include(const std::string &target,
                  const std::string &name,
                  const unsigned int line,
                  const fs::path &directory)
{
  if (target.empty())
    fail(name, line, "INCLUDE names no file");
  const std::string quoted = "INCLUDE '" + printable(target) + "'";
  if (chain.size() > max_include_depth)
    fail(name, line,
         quoted + ": includes nested deeper than " + std::to_string(max_include_depth) +
             " levels; allowed: at most " + std::to_string(max_include_depth));
  fs::path path(target);
  if (path.is_relative())
    path = directory / path;
  if (path.extension() != ".prm")
    fail(name, line, quoted + ": allowed: scene files whose name ends in .prm");
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  bool allowed = false;
  for (const auto &root : roots)
    allowed = allowed || (!ec && is_under(canonical, root));
  if (!allowed)
    fail(name, line,
         quoted +
             ": allowed: files in the scene's directory or below it, under the prm/ "
             "directory of plydem (" +
             std::string(PLYDEM_PRM_DIR) + "), or below a directory given with --include-dir");
  if (!fs::is_regular_file(canonical, ec))
    fail(name, line,
         quoted + ": no such file (relative names are taken from the directory of " +
             "the including file)");
  for (const auto &[file, where] : chain)
    if (file == canonical)
      fail(name, line, quoted + ": the file includes itself");
  const std::string where = (chain.size() > 1 ? chain.back().second + ", " : std::string()) +
                            "INCLUDE in " + name + " line " + std::to_string(line);
  chain.emplace_back(canonical, where);
  const std::string text = read_file_text(canonical, target);
  if (out.text.size() + text.size() > max_scene_bytes)
    fail(name, line,
         quoted + ": the scene grows beyond " + std::to_string(max_scene_bytes) + " bytes");
  expand(text, target, canonical.parent_path());
  chain.pop_back();
}

std::vector<fs::path>
include_roots(const fs::path &scene_directory, const std::vector<std::string> &include_dirs)
{
  std::vector<fs::path> roots;
  std::error_code ec;
  roots.push_back(fs::weakly_canonical(scene_directory, ec));
  const std::string prm = PLYDEM_PRM_DIR;
  if (!prm.empty() && fs::is_directory(prm, ec))
    roots.push_back(fs::weakly_canonical(prm, ec));
  for (const std::string &d : include_dirs)
  {
    if (!fs::is_directory(d, ec))
      throw InputError("--include-dir '" + printable(d) +
                       "': no such directory; allowed: a directory whose scene files may be "
                       "included");
    roots.push_back(fs::weakly_canonical(d, ec));
  }
  return roots;
}

SceneText
expand(const std::string &text,
       const std::string &name,
       const fs::path &directory,
       const fs::path &top,
       const std::vector<std::string> &include_dirs = {})
{
  SceneText out;
  out.name = name;
  Expander e(out, include_roots(directory, include_dirs), top);
  e.expand(text, name, directory);
  return out;
}
} // namespace

std::string
SceneText::directory_of(const std::string &entry) const
{
  const auto it = last_line.find(entry);
  if (it == last_line.end() || it->second == 0 || it->second > origin.size())
    return std::string();
  return origin[it->second - 1].directory;
}

std::string
SceneText::place(const unsigned int text_line) const
{
  if (text_line == 0 || text_line > origin.size())
    return "line " + std::to_string(text_line);
  const SourceLine &o = origin[text_line - 1];
  return (o.file == name ? std::string() : printable(o.file) + " ") + "line " +
         std::to_string(o.line);
}

std::string
SceneText::map_line_numbers(const std::string &message, std::string *file) const
{
  // deal.II's message of a missing subsection leaves the file's '>' out.
  const std::string head = "Line <";
  const std::string tails[] = {"> of file <" + name + ">", "> of file <" + name + ":"};
  std::string result;
  std::size_t pos = 0;
  bool first = true;
  for (std::size_t at; (at = message.find(head, pos)) != std::string::npos;)
  {
    std::size_t end = at + head.size(), n = 0;
    while (end < message.size() && std::isdigit(static_cast<unsigned char>(message[end])))
      n = 10 * n + (message[end++] - '0');
    result += message.substr(pos, at - pos);
    const std::string *tail = nullptr;
    for (const std::string &t : tails)
      if (message.compare(end, t.size(), t) == 0)
        tail = &t;
    if (tail && n > 0 && n <= origin.size())
    {
      const SourceLine &o = origin[n - 1];
      result += "Line <" + std::to_string(o.line) + "> of file <" + o.file + ">" +
                (o.chain.empty() ? "" : " (" + printable(o.chain, 240) + ")") +
                (tail->back() == ':' ? ":" : "");
      pos = end + tail->size();
      if (file && first)
        *file = o.file;
      first = false;
    }
    else
    {
      result += head;
      pos = at + head.size();
    }
  }
  return result + message.substr(pos);
}

SceneText
expand_scene_file(const std::string &filename, const std::vector<std::string> &include_dirs)
{
  std::error_code ec;
  const fs::path path(filename);
  if (!fs::exists(path, ec))
    throw InputError("cannot open the scene file '" + printable(filename) + "': no such file");
  if (fs::is_directory(path, ec))
    throw InputError("the scene file '" + printable(filename) +
                     "' is a directory; allowed: a parameter file (SCENE.prm)");
  if (!fs::is_regular_file(path, ec))
    throw InputError("the scene file '" + printable(filename) +
                     "' is not a regular file; allowed: a parameter file (SCENE.prm)");
  const std::string text = read_file_text(path, filename);
  const fs::path directory = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return expand(text, filename, directory, fs::weakly_canonical(path, ec), include_dirs);
}

SceneText
expand_scene_text(const std::string &text, const std::string &name)
{
  if (text.size() > max_scene_bytes)
    throw InputError("the scene " + printable(name) + " has " + std::to_string(text.size()) +
                     " bytes; allowed: at most " + std::to_string(max_scene_bytes));
  std::error_code ec;
  return expand(text, name, fs::current_path(ec), fs::path());
}
} // namespace plydem
