#pragma once
/**
 * @file
 * The text of a scene file before ParameterHandler sees it: INCLUDE lines replaced by
 * the files they name (under the rules of README.md, "INCLUDE"), every line traced to
 * the file and line it came from, entries set more than once recorded, and lines that
 * are no parameter-file statement refused without echoing a file that is no scene.
 */
#include <plydem/scene/scene.h>

#include <map>
#include <string>
#include <vector>

namespace plydem
{
/// Where a line of the expanded text was read.
struct SourceLine
{
  std::string file;  ///< as named on the command line or in the INCLUDE line
  unsigned int line; ///< 1-based
  /// The directory of that file, from which the file names it sets are taken.
  std::string directory;
  /// The INCLUDEs that reached that file ("INCLUDE in main.prm line 3"); empty for the
  /// top-level file.
  std::string chain;
};

/// A scene's text with its INCLUDE lines expanded.
struct SceneText
{
  /// The top-level file (as given); deal.II's messages name it.
  std::string name;
  std::string text;
  /// One per line of @p text.
  std::vector<SourceLine> origin;
  std::vector<OverriddenEntry> overridden;
  /// The text line (1-based) that last set each entry ("Section / Entry").
  std::map<std::string, unsigned int> last_line;

  /// The directory of the file whose line last set @p entry ("Section / Entry"); empty
  /// if no line sets it. A file name set in an included scene is taken from there.
  std::string
  directory_of(const std::string &entry) const;

  /// "line 12" in the top-level file, "common.prm line 3" in an included one.
  std::string
  place(unsigned int text_line) const;

  /// Rewrites deal.II's "Line <N> of file <name>" (and its "<name: " of a missing
  /// subsection) to the file and line N came from, with the INCLUDE chain of an included
  /// file; @p file, if given, becomes the file of the first line rewritten.
  std::string
  map_line_numbers(const std::string &message, std::string *file = nullptr) const;
};

/// Deepest chain of INCLUDEs accepted.
constexpr unsigned int max_include_depth = 8;
/// Largest scene text accepted (bytes, after expansion).
constexpr std::size_t max_scene_bytes = 16u << 20;

/// Reads @p filename (a regular file) and expands its INCLUDE lines: a relative name
/// is taken from the including file's directory; the file must end in .prm and lie
/// in the top-level scene's directory or below it, or under the prm/ tree of the
/// plydem sources, or below one of @p include_dirs (the command line's --include-dir);
/// at most max_include_depth levels; no file may include itself. Throws InputError.
SceneText
expand_scene_file(const std::string &filename, const std::vector<std::string> &include_dirs = {});

/// The same for a text held in memory; INCLUDE names are taken from the current
/// directory, which is then the scene's directory.
SceneText
expand_scene_text(const std::string &text, const std::string &name);
} // namespace plydem
