#pragma once
/**
 * @file
 * Whether a scene's symmetry conditions are symmetries of its laminate. A symmetry
 * condition on the x (or y) component models a mirror plane normal to x (y); a ply is
 * mirror-symmetric about such a plane only if its fibres run along or across it (0° or
 * 90°): a +θ ply reflects into a −θ one, so a quarter model of [45/0/−45/90]2s is a
 * different laminate (doc/theory.md §7, "Symmetry conditions").
 */
#include <plydem/scene/scene.h>

#include <string>
#include <vector>

namespace plydem
{
/// One message per symmetry condition whose mirror plane is not a symmetry of every
/// ply, naming the condition, the plane's normal and the plies it does not fit.
std::vector<std::string>
false_symmetries(const Scene &scene);
} // namespace plydem
