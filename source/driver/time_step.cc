#include <plydem/driver/run.h>
#include <plydem/material/orthotropic.h>
#include <plydem/mesh/laminate_mesh.h>
#include <plydem/scene/text.h>
#include <plydem/solver/model.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace plydem
{
namespace
{
/// No fibre composite carries waves faster than about 20 km/s (the fastest, pitch
/// carbon fibres along the fibres, ~ 18 km/s).
constexpr double fastest_real_wave = 2e4;
/// A graded cell this many times smaller than a uniform one is named as a cause.
constexpr double strong_grading = 10;

/// Materials whose waves are faster than any real one: a density far too low (or a
/// modulus far too high) makes every step small.
std::vector<std::string>
material_causes(const Model &model)
{
  std::vector<std::string> causes;
  for (const auto &[name, m] : model.scene.materials)
  {
    const double c = max_wave_speed(ply_stiffness(m), m.density);
    if (c <= fastest_real_wave)
      continue;
    const bool user = m.source.rfind("user material", 0) == 0;
    std::ostringstream s;
    s.precision(3);
    s << (user ? "'User material / Density' = " : "the density of '" + printable(name) + "', ")
      << m.density << " kg/m^3 with E1 = " << m.E1 << " Pa gives waves of " << c
      << " m/s, faster than in any fibre composite (about " << fastest_real_wave << " m/s)";
    causes.push_back(s.str());
  }
  return causes;
}

/// The cell sizes of the ply that limits the step, and a grading that shrinks them.
void
mesh_causes(const Model &model, const Ply &ply, std::vector<std::string> &causes, std::ostream &out)
{
  const Scene &scene = model.scene;
  if (ply.continuum())
  {
    out << "The continuum of the FE/DE regions limits the step: its element step is "
        << ply.dt_element << " s with 'Regions / Continuum cell size' = "
        << scene.regions.cell_size << " m and 'Plies per continuum layer' = "
        << scene.regions.plies_per_layer << " (a layer as thick as its plies)";
    return;
  }
  const PlySpec &spec = scene.plies[ply.index];
  const GradingSpec &g = scene.mesh.grading;
  const char *axis[2] = {"x", "y"};
  // With FE/DE regions the ply covers the discrete box.
  const RegionSpec &r = scene.regions;
  const double length[2] = {r.on ? r.x1 - r.x0 : scene.length_x, r.on ? r.y1 - r.y0 : scene.length_y};
  const unsigned int cells[2] = {spec.cells_x, spec.cells_y};
  std::ostringstream what;
  what.precision(3);
  double h_min = spec.thickness / spec.cells_z;
  what << "'Laminate / Ply thickness' " << spec.thickness << " m over " << spec.cells_z
       << " cells ('Mesh / Cells per ply thickness')";
  for (int a = 0; a < 2; ++a)
  {
    const bool graded =
        g.kind == GradingSpec::Kind::point ||
        (a == 0 ? g.kind == GradingSpec::Kind::line_x : g.kind == GradingSpec::Kind::line_y);
    const double uniform = length[a] / cells[a];
    const double h =
        smallest_interval(graded_coordinates(length[a], cells[a], g.point[a], g.exponent, graded));
    std::ostringstream s;
    s.precision(3);
    if (h * strong_grading < uniform)
    {
      s << "'Mesh / Grading exponent' = " << g.exponent << " with " << cells[a] << " cells along "
        << axis[a] << " makes the smallest cell " << h << " m wide (uniform cells: " << uniform
        << " m)";
      causes.push_back(s.str());
    }
    if (uniform < h_min)
    {
      what.str("");
      what << "'Laminate / Length " << axis[a] << "' = " << length[a] << " m over " << cells[a]
           << " cells ('Mesh / Cells in " << axis[a] << "' or 'Ply cells in " << axis[a] << "')";
      h_min = uniform;
    }
  }
  out << "Ply " << ply.index + 1 << " limits the step: its element step is " << ply.dt_element
      << " s; its smallest cells without grading are " << h_min << " m, from " << what.str()
      << "; its material '" << printable(ply.material.name) << "' carries waves of "
      << max_wave_speed(ply_stiffness(ply.material), ply.material.density) << " m/s";
}

void
interface_causes(const Model &model, std::ostream &out)
{
  if (model.stable_step.limited_by.find("impactor") != std::string::npos)
  {
    out << "The impactor's contact springs limit the step (" << model.stable_step.limited_by
        << "): raise 'Impactor / Mass' or lower 'Impactor / Penalty factor' (now "
        << model.scene.impactor.penalty_factor << ") or 'Impactor / Contact stiffness' (now "
        << model.scene.impactor.contact_stiffness << " N/m^3)";
    return;
  }
  out << "The interface springs limit the step (" << model.stable_step.limited_by
      << "): their penalty stiffness ('Interfaces / Normal stiffness', 'Tangential stiffness', "
         "'Penalty factor', 'Contact stiffness') is";
  for (unsigned int k = 0; k < model.interfaces.size(); ++k)
    out << (k > 0 ? "," : "") << " " << model.interfaces[k].law.normal_stiffness
        << (model.interfaces[k].transition ? " N/m^3 (the transition tie of ply " : " N/m^3 (interface ")
        << model.interfaces[k].paired.below + 1 << ")";
  if (model.scene.regions.on)
    out << "; the transition ties' follows 'Regions / Transition penalty factor' (now "
        << model.scene.regions.penalty_factor << ")";
}
} // namespace

void
check_damping(const Model &model, const double dt)
{
  const double c = model.scene.time.damping;
  // The step scales the velocity by (1 - c dt / 2) / (1 + c dt / 2): beyond c dt = 2
  // it reverses every velocity each step instead of damping it.
  if (!(c * dt > 2))
    return;
  std::ostringstream s;
  s.precision(3);
  s << "bad input in " << printable(model.scene.file) << ": entry 'Time / Damping' = " << c
    << " 1/s with the time step " << dt << " s gives c dt = " << c * dt
    << ", at which each step reverses the velocities instead of damping them; allowed: 0 to 2 "
       "/ dt = "
    << 2 / dt << " 1/s (critical damping of a mode of angular frequency w is c = 2 w)";
  throw InputError(s.str());
}

unsigned long
check_step_count(const Model &model, const double dt)
{
  const TimeSpec &t = model.scene.time;
  // As the run counts them (run_scene).
  const double n = std::ceil(t.end_time / dt - 1e-9);
  if (std::isfinite(dt) && dt > 0 && n >= 1 && n <= max_steps)
    return static_cast<unsigned long>(n);
  std::ostringstream s;
  s.precision(3);
  s << "bad input in " << printable(model.scene.file) << ": ";
  if (!t.automatic_step)
    s << "entry 'Time / Time step' = " << dt << " s gives ";
  else
    s << "the automatic time step (Safety factor " << t.safety_factor << " x the stable step "
      << model.stable_step.combined << " s) is " << dt << " s and gives ";
  s << (std::isnan(n) ? 0.0 : std::max(0.0, n)) << " steps to 'Time / End time' = " << t.end_time
    << " s" << (n >= 1 ? "" : ": the run would do nothing");
  s << "; allowed: from 1 to " << max_steps << " steps, i.e. a step from " << t.end_time / max_steps
    << " s to the end time";
  if (!t.automatic_step)
    s << ", and at most the stable step " << model.stable_step.combined << " s";
  s << ". ";
  if (!t.automatic_step || !(n >= 1))
    throw InputError(s.str() + "Change 'Time / Time step' or 'Time / End time'.");
  std::vector<std::string> causes = material_causes(model);
  if (model.stable_step.interface < model.stable_step.element)
    interface_causes(model, s);
  else
  {
    const Ply *limiting = model.plies.front().get();
    for (const auto &p : model.plies)
      if (p->dt_element < limiting->dt_element)
        limiting = p.get();
    mesh_causes(model, *limiting, causes, s);
  }
  if (!causes.empty())
    s << ". What makes the step small: ";
  for (std::size_t i = 0; i < causes.size(); ++i)
    s << (i > 0 ? "; " : "") << causes[i];
  throw InputError(s.str());
}
} // namespace plydem
