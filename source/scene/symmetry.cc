#include <plydem/scene/symmetry.h>

#include <cmath>
#include <sstream>

namespace plydem
{
namespace
{
/// The fibres run along or across the axes: 0° or 90° (mod 180°), to 1e-9 rad.
bool
on_axes(const double degrees)
{
  return std::abs(std::sin(2 * degrees * M_PI / 180)) < 1e-9;
}
} // namespace

std::vector<std::string>
false_symmetries(const Scene &scene)
{
  std::vector<std::string> messages;
  for (const BoundaryConditionSpec &bc : scene.boundary_conditions)
  {
    if (bc.type != BoundaryConditionSpec::Type::symmetry)
      continue;
    for (unsigned int d = 0; d < 2; ++d)
    {
      if (!bc.components[d])
        continue;
      std::ostringstream plies;
      unsigned int n = 0;
      for (unsigned int p = 0; p < scene.plies.size(); ++p)
        if (!on_axes(scene.plies[p].angle_degrees))
          plies << (n++ ? ", " : "") << p + 1 << " (" << scene.plies[p].angle_degrees << "°)";
      if (n == 0)
        continue;
      const char axis = "xy"[d];
      messages.push_back(
          "'" + bc.section + "' (symmetry, the " + axis +
          " component) is a mirror plane normal to " + axis + " that " +
          (n > 1 ? "plies " : "ply ") + plies.str() + " do" + (n > 1 ? "" : "es") +
          " not have: fibres at +θ reflect into −θ, so the model is "
          "another laminate than the layup (a quarter of a quasi-isotropic plate forces its "
          "±45° delaminations onto the axes); model the whole plate");
    }
  }
  return messages;
}
} // namespace plydem
