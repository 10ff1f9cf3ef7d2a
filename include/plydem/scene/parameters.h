#pragma once
/**
 * @file
 * The parameter file: every entry is declared once (default, allowed values, unit,
 * documentation) and read into a Scene. `plydem --print-parameters` and
 * doc/parameters.md come from the same declarations.
 */
#include <plydem/scene/scene.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace plydem
{
/// Reads and validates a scene file (INCLUDE lines as scene/scene_file.h says; files
/// below @p include_dirs may be included too). Throws InputError (scene/input_error.h).
Scene
read_scene(const std::string &filename, const std::vector<std::string> &include_dirs = {});

/// Same, from the text of a parameter file (@p name is used in messages).
Scene
read_scene_from_string(const std::string &text, const std::string &name = "<string>");

/// Writes every parameter with its default, allowed values, unit and documentation
/// as Markdown.
void
print_parameters(std::ostream &out);

/// Parses a layup such as "[0/90]s", "0/45/-45/90", "[0_2/90]s", "[+-45]2s".
/// Throws ExcMessage on malformed input.
std::vector<double>
parse_layup(const std::string &text);
} // namespace plydem
