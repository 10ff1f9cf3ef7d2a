#include <plydem/scene/materials.h>
#include <plydem/scene/parameters.h>
#include <plydem/scene/text.h>
#include <plydem/scene/time_function.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace plydem
{
namespace
{
using dealii::ExcMessage;
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

constexpr unsigned int n_bc_slots = 8;
constexpr unsigned int n_load_slots = 4;
constexpr unsigned int n_velocity_slots = 2;
constexpr double max_double = std::numeric_limits<double>::max();

/// What --print-parameters shows of one entry.
struct EntryInfo
{
  std::string section, name, default_value, allowed, unit, doc;
};

/// Declares every entry in one place; records it for the Markdown listing.
class Declarations
{
public:
  explicit Declarations(ParameterHandler &prm) : prm(prm)
  {
  }

  void
  enter(const std::string &s)
  {
    prm.enter_subsection(s);
    path.push_back(s);
  }
  void
  leave()
  {
    prm.leave_subsection();
    path.pop_back();
  }

  void
  add(const std::string &name,
      const std::string &default_value,
      const Patterns::PatternBase &pattern,
      const std::string &unit,
      const std::string &doc)
  {
    prm.declare_entry(name, default_value, pattern, (unit.empty() ? "" : "[" + unit + "] ") + doc);
    std::string section;
    for (const auto &p : path)
      section += (section.empty() ? "" : " / ") + p;
    entries.push_back({section, name, default_value, pattern.description(), unit, doc});
  }

  std::vector<EntryInfo> entries;

private:
  ParameterHandler &prm;
  std::vector<std::string> path;
};

std::string
preset_names()
{
  std::string s;
  for (const auto &m : material_presets())
    s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

void
declare_all(Declarations &d)
{
  const Patterns::Double positive(0, max_double);
  const Patterns::Double any_double;
  const Patterns::Anything anything;
  const Patterns::List double_list(Patterns::Double(0, max_double), 0, 1000);
  const Patterns::List integer_list(Patterns::Integer(1), 0, 1000);

  d.enter("Laminate");
  d.add("Length x", "0.1", positive, "m",
        "In-plane size of the laminate along x (it spans [0, Lx]).");
  d.add("Length y", "0.1", positive, "m", "In-plane size along y (it spans [0, Ly]).");
  d.add("Layup", "[0/90]s", anything, "degrees",
        "Fibre angles from the bottom ply (z = 0) up, separated by '/'. '90_2' repeats an angle, "
        "'+-45' stands for 45/-45, a bracketed group followed by 's' is mirrored "
        "(symmetric layup) and by a number is repeated: [0/90]s = 0/90/90/0.");
  d.add("Ply thickness", "0.25e-3", positive, "m",
        "Thickness of every ply not listed in 'Ply thicknesses'.");
  d.add("Ply thicknesses", "", double_list, "m",
        "Optional per-ply thicknesses, bottom first; empty or one value per ply.");
  d.add("Material", "T300/976", anything, "",
        "Material of every ply not listed in 'Ply materials': a preset (" + preset_names() +
            ") or the Name of the 'User material'.");
  d.add("Ply materials", "", Patterns::List(anything, 0, 1000), "",
        "Optional per-ply material names, bottom first; empty or one per ply.");
  d.leave();

  d.enter("User material");
  d.add("Name", "user", anything, "", "Name by which plies refer to this material.");
  d.add("E1", "139.3e9", positive, "Pa", "Young's modulus along the fibres.");
  d.add("E2", "9.7e9", positive, "Pa", "Young's modulus in-plane, transverse to the fibres.");
  d.add("E3", "9.7e9", positive, "Pa", "Young's modulus through the thickness.");
  d.add("G12", "5.58e9", positive, "Pa", "In-plane shear modulus.");
  d.add("G13", "5.58e9", positive, "Pa", "Transverse shear modulus in the 1-3 plane.");
  d.add("G23", "3.46e9", positive, "Pa", "Transverse shear modulus in the 2-3 plane.");
  d.add("nu12", "0.3", Patterns::Double(-1, 1), "",
        "Poisson ratio nu12 (strain in 2 from stress in 1).");
  d.add("nu13", "0.3", Patterns::Double(-1, 1), "", "Poisson ratio nu13.");
  d.add("nu23", "0.4", Patterns::Double(-1, 1), "", "Poisson ratio nu23.");
  d.add("Density", "1540", positive, "kg/m^3", "Mass density.");
  const char *strength_names[9][2] = {
      {"Xt", "tensile strength along the fibres"},
      {"Xc", "compressive strength along the fibres (magnitude)"},
      {"Yt", "in-plane transverse tensile strength"},
      {"Yc", "in-plane transverse compressive strength (magnitude)"},
      {"Zt", "through-thickness tensile strength"},
      {"Zc", "through-thickness compressive strength (magnitude)"},
      {"S12", "in-plane shear strength"},
      {"S13", "transverse shear strength in the 1-3 plane"},
      {"S23", "transverse shear strength in the 2-3 plane"}};
  for (const auto &sn : strength_names)
    d.add(sn[0], "0", Patterns::Double(0, max_double), "Pa",
          std::string("Hoffman ") + sn[1] + "; 0 for all nine: no plasticity for this material.");
  d.leave();

  d.enter("Mesh");
  d.add("Cell type", "hexahedron", Patterns::Selection("hexahedron|wedge"), "",
        "Cell shape of every ply: hexahedra, or wedges (prisms) from splitting each hexahedron "
        "in-plane along a diagonal.");
  d.add("Polynomial degree", "1", Patterns::Integer(1, 2), "",
        "Degree of the Lagrange elements (FE_Q or FE_WedgeP).");
  d.add("Cells in x", "10", Patterns::Integer(1), "",
        "Cells along x in every ply not listed in 'Ply cells in x'.");
  d.add("Cells in y", "10", Patterns::Integer(1), "",
        "Cells along y in every ply not listed in 'Ply cells in y'.");
  d.add("Cells per ply thickness", "1", Patterns::Integer(1), "",
        "Cells through the thickness of each ply.");
  d.add("Ply cells in x", "", integer_list, "",
        "Optional per-ply cells along x, bottom first (adjacent plies may differ: non-matching "
        "meshes).");
  d.add("Ply cells in y", "", integer_list, "", "Optional per-ply cells along y, bottom first.");
  d.add("Grading", "none", Patterns::Selection("none|point|line x|line y"), "",
        "In-plane grading: towards the 'Grading point' in x and y, or in x only towards the line "
        "x = x0 ('line x'), or in y only ('line y').");
  d.add("Grading point", "0, 0", Patterns::List(Patterns::Double(), 2, 2), "m",
        "x0, y0 of the grading.");
  d.add("Grading exponent", "1", Patterns::Double(1, 10), "",
        "p in x = x0 + L s^p (s uniform in [0,1] on each side of x0): 1 is uniform, larger values "
        "concentrate cells at x0 (the smallest cell is about (1/n)^p of the side).");
  d.add(
      "Random distortion", "0", Patterns::Double(0, 0.3), "",
      "Moves every vertex by a reproducible random amount up to this fraction of the neighbouring "
      "cell size, along the directions that keep the outer faces and the ply faces plane (for "
      "robustness studies of distorted meshes).");
  d.leave();

  d.enter("Interfaces");
  // Every entry but the last two takes one value for all interfaces or one per interface,
  // bottom first (interface k joins plies k and k + 1).
  const std::string per = " One value for every interface, or one per interface, bottom first "
                          "(interface k joins plies k and k + 1).";
  auto list_of_doubles = [](double lo, double hi)
  { return Patterns::List(Patterns::Double(lo, hi), 1, 1000); };
  d.add("Law", "tied",
        Patterns::List(Patterns::Selection("tied|free|mi-crisfield|benzeggagh-kenane"), 1, 1000),
        "",
        "How adjacent plies are joined: 'tied' bonds them with face-to-face penalty springs; "
        "'free' leaves them unconnected; 'mi-crisfield' is the coupled mode I/II bilinear damage "
        "law of the paper (eqs. 7-19) and 'benzeggagh-kenane' the B-K mixed-mode bilinear law "
        "(Camanho & Davila 2002), both with penalty contact in compression and Coulomb friction "
        "once debonded. The penalty stiffnesses below are the undamaged stiffnesses of the laws." +
            per +
            " E.g. 'tied, benzeggagh-kenane, tied': only the middle interface of four plies "
            "can delaminate, and only it pays for a debonding law.");
  d.add("Normal stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty stiffness normal to the interface; 0 takes 'Penalty factor' x E3 / t with t the "
        "thinner of the two plies." +
            per);
  d.add("Tangential stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty stiffness tangential to the interface; 0 takes 'Penalty factor' x G13 / t." + per);
  d.add("Penalty factor", "50", list_of_doubles(1, max_double), "",
        "alpha in K = alpha E / t (Turon et al. 2007: alpha >= 50 keeps the added compliance "
        "near 2 %)." +
            per);
  d.add("Normal strength", "0", list_of_doubles(0, max_double), "Pa",
        "Interlaminar tensile strength sigma_N (debonding laws)." + per);
  d.add("Shear strength", "0", list_of_doubles(0, max_double), "Pa",
        "Interlaminar shear strength sigma_T (debonding laws)." + per);
  d.add("Mode I fracture energy", "0", list_of_doubles(0, max_double), "J/m^2",
        "G_Ic (debonding laws)." + per);
  d.add("Mode II fracture energy", "0", list_of_doubles(0, max_double), "J/m^2",
        "G_IIc (debonding laws)." + per);
  d.add("BK exponent", "2", list_of_doubles(0.1, 100), "",
        "eta of the Benzeggagh-Kenane criterion." + per);
  d.add("Friction coefficient", "0.3", list_of_doubles(0, 10), "",
        "Coulomb coefficient mu of debonded plies in contact (paper eq. 10)." + per);
  d.add("Contact stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty alpha_N against interpenetration and alpha_T of the stick predictor after "
        "debonding; 0 takes the normal and the tangential stiffness." +
            per);
  d.add("Initial crack", "", anything, "",
        "Expression in x, y, z (reference coordinates): the interface points where it is non-zero "
        "start debonded (a pre-crack, e.g. 'x < 0.0329' for a DCB); empty: none. Debonding laws "
        "only.");
  d.add("Quadrature", "nodal", Patterns::Selection("nodal|gauss"), "",
        "Integration of the interface over the faces of the finer ply: 'nodal' (Newton-Cotes / "
        "Gauss-Lobatto points at the face nodes, one point per node; free of the traction "
        "oscillations of Gauss integration, Schellekens & de Borst 1993) or 'gauss'. Degree-2 "
        "wedge faces always use Gauss points.");
  d.leave();

  for (unsigned int i = 1; i <= n_bc_slots; ++i)
  {
    d.enter("Boundary condition " + std::to_string(i));
    d.add("Type", "none", Patterns::Selection("none|fixed|symmetry|displacement|velocity"), "",
          "none; fixed (selected components zero); symmetry (the component normal to the "
          "plane named in Components is zero); displacement or velocity (selected components "
          "follow Value x Time function).");
    d.add("Region", "", anything, "",
          "Expression in x, y, z (reference coordinates, m); the condition applies to every "
          "node where it is non-zero, e.g. 'x < 1e-9' or 'abs(y - 0.05) < 1e-9 && z > 0'.");
    d.add("Components", "x, y, z", Patterns::MultipleSelection("x|y|z"), "",
          "Constrained components; for 'symmetry' exactly one: the normal of the plane.");
    d.add("Value", "0, 0, 0", Patterns::List(Patterns::Double(), 3, 3), "m or m/s",
          "Prescribed displacement or velocity vector (only the selected components are used).");
    d.add("Time function", "constant", anything, "",
          "Amplitude: constant, ramp(t1), triangle(tp, te), table(t0:a0, t1:a1, ...) or "
          "expr(EXPRESSION in t).");
    d.leave();
  }
  for (unsigned int i = 1; i <= n_load_slots; ++i)
  {
    d.enter("Load " + std::to_string(i));
    d.add("Type", "none", Patterns::Selection("none|point|patch|pressure"), "",
          "none; point (Force at the node nearest Point); patch (total Force spread over the "
          "boundary faces in Region in proportion to area); pressure (Pressure on the "
          "boundary faces in Region, along the inward reference normal).");
    d.add("Region", "", anything, "",
          "Expression in x, y, z selecting boundary faces by their centres.");
    d.add("Point", "0, 0, 0", Patterns::List(Patterns::Double(), 3, 3), "m",
          "Where a point load acts.");
    d.add("Force", "0, 0, 0", Patterns::List(Patterns::Double(), 3, 3), "N",
          "Force vector of a point or patch load, times the time function.");
    d.add("Pressure", "0", any_double, "Pa",
          "Pressure of a pressure load, times the time function.");
    d.add("Time function", "constant", anything, "",
          "Amplitude: constant, ramp(t1), triangle(tp, te), table(t0:a0, t1:a1, ...) or "
          "expr(EXPRESSION in t).");
    d.leave();
  }
  for (unsigned int i = 1; i <= n_velocity_slots; ++i)
  {
    d.enter("Initial velocity " + std::to_string(i));
    d.add("Region", "", anything, "",
          "Expression in x, y, z; empty: this initial velocity is unused.");
    d.add("Velocity x", "0", anything, "m/s", "x component: an expression in x, y, z.");
    d.add("Velocity y", "0", anything, "m/s", "y component: an expression in x, y, z.");
    d.add("Velocity z", "0", anything, "m/s", "z component: an expression in x, y, z.");
    d.leave();
  }
  d.enter("Plasticity");
  d.add("Model", "elastic", Patterns::Selection("elastic|hoffman"), "",
        "'hoffman': Hoffman anisotropic plasticity (backward Euler return mapping) in every ply "
        "whose material has strengths; 'elastic': none (a ply without strengths is always elastic "
        "and costs nothing extra).");
  d.add("Tolerance", "1e-12", Patterns::Double(1e-15, 1e-3), "",
        "Newton tolerance on |Phi|, the Hoffman function minus one (dimensionless).");
  d.add("Maximum iterations", "50", Patterns::Integer(1, 1000), "",
        "Newton iterations on the plastic multiplier before the increment is split.");
  d.add("Maximum substeps", "64", Patterns::Integer(1, 65536), "",
        "The strain increment is split into 2, 4, ... up to this many parts when Newton fails; "
        "a point that still fails stops the run (exit code 3).");
  d.add("Hardening", "0", Patterns::Double(0, max_double), "",
        "h of linear isotropic hardening: all nine strengths are multiplied by 1 + h kappa, kappa "
        "the equivalent plastic strain; 0 is perfect plasticity.");
  d.leave();

  d.enter("Time");
  d.add("End time", "1e-5", positive, "s", "Simulated time at which the run stops.");
  d.add("Time step", "0", Patterns::Double(0, max_double), "s",
        "0: automatic (Safety factor x the stable step of elements and interface springs); "
        "otherwise this fixed step, which must not exceed the stable one.");
  d.add("Safety factor", "0.9", Patterns::Double(0.01, 1), "",
        "Fraction of the stable time step used by the automatic step.");
  d.add("Damping", "0", Patterns::Double(0, max_double), "1/s",
        "Mass-proportional damping coefficient c (force -c M v), for quasi-static runs; "
        "critical damping of a mode of angular frequency w is c = 2 w.");
  d.add("Threads", "0", Patterns::Integer(0, 256), "",
        "Threads of the explicit step; 0: all cores.");
  d.leave();

  d.enter("Output");
  d.add("Directory", "output", anything, "",
        "Where VTU/PVD, history.csv and summary.json are written.");
  d.add("Write VTU", "true", Patterns::Bool(), "",
        "Write VTU/PVD fields of the plies and interfaces.");
  d.add("VTU interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between VTU frames; 0: the first and the last state only.");
  d.add("History interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between history.csv rows; 0: every step.");
  d.add("Progress interval", "2", Patterns::Double(0, max_double), "s (wall clock)",
        "Wall-clock time between progress lines.");
  d.add("Checkpoint interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between checkpoints (checkpoint.h5 in the output directory, from "
        "which `plydem --restart` continues the run); 0: none by simulated time.");
  d.add("Checkpoint wall interval", "0", Patterns::Double(0, max_double), "s (wall clock)",
        "Wall-clock time between checkpoints; 0: none by wall-clock time. A checkpoint is "
        "also written when the run is interrupted (SIGINT, SIGTERM).");
  d.add("Probes", "", anything, "m",
        "Named probe points whose displacement goes into history.csv: "
        "'name: x, y, z; name2: x, y, z'. Each reads the node nearest the point.");
  d.leave();
}

std::vector<std::string>
split(const std::string &s, const char sep)
{
  return split_trimmed(s, sep);
}

std::array<double, 3>
get_vector(ParameterHandler &prm, const std::string &name)
{
  const auto items = split(prm.get(name), ',');
  std::array<double, 3> v{};
  for (unsigned int i = 0; i < 3; ++i)
    v[i] = std::stod(items[i]);
  return v;
}

void
check_expression(const std::string &expr, const std::string &entry)
{
  AssertThrow(!expr.empty(),
              ExcMessage("entry '" + entry + "' is empty; it needs an expression in x, y, z"));
  try
  {
    dealii::FunctionParser<3> f;
    f.initialize("x,y,z", expr, {{"pi", M_PI}});
    (void)f.value(dealii::Point<3>(0.1, 0.2, 0.3));
  }
  catch (...)
  {
    AssertThrow(false, ExcMessage("entry '" + entry + "' = '" + expr +
                                  "' is not a valid expression in x, y, z"));
  }
}

/// Expands '_n' repeats and '+-' pairs of one token list without brackets.
void
expand_tokens(const std::string &body, std::vector<double> &out, const std::string &text)
{
  for (const auto &tok : split(body, '/'))
  {
    AssertThrow(!tok.empty(), ExcMessage("layup '" + text + "': empty ply angle"));
    std::string angle = tok;
    unsigned int n = 1;
    if (const auto u = tok.find('_'); u != std::string::npos)
    {
      angle = tok.substr(0, u);
      try
      {
        n = std::stoul(tok.substr(u + 1));
      }
      catch (...)
      {
        n = 0;
      }
      AssertThrow(n > 0, ExcMessage("layup '" + text + "': bad repeat in '" + tok + "'"));
    }
    bool pm = false;
    if (angle.rfind("+-", 0) == 0 || angle.rfind("±", 0) == 0)
    {
      pm = true;
      angle = angle.substr(angle[0] == '+' ? 2 : std::string("±").size());
    }
    double a = 0;
    AssertThrow(parse_number(angle, a),
                ExcMessage("layup '" + text + "': '" + tok + "' is not an angle in degrees"));
    for (unsigned int i = 0; i < n; ++i)
    {
      out.push_back(a);
      if (pm)
        out.push_back(-a);
    }
  }
}

Scene
build_scene(ParameterHandler &prm, const std::string &file)
{
  Scene s;
  s.file = file;

  prm.enter_subsection("User material");
  OrthotropicMaterial user;
  user.name = prm.get("Name");
  user.E1 = prm.get_double("E1");
  user.E2 = prm.get_double("E2");
  user.E3 = prm.get_double("E3");
  user.G12 = prm.get_double("G12");
  user.G13 = prm.get_double("G13");
  user.G23 = prm.get_double("G23");
  user.nu12 = prm.get_double("nu12");
  user.nu13 = prm.get_double("nu13");
  user.nu23 = prm.get_double("nu23");
  user.density = prm.get_double("Density");
  user.strengths.Xt = prm.get_double("Xt");
  user.strengths.Xc = prm.get_double("Xc");
  user.strengths.Yt = prm.get_double("Yt");
  user.strengths.Yc = prm.get_double("Yc");
  user.strengths.Zt = prm.get_double("Zt");
  user.strengths.Zc = prm.get_double("Zc");
  user.strengths.S12 = prm.get_double("S12");
  user.strengths.S13 = prm.get_double("S13");
  user.strengths.S23 = prm.get_double("S23");
  user.source = "user material in " + file;
  prm.leave_subsection();
  std::map<std::string, OrthotropicMaterial> known;
  for (const auto &m : material_presets())
    known[m.name] = m;
  known[user.name] = user;

  prm.enter_subsection("Laminate");
  s.length_x = prm.get_double("Length x");
  s.length_y = prm.get_double("Length y");
  AssertThrow(s.length_x > 0 && s.length_y > 0,
              ExcMessage("entries 'Laminate / Length x' and 'Length y' = " + prm.get("Length x") +
                         ", " + prm.get("Length y") + " must be > 0"));
  const std::string layup = prm.get("Layup");
  const auto angles = parse_layup(layup);
  const double thickness = prm.get_double("Ply thickness");
  const auto thick = split(prm.get("Ply thicknesses"), ',');
  const std::string material = prm.get("Material");
  const auto mats = split(prm.get("Ply materials"), ',');
  prm.leave_subsection();

  prm.enter_subsection("Mesh");
  s.mesh.cell_type = prm.get("Cell type") == "wedge" ? CellType::wedge : CellType::hexahedron;
  s.mesh.degree = prm.get_integer("Polynomial degree");
  const unsigned int nx = prm.get_integer("Cells in x"), ny = prm.get_integer("Cells in y");
  const unsigned int nz = prm.get_integer("Cells per ply thickness");
  const auto pnx = split(prm.get("Ply cells in x"), ',');
  const auto pny = split(prm.get("Ply cells in y"), ',');
  const std::string grading = prm.get("Grading");
  s.mesh.grading.kind = grading == "point"    ? GradingSpec::Kind::point
                        : grading == "line x" ? GradingSpec::Kind::line_x
                        : grading == "line y" ? GradingSpec::Kind::line_y
                                              : GradingSpec::Kind::none;
  const auto gp = split(prm.get("Grading point"), ',');
  s.mesh.grading.point = {{std::stod(gp[0]), std::stod(gp[1])}};
  s.mesh.grading.exponent = prm.get_double("Grading exponent");
  s.mesh.distortion = prm.get_double("Random distortion");
  prm.leave_subsection();

  const std::size_t n_plies = angles.size();
  auto check_list = [&](const std::vector<std::string> &list, const std::string &entry)
  {
    const std::size_t n = (list.size() == 1 && list[0].empty()) ? 0 : list.size();
    AssertThrow(n == 0 || n == n_plies,
                ExcMessage("entry '" + entry + "' has " + std::to_string(n) +
                           " values but the layup '" + layup + "' has " + std::to_string(n_plies) +
                           " plies; give none or one per ply"));
    return n > 0;
  };
  const bool has_thick = check_list(thick, "Laminate / Ply thicknesses");
  const bool has_mats = check_list(mats, "Laminate / Ply materials");
  const bool has_nx = check_list(pnx, "Mesh / Ply cells in x");
  const bool has_ny = check_list(pny, "Mesh / Ply cells in y");
  for (std::size_t p = 0; p < n_plies; ++p)
  {
    PlySpec ply;
    ply.angle_degrees = angles[p];
    ply.thickness = has_thick ? std::stod(thick[p]) : thickness;
    AssertThrow(ply.thickness > 0,
                ExcMessage("entry 'Laminate / Ply thicknesses': ply " + std::to_string(p + 1) +
                           " has thickness " + (has_thick ? thick[p] : std::to_string(thickness)) +
                           "; it must be > 0"));
    ply.material = has_mats ? mats[p] : material;
    const auto it = known.find(ply.material);
    AssertThrow(
        it != known.end(),
        ExcMessage(
            "entry '" + std::string(has_mats ? "Laminate / Ply materials" : "Laminate / Material") +
            "' = '" + ply.material + "' is not a known material; allowed: " + preset_names() +
            ", " + user.name + " (User material / Name)"));
    s.materials[ply.material] = it->second;
    ply.cells_x = has_nx ? std::stoul(pnx[p]) : nx;
    ply.cells_y = has_ny ? std::stoul(pny[p]) : ny;
    ply.cells_z = nz;
    s.plies.push_back(ply);
  }
  for (const auto &[name, m] : s.materials)
  {
    try
    {
      (void)ply_stiffness(m);
    }
    catch (dealii::ExceptionBase &e)
    {
      std::ostringstream msg;
      e.print_info(msg);
      AssertThrow(false,
                  ExcMessage("Material '" + name + "' (" +
                             (name == user.name ? "User material" : "preset") + "): " + msg.str()));
    }
  }

  prm.enter_subsection("Interfaces");
  {
    // One value for all interfaces or one per interface.
    const std::size_t n_interfaces = n_plies > 0 ? n_plies - 1 : 0;
    auto values = [&](const std::string &entry)
    {
      std::vector<std::string> v = split_trimmed(prm.get(entry), ',');
      AssertThrow(v.size() == 1 || v.size() == n_interfaces,
                  ExcMessage("entry 'Interfaces / " + entry + "' has " + std::to_string(v.size()) +
                             " values but the layup '" + layup + "' has " +
                             std::to_string(n_interfaces) +
                             " interfaces; give one value for all or one per interface"));
      return v;
    };
    auto number = [&](const std::vector<std::string> &v, std::size_t k)
    {
      double x = 0;
      parse_number(v[v.size() == 1 ? 0 : k], x);
      return x;
    };
    const auto laws = values("Law"), normal_strength = values("Normal strength"),
               shear_strength = values("Shear strength"), G_Ic = values("Mode I fracture energy"),
               G_IIc = values("Mode II fracture energy"), eta = values("BK exponent"),
               mu = values("Friction coefficient"), contact = values("Contact stiffness"),
               k_n = values("Normal stiffness"), k_t = values("Tangential stiffness"),
               alpha = values("Penalty factor");
    const std::string crack = prm.get("Initial crack");
    if (!crack.empty())
      check_expression(crack, "Interfaces / Initial crack");
    const bool nodal = prm.get("Quadrature") == "nodal";
    for (std::size_t k = 0; k < n_interfaces; ++k)
    {
      InterfaceSpec is;
      const std::string &law = laws[laws.size() == 1 ? 0 : k];
      is.law = law == "free"                ? InterfaceSpec::Law::free
               : law == "mi-crisfield"      ? InterfaceSpec::Law::mi_crisfield
               : law == "benzeggagh-kenane" ? InterfaceSpec::Law::benzeggagh_kenane
                                            : InterfaceSpec::Law::tied;
      is.normal_strength = number(normal_strength, k);
      is.shear_strength = number(shear_strength, k);
      is.G_Ic = number(G_Ic, k);
      is.G_IIc = number(G_IIc, k);
      is.bk_exponent = number(eta, k);
      is.friction = number(mu, k);
      is.contact_stiffness = number(contact, k);
      is.normal_stiffness = number(k_n, k);
      is.tangential_stiffness = number(k_t, k);
      is.penalty_factor = number(alpha, k);
      is.initial_crack = crack;
      is.nodal_quadrature = nodal;
      if (is.law == InterfaceSpec::Law::mi_crisfield ||
          is.law == InterfaceSpec::Law::benzeggagh_kenane)
        AssertThrow(is.normal_strength > 0 && is.shear_strength > 0 && is.G_Ic > 0 && is.G_IIc > 0,
                    ExcMessage("entry 'Interfaces / Law' = '" + law + "' (interface " +
                               std::to_string(k + 1) +
                               ") needs 'Normal strength', 'Shear strength', 'Mode I fracture "
                               "energy' and 'Mode II fracture energy' > 0 there"));
      s.interfaces.push_back(is);
    }
  }
  prm.leave_subsection();

  for (unsigned int i = 1; i <= n_bc_slots; ++i)
  {
    const std::string section = "Boundary condition " + std::to_string(i);
    prm.enter_subsection(section);
    const std::string type = prm.get("Type");
    if (type != "none")
    {
      BoundaryConditionSpec bc;
      bc.section = section;
      bc.type = type == "fixed"          ? BoundaryConditionSpec::Type::fixed
                : type == "symmetry"     ? BoundaryConditionSpec::Type::symmetry
                : type == "displacement" ? BoundaryConditionSpec::Type::displacement
                                         : BoundaryConditionSpec::Type::velocity;
      bc.region = prm.get("Region");
      check_expression(bc.region, section + " / Region");
      const std::string comps = prm.get("Components");
      bc.components = {{comps.find('x') != std::string::npos, comps.find('y') != std::string::npos,
                        comps.find('z') != std::string::npos}};
      const unsigned int n_comp = bc.components[0] + bc.components[1] + bc.components[2];
      AssertThrow(n_comp > 0, ExcMessage("entry '" + section +
                                         " / Components' is empty; "
                                         "allowed: a selection of x, y, z"));
      AssertThrow(bc.type != BoundaryConditionSpec::Type::symmetry || n_comp == 1,
                  ExcMessage("entry '" + section + " / Components' = '" + comps +
                             "': a symmetry condition needs exactly one component, the plane "
                             "normal (x, y or z)"));
      bc.value = get_vector(prm, "Value");
      bc.time_function = prm.get("Time function");
      (void)TimeFunction(bc.time_function, section + " / Time function");
      s.boundary_conditions.push_back(bc);
    }
    prm.leave_subsection();
  }
  for (unsigned int i = 1; i <= n_load_slots; ++i)
  {
    const std::string section = "Load " + std::to_string(i);
    prm.enter_subsection(section);
    const std::string type = prm.get("Type");
    if (type != "none")
    {
      LoadSpec load;
      load.section = section;
      load.type = type == "point"   ? LoadSpec::Type::point
                  : type == "patch" ? LoadSpec::Type::patch
                                    : LoadSpec::Type::pressure;
      load.region = prm.get("Region");
      if (load.type != LoadSpec::Type::point)
        check_expression(load.region, section + " / Region");
      load.point = get_vector(prm, "Point");
      load.force = get_vector(prm, "Force");
      load.pressure = prm.get_double("Pressure");
      load.time_function = prm.get("Time function");
      (void)TimeFunction(load.time_function, section + " / Time function");
      s.loads.push_back(load);
    }
    prm.leave_subsection();
  }
  for (unsigned int i = 1; i <= n_velocity_slots; ++i)
  {
    const std::string section = "Initial velocity " + std::to_string(i);
    prm.enter_subsection(section);
    InitialVelocitySpec iv;
    iv.section = section;
    iv.region = prm.get("Region");
    if (!iv.region.empty())
    {
      check_expression(iv.region, section + " / Region");
      const char *names[3] = {"Velocity x", "Velocity y", "Velocity z"};
      for (unsigned int c = 0; c < 3; ++c)
      {
        iv.velocity[c] = prm.get(names[c]);
        check_expression(iv.velocity[c], section + " / " + names[c]);
      }
      s.initial_velocities.push_back(iv);
    }
    prm.leave_subsection();
  }
  prm.enter_subsection("Plasticity");
  s.plasticity.enabled = prm.get("Model") == "hoffman";
  s.plasticity.tolerance = prm.get_double("Tolerance");
  s.plasticity.max_iterations = prm.get_integer("Maximum iterations");
  s.plasticity.max_substeps = prm.get_integer("Maximum substeps");
  s.plasticity.hardening = prm.get_double("Hardening");
  prm.leave_subsection();
  if (s.plasticity.enabled)
    for (const auto &[name, m] : s.materials)
    {
      const auto &st = m.strengths;
      const int n_set = (st.Xt > 0) + (st.Xc > 0) + (st.Yt > 0) + (st.Yc > 0) + (st.Zt > 0) +
                        (st.Zc > 0) + (st.S12 > 0) + (st.S13 > 0) + (st.S23 > 0);
      AssertThrow(
          n_set == 0 || n_set == 9,
          ExcMessage("Material '" + name + "': " + std::to_string(n_set) +
                     " of the nine Hoffman strengths are set; set all nine (User material / Xt ... "
                     "S23) or none"));
      if (n_set == 9)
        (void)make_hoffman_model(ply_stiffness(m), st, 0, 0, 1e-12, 50, 1, name.c_str());
    }

  prm.enter_subsection("Time");
  s.time.end_time = prm.get_double("End time");
  s.time.fixed_step = prm.get_double("Time step");
  s.time.automatic_step = s.time.fixed_step == 0;
  s.time.safety_factor = prm.get_double("Safety factor");
  s.time.damping = prm.get_double("Damping");
  s.time.threads = prm.get_integer("Threads");
  prm.leave_subsection();
  AssertThrow(s.time.end_time > 0, ExcMessage("entry 'Time / End time' must be > 0"));

  prm.enter_subsection("Output");
  s.output.directory = prm.get("Directory");
  s.output.write_vtu = prm.get_bool("Write VTU");
  s.output.vtu_interval = prm.get_double("VTU interval");
  s.output.history_interval = prm.get_double("History interval");
  s.output.progress_seconds = prm.get_double("Progress interval");
  s.output.checkpoint_interval = prm.get_double("Checkpoint interval");
  s.output.checkpoint_wall_seconds = prm.get_double("Checkpoint wall interval");
  AssertThrow(!s.output.directory.empty(), ExcMessage("entry 'Output / Directory' is empty"));
  const std::string probes = prm.get("Probes");
  if (!probes.empty())
    for (const auto &item : split(probes, ';'))
    {
      if (item.empty())
        continue;
      const auto colon = item.find(':');
      const auto xyz = colon == std::string::npos ? std::vector<std::string>()
                                                  : split(item.substr(colon + 1), ',');
      bool ok = colon != std::string::npos && colon > 0 && xyz.size() == 3;
      ProbeSpec probe;
      if (ok)
      {
        probe.name = item.substr(0, colon);
        try
        {
          for (unsigned int c = 0; c < 3; ++c)
            probe.point[c] = std::stod(xyz[c]);
        }
        catch (...)
        {
          ok = false;
        }
      }
      AssertThrow(ok, ExcMessage("entry 'Output / Probes': '" + item +
                                 "' is not of the form 'name: x, y, z'"));
      s.output.probes.push_back(probe);
    }
  prm.leave_subsection();
  return s;
}

/// Every entry's value as read ("Section / Entry", value), in declaration order.
std::vector<std::pair<std::string, std::string>>
entry_values(ParameterHandler &prm, const std::vector<EntryInfo> &entries)
{
  std::vector<std::pair<std::string, std::string>> values;
  for (const EntryInfo &e : entries)
  {
    const std::vector<std::string> sections =
        e.section.empty() ? std::vector<std::string>() : dealii::Utilities::split_string_list(e.section, '/');
    for (const auto &sec : sections)
      prm.enter_subsection(sec);
    values.emplace_back(e.section.empty() ? e.name : e.section + " / " + e.name, prm.get(e.name));
    for (std::size_t i = 0; i < sections.size(); ++i)
      prm.leave_subsection();
  }
  return values;
}

Scene
read_with(const std::function<void(ParameterHandler &)> &parse, const std::string &name)
{
  ParameterHandler prm;
  Declarations d(prm);
  declare_all(d);
  try
  {
    parse(prm);
    Scene scene = build_scene(prm, name);
    scene.entries = entry_values(prm, d.entries);
    return scene;
  }
  catch (dealii::ExceptionBase &e)
  {
    std::ostringstream msg;
    e.print_info(msg);
    std::string text = msg.str();
    while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
      text.pop_back();
    throw InputError("bad input in " + name + ":\n" + text);
  }
  catch (std::exception &e)
  {
    throw InputError("bad input in " + name + ": " + e.what());
  }
}
} // namespace

std::vector<double>
parse_layup(const std::string &text)
{
  std::vector<double> angles;
  std::string rest = text;
  rest.erase(std::remove_if(rest.begin(), rest.end(), ::isspace), rest.end());
  AssertThrow(!rest.empty(),
              ExcMessage("entry 'Laminate / Layup' is empty; it needs at least one ply angle"));
  // Bracket groups with an optional count and 's': [body]Ns or [body]N or [body]s.
  std::size_t pos = 0;
  while (pos < rest.size())
  {
    if (rest[pos] == '/')
    {
      ++pos;
      continue;
    }
    if (rest[pos] == '[')
    {
      const auto close = rest.find(']', pos);
      AssertThrow(close != std::string::npos, ExcMessage("layup '" + text + "': missing ']'"));
      std::vector<double> group;
      expand_tokens(rest.substr(pos + 1, close - pos - 1), group, text);
      std::size_t q = close + 1;
      unsigned int n = 0;
      while (q < rest.size() && std::isdigit(static_cast<unsigned char>(rest[q])))
        n = 10 * n + (rest[q++] - '0');
      std::vector<double> repeated;
      for (unsigned int i = 0; i < std::max(1u, n); ++i)
        repeated.insert(repeated.end(), group.begin(), group.end());
      if (q < rest.size() && rest[q] == 's')
      {
        repeated.insert(repeated.end(), repeated.rbegin(), repeated.rend());
        ++q;
      }
      angles.insert(angles.end(), repeated.begin(), repeated.end());
      pos = q;
    }
    else
    {
      const auto next = rest.find_first_of("[", pos);
      std::string body =
          rest.substr(pos, next == std::string::npos ? std::string::npos : next - pos);
      if (!body.empty() && body.back() == '/')
        body.pop_back();
      expand_tokens(body, angles, text);
      pos = next == std::string::npos ? rest.size() : next;
    }
  }
  AssertThrow(!angles.empty(),
              ExcMessage("entry 'Laminate / Layup' = '" + text + "' has no plies"));
  return angles;
}

Scene
read_scene(const std::string &filename)
{
  {
    std::ifstream in(filename);
    if (!in)
      throw InputError("cannot open the scene file '" + filename + "'");
  }
  return read_with([&](ParameterHandler &prm) { prm.parse_input(filename, "", false, true); },
                   filename);
}

Scene
read_scene_from_string(const std::string &text, const std::string &name)
{
  return read_with([&](ParameterHandler &prm) { prm.parse_input_from_string(text, "", false); },
                   name);
}

void
print_parameters(std::ostream &out)
{
  ParameterHandler prm;
  Declarations d(prm);
  declare_all(d);
  out << "# plydem scene parameters\n\n"
      << "Generated by `plydem --print-parameters`; do not edit by hand "
         "(`scripts/gen-parameters.sh` rewrites this file).\n\n"
      << "A scene is a deal.II parameter file: `subsection NAME` ... `end` blocks holding "
         "`set ENTRY = VALUE` lines. SI units throughout. Entries left out take their "
         "defaults; an unknown entry or a value outside its allowed set is an error.\n"
      << "Boundary condition, Load and Initial velocity sections are numbered slots; a slot "
         "whose Type is 'none' (or whose Region is empty) is unused.\n";
  std::string section;
  for (const auto &e : d.entries)
  {
    const bool slot =
        (e.section.rfind("Boundary condition ", 0) == 0 && e.section != "Boundary condition 1") ||
        (e.section.rfind("Load ", 0) == 0 && e.section != "Load 1") ||
        (e.section.rfind("Initial velocity ", 0) == 0 && e.section != "Initial velocity 1");
    if (e.section != section)
    {
      section = e.section;
      out << "\n## " << section << "\n\n";
      if (slot)
      {
        const std::string base = section.substr(0, section.rfind(' ')) + " 1";
        out << "Same entries and defaults as '" << base << "'.\n";
      }
      else
        out << "| entry | default | allowed | unit | meaning |\n|---|---|---|---|---|\n";
    }
    if (slot)
      continue;
    auto cell = [](std::string s)
    {
      for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2)
        s.replace(i, 1, "\\|");
      return s;
    };
    out << "| " << e.name << " | `" << (e.default_value.empty() ? " " : e.default_value) << "` | "
        << cell(e.allowed) << " | " << cell(e.unit) << " | " << cell(e.doc) << " |\n";
  }
}
} // namespace plydem
