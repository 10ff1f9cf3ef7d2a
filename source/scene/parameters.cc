#include <plydem/scene/materials.h>
#include <plydem/scene/parameters.h>
#include <plydem/scene/scene_file.h>
#include <plydem/scene/text.h>
#include <plydem/scene/time_function.h>

#include <deal.II/base/exceptions.h>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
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
/// Most plies of a layup: as many as the per-ply lists hold.
constexpr unsigned long max_plies = 1000;
/// Ply angles are degrees within one turn either way.
constexpr double max_angle = 360;

/// A value as read, with the name of its entry ("Section / Entry") for messages.
template <typename T> struct Entry
{
  T value{};
  std::string name;
};

/// One numbered slot (a boundary condition, a load or an initial velocity) as read.
struct SlotInput
{
  std::string section; ///< "Boundary condition 2"
  std::string type;
  Entry<std::string> region, components, time_function;
  std::array<double, 3> value{}, point{}, force{};
  double pressure = 0;
  std::array<Entry<std::string>, 3> velocity;
};

/// The entries of 'Interfaces' that take one value for all interfaces or one each.
struct InterfaceLists
{
  Entry<std::string> law, normal_stiffness, tangential_stiffness, penalty_factor, normal_strength,
      shear_strength, G_Ic, G_IIc, eta, friction, contact, released;
};

/// What the file says, entry by entry, before it is checked and combined: entries that
/// need no conversion are bound straight to their place in the Scene.
struct SceneInput
{
  Scene scene;
  OrthotropicMaterial user;
  Entry<std::string> layup, thicknesses, material, materials, ply_cells_x, ply_cells_y;
  Entry<std::string> mesh_file, ply_mesh_files, in_plane_mesh;
  double thickness = 0;
  unsigned int cells_x = 0, cells_y = 0, cells_z = 0;
  InterfaceLists lists;
  Entry<std::string> crack;
  /// 'Interfaces / Quadrature': auto, nodal or gauss.
  std::string quadrature = "auto";
  /// 'Interfaces / Intact points': penalty or tie.
  std::string intact = "penalty";
  /// 'Interfaces / Released contact': kinematic or penalty.
  std::string released_contact = "kinematic";
  std::array<SlotInput, n_bc_slots> bcs;
  std::array<SlotInput, n_load_slots> loads;
  std::array<SlotInput, n_velocity_slots> velocities;
  Entry<std::string> directory, probes;
  Entry<std::string> fracture_plies;
  Entry<std::string> discrete_region;
  /// Where the mesh file entries were set (relative names are taken from there).
  std::string mesh_file_directory, ply_mesh_files_directory;
  Entry<double> continuum_cell_size;
  Entry<unsigned int> plies_per_layer;
};

/// What --print-parameters shows of one entry.
struct EntryInfo
{
  std::string section, name, default_value, allowed, unit, doc;
};

std::vector<std::string>
split(const std::string &s, const char sep)
{
  return split_trimmed(s, sep);
}

/// "x, y, z" (matched by its pattern) as three numbers.
std::array<double, 3>
to_vector(const std::string &text)
{
  const auto items = split(text, ',');
  return {{std::stod(items[0]), std::stod(items[1]), std::stod(items[2])}};
}

/**
 * Declares every entry once (default, pattern, unit, documentation) and binds it to
 * the field it is read into: read() puts each value of a parsed file into its field.
 * The same declarations give the Markdown listing of --print-parameters.
 */
class Declarations
{
public:
  using Setter = std::function<void(const std::string &)>;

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

  /// Declares entry @p name of the current section; @p set stores a value.
  void
  add(const std::string &name,
      const std::string &default_value,
      const Patterns::PatternBase &pattern,
      const std::string &unit,
      const std::string &doc,
      Setter set)
  {
    prm.declare_entry(name, default_value, pattern, (unit.empty() ? "" : "[" + unit + "] ") + doc);
    entries.push_back({section(), name, default_value, pattern.description(), unit, doc});
    bindings.push_back({path, name, pattern.clone(), std::move(set)});
  }

  /// The same, stored as it is (text, a number, a flag).
  template <typename T>
  void
  add(const std::string &name,
      const std::string &default_value,
      const Patterns::PatternBase &pattern,
      const std::string &unit,
      const std::string &doc,
      T &field)
  {
    add(name, default_value, pattern, unit, doc,
        [&field](const std::string &v) { store(v, field); });
  }

  /// The same, with the entry's name kept for messages.
  template <typename T>
  void
  add(const std::string &name,
      const std::string &default_value,
      const Patterns::PatternBase &pattern,
      const std::string &unit,
      const std::string &doc,
      Entry<T> &field)
  {
    field.name = section() + " / " + name;
    add(name, default_value, pattern, unit, doc, field.value);
  }

  /// Stores every value of the parsed @p file in its field, each matched against its
  /// pattern once more: ParameterHandler leaves a value that holds '{' unmatched.
  /// Returns every entry as read ("Section / Entry", value), in declaration order.
  std::vector<std::pair<std::string, std::string>>
  read(const ParameterHandler &file) const
  {
    std::vector<std::pair<std::string, std::string>> values;
    for (const auto &b : bindings)
    {
      const std::string v = file.get(b.path, b.name);
      std::string entry;
      for (const auto &p : b.path)
        entry += p + " / ";
      entry += b.name;
      AssertThrow(b.pattern->match(v),
                  ExcMessage("entry '" + entry + "' = '" + printable(v) +
                             "' does not match the pattern " + b.pattern->description()));
      b.set(v);
      values.emplace_back(entry, v);
    }
    return values;
  }

  std::vector<EntryInfo> entries;

private:
  static void
  store(const std::string &v, std::string &field)
  {
    field = v;
  }
  static void
  store(const std::string &v, double &field)
  {
    field = std::stod(v);
  }
  static void
  store(const std::string &v, unsigned int &field)
  {
    field = static_cast<unsigned int>(std::stoul(v));
  }
  static void
  store(const std::string &v, bool &field)
  {
    field = v == "true" || v == "yes";
  }
  static void
  store(const std::string &v, std::array<double, 3> &field)
  {
    field = to_vector(v);
  }

  std::string
  section() const
  {
    std::string s;
    for (const auto &p : path)
      s += (s.empty() ? "" : " / ") + p;
    return s;
  }

  struct Binding
  {
    std::vector<std::string> path;
    std::string name;
    std::unique_ptr<Patterns::PatternBase> pattern;
    Setter set;
  };
  ParameterHandler &prm;
  std::vector<std::string> path;
  std::vector<Binding> bindings;
};

std::string
preset_names()
{
  std::string s;
  for (const auto &m : material_presets())
    s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

/// Allowed physical sizes: from a micrometre to a kilometre; beyond them volumes,
/// masses and stiffnesses leave the range of doubles or a ply's mesh degenerates.
const Patterns::Double size_pattern(1e-6, 1e3);
const Patterns::Double positive(0, max_double);
const Patterns::Anything anything;
const Patterns::List vector_pattern(Patterns::Double(), 3, 3);

void
declare_laminate(Declarations &d, SceneInput &in)
{
  Scene &s = in.scene;
  d.enter("Laminate");
  d.add("Length x", "0.1", size_pattern, "m",
        "In-plane size of the laminate along x (it spans [0, Lx]).", s.length_x);
  d.add("Length y", "0.1", size_pattern, "m", "In-plane size along y (it spans [0, Ly]).",
        s.length_y);
  d.add("Layup", "[0/90]s", anything, "degrees",
        "Fibre angles from the bottom ply (z = 0) up, separated by '/'. '90_2' repeats an angle, "
        "'+-45' stands for 45/-45, a bracketed group followed by 's' is mirrored "
        "(symmetric layup) and by a number is repeated: [0/90]s = 0/90/90/0. Angles from -360 "
        "to 360, at most 1000 plies.",
        in.layup);
  d.add("Ply thickness", "0.25e-3", size_pattern, "m",
        "Thickness of every ply not listed in 'Ply thicknesses'.", in.thickness);
  d.add("Ply thicknesses", "", Patterns::List(size_pattern, 0, 1000), "m",
        "Optional per-ply thicknesses, bottom first; empty or one value per ply.", in.thicknesses);
  d.add("Material", "T300/976", anything, "",
        "Material of every ply not listed in 'Ply materials': a preset (" + preset_names() +
            ") or the Name of the 'User material'.",
        in.material);
  d.add("Ply materials", "", Patterns::List(anything, 0, 1000), "",
        "Optional per-ply material names, bottom first; empty or one per ply.", in.materials);
  d.leave();
}

void
declare_user_material(Declarations &d, OrthotropicMaterial &m)
{
  const Patterns::Double modulus(0, max_modulus);
  d.enter("User material");
  d.add("Name", "user", anything, "", "Name by which plies refer to this material.", m.name);
  d.add("E1", "139.3e9", modulus, "Pa", "Young's modulus along the fibres.", m.E1);
  d.add("E2", "9.7e9", modulus, "Pa", "Young's modulus in-plane, transverse to the fibres.", m.E2);
  d.add("E3", "9.7e9", modulus, "Pa", "Young's modulus through the thickness.", m.E3);
  d.add("G12", "5.58e9", modulus, "Pa", "In-plane shear modulus.", m.G12);
  d.add("G13", "5.58e9", modulus, "Pa", "Transverse shear modulus in the 1-3 plane.", m.G13);
  d.add("G23", "3.46e9", modulus, "Pa", "Transverse shear modulus in the 2-3 plane.", m.G23);
  d.add("nu12", "0.3", Patterns::Double(-1, 1), "",
        "Poisson ratio nu12 (strain in 2 from stress in 1).", m.nu12);
  d.add("nu13", "0.3", Patterns::Double(-1, 1), "", "Poisson ratio nu13.", m.nu13);
  d.add("nu23", "0.4", Patterns::Double(-1, 1), "", "Poisson ratio nu23.", m.nu23);
  d.add("Density", "1540", positive, "kg/m^3", "Mass density.", m.density);
  auto &st = m.strengths;
  const std::tuple<const char *, const char *, double &> strengths[9] = {
      {"Xt", "tensile strength along the fibres", st.Xt},
      {"Xc", "compressive strength along the fibres (magnitude)", st.Xc},
      {"Yt", "in-plane transverse tensile strength", st.Yt},
      {"Yc", "in-plane transverse compressive strength (magnitude)", st.Yc},
      {"Zt", "through-thickness tensile strength", st.Zt},
      {"Zc", "through-thickness compressive strength (magnitude)", st.Zc},
      {"S12", "in-plane shear strength", st.S12},
      {"S13", "transverse shear strength in the 1-3 plane", st.S13},
      {"S23", "transverse shear strength in the 2-3 plane", st.S23}};
  for (const auto &[name, what, field] : strengths)
    d.add(name, "0", Patterns::Double(0, max_double), "Pa",
          std::string("Hoffman ") + what + "; 0 for all nine: no plasticity for this material.",
          field);
  d.leave();
}

void
declare_mesh(Declarations &d, SceneInput &in)
{
  MeshSpec &m = in.scene.mesh;
  const Patterns::List integer_list(Patterns::Integer(1), 0, 1000);
  d.enter("Mesh");
  d.add("Cell type", "hexahedron", Patterns::Selection("hexahedron|wedge"), "",
        "Cell shape of every ply: hexahedra, or wedges (prisms) from splitting each hexahedron "
        "in-plane along a diagonal.",
        [&m](const std::string &v)
        { m.cell_type = v == "wedge" ? CellType::wedge : CellType::hexahedron; });
  d.add("Polynomial degree", "1", Patterns::Integer(1, 2), "",
        "Degree of the Lagrange elements (FE_Q or FE_WedgeP).", m.degree);
  d.add("Integration", "full", Patterns::Selection("full|reduced"), "",
        "Cell quadrature: 'full' Gauss (degree + 1 points per direction), or 'reduced': one "
        "point per cell with assumed-strain hourglass control (degree-1 hexahedra only; cheaper, "
        "and without the full element's shear locking in bending).",
        [&m](const std::string &v) { m.reduced_integration = v == "reduced"; });
  d.add("Cells in x", "10", Patterns::Integer(1), "",
        "Cells along x in every ply not listed in 'Ply cells in x'.", in.cells_x);
  d.add("Cells in y", "10", Patterns::Integer(1), "",
        "Cells along y in every ply not listed in 'Ply cells in y'.", in.cells_y);
  d.add("Cells per ply thickness", "1", Patterns::Integer(1), "",
        "Cells through the thickness of each ply.", in.cells_z);
  d.add("Ply cells in x", "", integer_list, "",
        "Optional per-ply cells along x, bottom first (adjacent plies may differ: non-matching "
        "meshes).",
        in.ply_cells_x);
  d.add("Ply cells in y", "", integer_list, "", "Optional per-ply cells along y, bottom first.",
        in.ply_cells_y);
  d.add("Mesh file", "", anything, "",
        "An in-plane mesh for every ply not listed in 'Ply mesh files': a Gmsh .msh file (ASCII, "
        "format 2 or 4; relative to the directory of the scene file that sets it) of triangles ('Cell type = wedge') or "
        "quadrilaterals ('hexahedron') in the x-y plane, inside [0, Lx] x [0, Ly], extruded "
        "through each ply in 'Cells per ply thickness' layers; grading and distortion do not "
        "apply to it. Empty: the generated grid.",
        in.mesh_file);
  d.add("Ply mesh files", "", Patterns::List(anything, 0, 1000), "",
        "Optional per-ply in-plane meshes, bottom first: a .msh file, 'grid' for the generated "
        "grid of that ply, or 'fibre-aligned' (see 'In-plane mesh'; plies may differ: "
        "non-matching meshes).",
        in.ply_mesh_files);
  d.add("In-plane mesh", "grid", Patterns::Selection("grid|fibre-aligned"), "",
        "The generated mesh of every ply not given a file: 'grid', the laminate grid of 'Cells "
        "in x' x 'Cells in y', or 'fibre-aligned': plies whose fibres run neither along x nor "
        "along y get a mesh whose cell edges run along and across their fibres (so that matrix "
        "cracks can follow the fibres and fibres can break, doc/theory.md §8f), made with Gmsh "
        "from a lattice of the grid's smallest cell size graded as the grid is ('Grading = "
        "point' or none), the fibre lines carried on to the edges and the pieces there meshed "
        "freely; 0° and 90° plies "
        "keep the grid. Not with 'Random distortion'.",
        in.in_plane_mesh);
  d.add("Grading", "none", Patterns::Selection("none|point|line x|line y"), "",
        "In-plane grading: towards the 'Grading point' in x and y, or in x only towards the line "
        "x = x0 ('line x'), or in y only ('line y').",
        [&m](const std::string &v)
        {
          m.grading.kind = v == "point"    ? GradingSpec::Kind::point
                           : v == "line x" ? GradingSpec::Kind::line_x
                           : v == "line y" ? GradingSpec::Kind::line_y
                                           : GradingSpec::Kind::none;
        });
  d.add("Grading point", "0, 0", Patterns::List(Patterns::Double(), 2, 2), "m",
        "x0, y0 of the grading.",
        [&m](const std::string &v)
        {
          const auto xy = split(v, ',');
          m.grading.point = {{std::stod(xy[0]), std::stod(xy[1])}};
        });
  d.add("Grading exponent", "1", Patterns::Double(1, 10), "",
        "p in x = x0 + L s^p (s uniform in [0,1] on each side of x0): 1 is uniform, larger values "
        "concentrate cells at x0 (the smallest cell is about (1/n)^p of the side).",
        m.grading.exponent);
  d.add(
      "Random distortion", "0", Patterns::Double(0, 0.3), "",
      "Moves every vertex by a reproducible random amount up to this fraction of the neighbouring "
      "cell size, along the directions that keep the outer faces and the ply faces plane (for "
      "robustness studies of distorted meshes).",
      m.distortion);
  d.leave();
}

void
declare_interfaces(Declarations &d, SceneInput &in)
{
  InterfaceLists &l = in.lists;
  // Every entry but the last two takes one value for all interfaces or one per interface,
  // bottom first (interface k joins plies k and k + 1).
  const std::string per = " One value for every interface, or one per interface, bottom first "
                          "(interface k joins plies k and k + 1).";
  auto list_of_doubles = [](double lo, double hi)
  { return Patterns::List(Patterns::Double(lo, hi), 1, 1000); };
  d.enter("Interfaces");
  d.add("Law", "tied",
        Patterns::List(Patterns::Selection("tied|free|mi-crisfield|benzeggagh-kenane"), 1, 1000),
        "",
        "How adjacent plies are joined: 'tied' bonds them with face-to-face penalty springs; "
        "'free' leaves them unconnected, a test switch with no contact either: the plies pass "
        "through each other (unbonded plies that touch: a debonding law with 'Initial crack' "
        "covering the interface); 'mi-crisfield' is the coupled mode I/II bilinear damage "
        "law of the paper (eqs. 7-19) and 'benzeggagh-kenane' the B-K mixed-mode bilinear law "
        "(Camanho & Davila 2002), both with penalty contact in compression and Coulomb friction "
        "once debonded. The penalty stiffnesses below are the undamaged stiffnesses of the laws." +
            per +
            " E.g. 'tied, benzeggagh-kenane, tied': only the middle interface of four plies "
            "can delaminate, and only it pays for a debonding law.",
        l.law);
  d.add("Normal stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty stiffness normal to the interface; 0 takes 'Penalty factor' x E3 / t with t the "
        "thinner of the two plies." +
            per,
        l.normal_stiffness);
  d.add("Tangential stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty stiffness tangential to the interface; 0 takes 'Penalty factor' x G13 / t." + per,
        l.tangential_stiffness);
  d.add("Penalty factor", "50", list_of_doubles(1, max_double), "",
        "alpha in K = alpha E / t (Turon et al. 2007: alpha >= 50 keeps the added compliance "
        "near 2 %)." +
            per,
        l.penalty_factor);
  d.add("Normal strength", "0", list_of_doubles(0, max_double), "Pa",
        "Interlaminar tensile strength sigma_N (debonding laws)." + per, l.normal_strength);
  d.add("Shear strength", "0", list_of_doubles(0, max_double), "Pa",
        "Interlaminar shear strength sigma_T (debonding laws)." + per, l.shear_strength);
  d.add("Mode I fracture energy", "0", list_of_doubles(0, max_double), "J/m^2",
        "G_Ic (debonding laws)." + per, l.G_Ic);
  d.add("Mode II fracture energy", "0", list_of_doubles(0, max_double), "J/m^2",
        "G_IIc (debonding laws)." + per, l.G_IIc);
  d.add("BK exponent", "2", list_of_doubles(0.1, 100), "",
        "eta of the Benzeggagh-Kenane criterion." + per, l.eta);
  d.add("Friction coefficient", "0.3", list_of_doubles(0, 10), "",
        "Coulomb coefficient mu of debonded plies in contact (paper eq. 10)." + per, l.friction);
  d.add("Contact stiffness", "0", list_of_doubles(0, max_double), "N/m^3",
        "Penalty alpha_N against interpenetration and alpha_T of the stick predictor after "
        "debonding; 0 takes the normal and the tangential stiffness." +
            per,
        l.contact);
  d.add("Released contact fraction", "0.125", list_of_doubles(1e-3, 1), "",
        "f: the contact penalty of a point follows its normal damage S from the contact "
        "stiffness alpha_N (intact) to f alpha_N (debonded), alpha_N (1 - S (1 - f)), and the "
        "stick spring of a debonded point is f alpha_T. Debonded plies touch and part again many "
        "times (slapping under impact); central differences keep their energy only where that "
        "contact is well resolved: at the default the claps happen at omega dt <= 0.32 within "
        "the stable step (doc/theory.md §4b, the study in doc/verification.md). A debonded "
        "interface then interpenetrates by p / (f alpha_N) under a pressure p. 1: the full "
        "penalty (the paper's method)." +
            per,
        l.released);
  d.add("Initial crack", "", anything, "",
        "Expression in x, y, z (reference coordinates): the interface points where it is non-zero "
        "start debonded (a pre-crack, e.g. 'x < 0.0329' for a DCB); empty: none. Debonding laws "
        "only.",
        in.crack);
  d.add("Quadrature", "auto", Patterns::Selection("auto|nodal|gauss"), "",
        "Integration of the interface over the faces of the finer ply: 'nodal' (Newton-Cotes / "
        "Gauss-Lobatto points at the face nodes, one point per node; free of the traction "
        "oscillations of Gauss integration, Schellekens & de Borst 1993), 'gauss', or 'auto': "
        "Gauss points for debonding interfaces of degree-2 plies (the convergence study of "
        "doc/performance.md: their peak loads lie within 2 % of corrected beam theory where "
        "nodal points overshoot by up to 20 %), nodal points elsewhere. Degree-2 wedge faces "
        "always use Gauss points.",
        [&in](const std::string &v) { in.quadrature = v; });
  d.add("Intact points", "penalty", Patterns::Selection("penalty|tie"), "",
        "How intact interface points hold the plies together: 'penalty', the springs of the "
        "paper (their stiffness sets the time step, 2.5-14 x below the elements' own), or "
        "'tie': kinematic ties (the slave node follows its partner point on the master face, "
        "its mass and force carried to the master nodes; LS-DYNA's tied contact, Abaqus/"
        "Explicit's *TIE), which cost nothing in the stable step and add no compliance. A tied "
        "interface is then a pure tie; a debonding interface releases a point when its tie "
        "traction reaches the onset criterion, and its law starts there on the softening "
        "branch (an extrinsic law, Camacho & Ortiz 1996) with springs that fit the elements' "
        "step (doc/theory.md §4c). Needs nodal interface points: on degree-2 plies, where "
        "Gauss points are the default, those delaminate more (--check warns).",
        [&in](const std::string &v) { in.intact = v; });
  d.add("Released contact", "kinematic", Patterns::Selection("kinematic|penalty"), "",
        "With 'Intact points' = 'tie': how released points whose faces touch are kept from "
        "interpenetrating. 'kinematic': an impulse along the normal closes the gap at the end "
        "of each step (Carpenter, Taylor & Katona 1991), shared by the nodes by their masses, "
        "with Coulomb friction once debonded; no penetration, nothing in the stable step, and "
        "claps dissipate rather than rattle (history column released_contact). 'penalty': "
        "the released points' springs alone, soft enough for the elements' step (p / K of "
        "penetration under a pressure p, doc/theory.md §4c).",
        [&in](const std::string &v) { in.released_contact = v; });
  d.leave();
}

const char *const time_function_doc =
    "Amplitude: constant, ramp(t1), triangle(tp, te), table(t0:a0, t1:a1, ...) or "
    "expr(EXPRESSION in t).";

void
declare_boundary_condition(Declarations &d, SlotInput &bc)
{
  d.enter(bc.section);
  d.add("Type", "none", Patterns::Selection("none|fixed|symmetry|displacement|velocity|support"), "",
        "none; fixed (selected components zero); symmetry (the component normal to the "
        "plane named in Components is zero); displacement or velocity (selected components "
        "follow Value x Time function); support (unilateral: the one component in "
        "Components may not go below zero, as a plate resting on a fixture that it may lift "
        "off; the node stops where a step would take it below, momentum to the support, "
        "doc/theory.md §7).",
        bc.type);
  d.add("Region", "", anything, "",
        "Expression in x, y, z (reference coordinates, m); the condition applies to every "
        "node where it is non-zero, e.g. 'x < 1e-9' or 'abs(y - 0.05) < 1e-9 && z > 0'.",
        bc.region);
  d.add("Components", "x, y, z", Patterns::MultipleSelection("x|y|z"), "",
        "Constrained components; for 'symmetry' exactly one: the normal of the plane.",
        bc.components);
  d.add("Value", "0, 0, 0", vector_pattern, "m or m/s",
        "Prescribed displacement or velocity vector (only the selected components are used).",
        bc.value);
  d.add("Time function", "constant", anything, "", time_function_doc, bc.time_function);
  d.leave();
}

void
declare_load(Declarations &d, SlotInput &load)
{
  d.enter(load.section);
  d.add("Type", "none", Patterns::Selection("none|point|patch|pressure"), "",
        "none; point (Force at the node nearest Point); patch (total Force spread over the "
        "boundary faces in Region in proportion to area); pressure (Pressure on the "
        "boundary faces in Region, along the inward reference normal).",
        load.type);
  d.add("Region", "", anything, "",
        "Expression in x, y, z selecting boundary faces by their centres.", load.region);
  d.add("Point", "0, 0, 0", vector_pattern, "m", "Where a point load acts.", load.point);
  d.add("Force", "0, 0, 0", vector_pattern, "N",
        "Force vector of a point or patch load, times the time function.", load.force);
  d.add("Pressure", "0", Patterns::Double(), "Pa",
        "Pressure of a pressure load, times the time function.", load.pressure);
  d.add("Time function", "constant", anything, "", time_function_doc, load.time_function);
  d.leave();
}

void
declare_initial_velocity(Declarations &d, SlotInput &iv)
{
  d.enter(iv.section);
  d.add("Region", "", anything, "",
        "Expression in x, y, z; empty: this initial velocity is unused.", iv.region);
  d.add("Velocity x", "0", anything, "m/s", "x component: an expression in x, y, z.",
        iv.velocity[0]);
  d.add("Velocity y", "0", anything, "m/s", "y component: an expression in x, y, z.",
        iv.velocity[1]);
  d.add("Velocity z", "0", anything, "m/s", "z component: an expression in x, y, z.",
        iv.velocity[2]);
  d.leave();
}

void
declare_plasticity(Declarations &d, PlasticitySpec &p)
{
  d.enter("Plasticity");
  d.add("Model", "elastic", Patterns::Selection("elastic|hoffman"), "",
        "'hoffman': Hoffman anisotropic plasticity (backward Euler return mapping) in every ply "
        "whose material has strengths; 'elastic': none (a ply without strengths is always elastic "
        "and costs nothing extra).",
        [&p](const std::string &v) { p.enabled = v == "hoffman"; });
  d.add("Tolerance", "1e-12", Patterns::Double(1e-15, 1e-3), "",
        "Newton tolerance on |Phi|, the Hoffman function minus one (dimensionless).", p.tolerance);
  d.add("Maximum iterations", "50", Patterns::Integer(1, 1000), "",
        "Newton iterations on the plastic multiplier before the increment is split.",
        p.max_iterations);
  d.add("Maximum substeps", "64", Patterns::Integer(1, 65536), "",
        "The strain increment is split into 2, 4, ... up to this many parts when Newton fails; "
        "a point that still fails stops the run (exit code 3).",
        p.max_substeps);
  d.add("Hardening", "0", Patterns::Double(0, max_double), "",
        "h of linear isotropic hardening: all nine strengths are multiplied by 1 + h kappa, kappa "
        "the equivalent plastic strain; 0 is perfect plasticity.",
        p.hardening);
  d.leave();
}

void
declare_fracture(Declarations &d, SceneInput &in)
{
  FractureSpec &f = in.scene.fracture;
  d.enter("Fracture");
  d.add("Plies", "false", Patterns::List(Patterns::Bool(), 1, 1000), "",
        "Whether cracks may be inserted in a ply: one value for every ply or one per ply, "
        "bottom first (e.g. 'false, true, true, false'). A ply where it is off pays nothing. "
        "Needs strengths of the ply's facets (below, or the material's Yt, S12, Xt) and degree-1 "
        "elements.",
        in.fracture_plies);
  d.add("Matrix tensile strength", "0", Patterns::Double(0, max_double), "Pa",
        "Strength of matrix cracks (facets parallel to the fibres) in tension; 0: the "
        "material's Yt.",
        f.matrix_strength);
  d.add("Matrix shear strength", "0", Patterns::Double(0, max_double), "Pa",
        "Strength of matrix cracks in shear; 0: the material's S12 (S23 is taken equal: the "
        "shear strength of one law, doc/theory.md §8d).",
        f.matrix_shear_strength);
  d.add("Fibre tensile strength", "0", Patterns::Double(0, max_double), "Pa",
        "Strength of fibre breaks (facets normal to the fibres) in tension; 0: the material's "
        "Xt.",
        f.fibre_strength);
  d.add("Matrix mode I fracture energy", "0", Patterns::Double(0, max_double), "J/m^2",
        "G_Ic of matrix cracks (needed where fracture is on).", f.matrix_G_Ic);
  d.add("Matrix mode II fracture energy", "0", Patterns::Double(0, max_double), "J/m^2",
        "G_IIc of matrix cracks (needed where fracture is on).", f.matrix_G_IIc);
  d.add("Fibre fracture energy", "0", Patterns::Double(0, max_double), "J/m^2",
        "Fracture energy of fibre breaks, both modes (needed where fracture is on).", f.fibre_G);
  d.add("Penalty factor", "2", Patterns::Double(0.1, 1e6), "",
        "alpha of the crack faces' penalty stiffness K = alpha E / h (E across the facet, h the "
        "ply's smallest cell size): their contact stiffness, and the slope of unloading. The "
        "softening itself does not depend on it (the law starts at the facet's traction); a "
        "larger alpha lowers the stable step once a crack exists (doc/performance.md).",
        f.penalty_factor);
  d.add("Crack faces", "penalty", Patterns::Selection("penalty|fitted"), "",
        "How a crack's faces hold together and touch once it is inserted. penalty: springs of "
        "K = alpha E / h (Penalty factor) and penalty contact, the paper's method; a fibre "
        "break's springs (E = E1) then set the stable step. fitted: springs fitted to the "
        "ply's element step, so that cracks cost nothing in the step, and contact of the faces "
        "held by impulses, without penetration (as released interface points with "
        "'Interfaces / Intact points = tie'; doc/theory.md §8d).",
        [&f](const std::string &v) { f.fitted_faces = v == "fitted"; });
  d.add("Friction coefficient", "0.3", Patterns::Double(0, 10), "",
        "Coulomb coefficient of crack faces in contact once fully open.", f.friction);
  d.add("Check interval", "10", Patterns::Integer(1, 1000000), "steps",
        "Most steps between crack checks. The check comes sooner as a facet nears its "
        "strength (at half the steps the last two checks' rate says it needs), so a facet "
        "passes its strength by about half a check's load increase; 1 checks every step "
        "(doc/verification.md).",
        f.check_interval);
  d.add("Imminence", "0", Patterns::Double(0, 1), "",
        "0: every facet is checked against its strength. > 0: facets are only checked in the "
        "cells whose largest Hoffman index (paper section 5) at the quadrature points reaches "
        "this, e.g. 1 for the paper's monitor, a crack then waits until Hoffman's criterion "
        "says the material fails. Hoffman's single surface couples what the facet criterion "
        "keeps apart: a fibre break in T300/976 under transverse compression has an index "
        "down to 0.44 (doc/verification.md), so a gate holds such cracks back.",
        f.imminence);
  d.leave();
}

void
declare_impactor(Declarations &d, ImpactorSpec &im)
{
  d.enter("Impactor");
  d.add("Shape", "none", Patterns::Selection("none|hemisphere|flat|cylinder"), "",
        "A rigid striker guided along z that falls onto the top of the laminate: a "
        "hemispherical nose of radius R (on a cylinder of the same radius), a flat-ended "
        "cylinder of radius R, or a cylinder of radius R and length L lying along x or y; none: "
        "no impactor. Frictionless penalty contact with every outer face of the plies; no "
        "gravity (doc/theory.md §8e).",
        [&im](const std::string &v)
        {
          im.shape = v == "hemisphere" ? ImpactorSpec::Shape::hemisphere
                     : v == "flat"     ? ImpactorSpec::Shape::flat
                     : v == "cylinder" ? ImpactorSpec::Shape::cylinder
                                       : ImpactorSpec::Shape::none;
        });
  d.add("Radius", "0", Patterns::Double(0, 1e3), "m", "Radius R of the nose.", im.radius);
  d.add("Length", "0", Patterns::Double(0, 1e3), "m", "Length L of a cylinder.", im.length);
  d.add("Cylinder axis", "x", Patterns::Selection("x|y"), "",
        "Direction of a cylinder's axis.", [&im](const std::string &v) { im.along_x = v == "x"; });
  d.add("Position", "0, 0", Patterns::List(Patterns::Double(-1e3, 1e3), 2, 2), "m",
        "x, y of the nose's axis (of a cylinder: of its centre); in a quarter model on the "
        "symmetry planes, e.g. 0, 0.",
        [&im](const std::string &v)
        {
          const auto xy = split(v, ',');
          im.axis = {{std::stod(xy[0]), std::stod(xy[1])}};
        });
  d.add("Gap", "0", Patterns::Double(0, 1e3), "m",
        "Height of the nose's lowest point above the top of the laminate at t = 0.", im.gap);
  d.add("Mass", "0", Patterns::Double(0, 1e6), "kg",
        "Mass of the striker in the model: of a quarter model, a quarter of it.", im.mass);
  d.add("Velocity", "0", Patterns::Double(0, 1e4), "m/s",
        "Speed towards the laminate (along -z) at t = 0; the impact energy is M v^2 / 2.",
        im.velocity);
  d.add("Penalty factor", "1", Patterns::Double(1e-3, 1e4), "",
        "alpha of the contact stiffness per unit area k = alpha E3 / h (E3 of the ply touched, "
        "h its cell's height normal to the face): the contact pressure is k times the "
        "penetration (doc/verification.md: the Hertz study).",
        im.penalty_factor);
  d.add("Contact stiffness", "0", Patterns::Double(0, max_double), "N/m^3",
        "k for every face; 0: from the penalty factor.", im.contact_stiffness);
  d.leave();
}

void
declare_regions(Declarations &d, SceneInput &in)
{
  RegionSpec &r = in.scene.regions;
  d.enter("Regions");
  d.add("Discrete region", "", Patterns::List(Patterns::Double(-1e3, 1e3), 0, 4), "m",
        "x0, x1, y0, y1 of the box of the plan in which the plies are discrete bodies "
        "(debonding interfaces, cracks); outside it the laminate is one continuum body, the "
        "plies merged through the thickness on a coarser grid, joined to the discrete plies by "
        "tied transition interfaces (paper section 2, doc/theory.md §2b). The ply meshes "
        "('Cells in x', ...) then cover the box. Empty: the whole laminate is discrete.",
        in.discrete_region);
  d.add("Continuum cell size", "0", Patterns::Double(0, 1e3), "m",
        "In-plane cell size of the continuum: each stretch of the plan between the box's edges "
        "and the laminate's gets the fewest equal cells not larger than this.",
        in.continuum_cell_size);
  d.add("Plies per continuum layer", "1", Patterns::Integer(1, 1000), "",
        "Plies merged into one cell layer of the continuum, bottom first (the last layer takes "
        "what is left); a layer of several plies has their thickness-averaged stiffness and "
        "density (a smeared sub-laminate).",
        in.plies_per_layer);
  d.add("Transition penalty factor", "10", Patterns::Double(1e-3, 1e4), "",
        "alpha of the transition ties' stiffness per unit area k = alpha E_max / h, E_max the "
        "largest Young's modulus of the plies and h the discrete cells' size normal to the "
        "region's edge (doc/theory.md §2b).",
        r.penalty_factor);
  d.leave();
}

void
declare_time(Declarations &d, TimeSpec &t)
{
  d.enter("Time");
  d.add("End time", "1e-5", positive, "s", "Simulated time at which the run stops.", t.end_time);
  d.add("Time step", "0", Patterns::Double(0, max_double), "s",
        "0: automatic (Safety factor x the stable step of elements and interface springs); "
        "otherwise this fixed step, which must not exceed the stable one.",
        [&t](const std::string &v)
        {
          t.fixed_step = std::stod(v);
          t.automatic_step = t.fixed_step == 0;
        });
  d.add("Safety factor", "0.9", Patterns::Double(0.01, 1), "",
        "Fraction of the stable time step used by the automatic step.", t.safety_factor);
  d.add("Damping", "0", Patterns::Double(0, max_double), "1/s",
        "Mass-proportional damping coefficient c (force -c M v), for quasi-static runs; "
        "critical damping of a mode of angular frequency w is c = 2 w. At most 2 / dt (dt the "
        "time step): beyond it a step would reverse the velocities instead of damping them.",
        t.damping);
  d.add("Threads", "0", Patterns::Integer(0, 256), "",
        "Threads of the explicit step (the option --threads overrides it); 0: all cores, or one "
        "on a model below about 2000 degree-1 hexahedra, where a thread's wake-up costs more "
        "than its share.",
        t.threads);
  d.add("Mass scaling step", "0", Patterns::Double(0, max_double), "s",
        "Selective mass scaling: the time step the run should take; mass is added to the cells "
        "and interface nodes whose stable step is below it, and nowhere else (quasi-static "
        "runs; check the kinetic energy of the added mass in history.csv). 0: off. Needs the "
        "automatic 'Time step' (0) and a step below the end time; a step that added mass "
        "cannot reach (the impactor's own mass on its contact springs limits it) is refused. "
        "With fracture the mass goes by cells (the elements' bound and the impactor's "
        "contact springs), the same after every crack; the springs of interfaces and cracks "
        "keep their share of the step (doc/theory.md §3b).",
        t.mass_scaling_step);
  d.add("Response", "quasi-static", Patterns::Selection("quasi-static|dynamic"), "",
        "What the scene's displacement and velocity conditions drive: 'quasi-static', a test "
        "read as if slow (DCB, ENF, a beam pressed down), whose loading --check compares with "
        "the structure's lowest mode and warns when inertia would add more than 1 % to the "
        "response; 'dynamic', a scene where inertia is the point (a wave, a driven impact): "
        "the comparison is reported, not warned about.",
        [&t](const std::string &v) { t.dynamic = v == "dynamic"; });
  d.add("Maximum added mass", "0.1", Patterns::Double(0, 1e6), "",
        "With mass scaling: the most mass it may add, as a fraction of the model's; a scene that "
        "needs more is refused (a larger fraction, or a smaller step).",
        t.max_added_mass);
  d.leave();
}

void
declare_output(Declarations &d, SceneInput &in)
{
  OutputSpec &o = in.scene.output;
  d.enter("Output");
  d.add("Directory", "output", anything, "",
        "Where VTU/PVD, history.csv, summary.json and checkpoints are written (a restart "
        "writes into the directory it continues, whatever this says).", in.directory);
  d.add("Write VTU", "true", Patterns::Bool(), "",
        "Write VTU/PVD fields of the plies and interfaces.", o.write_vtu);
  d.add("VTU interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between VTU frames; 0: the first and the last state only.", o.vtu_interval);
  d.add("History interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between history.csv rows; 0: every step.", o.history_interval);
  d.add("Progress interval", "2", Patterns::Double(0, max_double), "s (wall clock)",
        "Wall-clock time between progress lines.", o.progress_seconds);
  d.add("Checkpoint interval", "0", Patterns::Double(0, max_double), "s",
        "Simulated time between checkpoints (checkpoint.h5 in the output directory, from "
        "which `plydem --restart` continues the run); 0: none by simulated time.",
        o.checkpoint_interval);
  d.add("Checkpoint wall interval", "0", Patterns::Double(0, max_double), "s (wall clock)",
        "Wall-clock time between checkpoints; 0: none by wall-clock time. A checkpoint is "
        "also written when the run is interrupted (SIGINT, SIGTERM).",
        o.checkpoint_wall_seconds);
  d.add("Probes", "", anything, "m",
        "Named probe points whose displacement goes into history.csv: "
        "'name: x, y, z; name2: x, y, z'. Each reads the node nearest the point. Names are "
        "letters, digits, '_', '-' and '.' (they head columns of history.csv).",
        in.probes);
  d.leave();
}

/// Every entry, in the order of doc/parameters.md.
void
declare_all(Declarations &d, SceneInput &in)
{
  declare_laminate(d, in);
  declare_user_material(d, in.user);
  declare_mesh(d, in);
  declare_interfaces(d, in);
  for (unsigned int i = 0; i < n_bc_slots; ++i)
  {
    in.bcs[i].section = "Boundary condition " + std::to_string(i + 1);
    declare_boundary_condition(d, in.bcs[i]);
  }
  for (unsigned int i = 0; i < n_load_slots; ++i)
  {
    in.loads[i].section = "Load " + std::to_string(i + 1);
    declare_load(d, in.loads[i]);
  }
  for (unsigned int i = 0; i < n_velocity_slots; ++i)
  {
    in.velocities[i].section = "Initial velocity " + std::to_string(i + 1);
    declare_initial_velocity(d, in.velocities[i]);
  }
  declare_plasticity(d, in.scene.plasticity);
  declare_fracture(d, in);
  declare_impactor(d, in.scene.impactor);
  declare_regions(d, in);
  declare_time(d, in.scene.time);
  declare_output(d, in);
}

std::string
too_many_plies(const std::string &layup, const std::size_t n)
{
  return "entry 'Laminate / Layup' = '" + printable(layup) + "' has " +
         (n > max_plies ? "more than " + std::to_string(max_plies) : std::to_string(n)) +
         " plies; allowed: at most " + std::to_string(max_plies);
}

/// The corners of the laminate: nodes of every mesh, where an expression in x, y, z is
/// first evaluated (the model evaluates it at every node).
using Corners = std::vector<std::array<double, 3>>;

Corners
corners(const Scene &s)
{
  double height = 0;
  for (const auto &p : s.plies)
    height += p.thickness;
  Corners c;
  for (const double z : {0.0, height})
    for (const double y : {0.0, s.length_y})
      for (const double x : {0.0, s.length_x})
        c.push_back({{x, y, z}});
  return c;
}

void
check_expression(const std::string &expr, const std::string &entry, const Corners &points)
{
  AssertThrow(!expr.empty(),
              ExcMessage("entry '" + entry + "' is empty; it needs an expression in x, y, z"));
  dealii::FunctionParser<3> f;
  try
  {
    const SilentStderr quiet;
    f.initialize("x,y,z", expr, {{"pi", M_PI}});
    (void)f.value(dealii::Point<3>(0.1, 0.2, 0.3));
  }
  catch (...)
  {
    AssertThrow(false, ExcMessage("entry '" + entry + "' = '" + printable(expr) +
                                  "' is not a valid expression in x, y, z"));
  }
  for (const auto &p : points)
  {
    const double v = f.value(dealii::Point<3>(p[0], p[1], p[2]));
    std::ostringstream m;
    m << "entry '" << entry << "' = '" << printable(expr) << "' is " << v << " at (" << p[0] << ", "
      << p[1] << ", " << p[2] << "), a corner of the laminate; allowed: an expression "
      << "with finite values on the body";
    AssertThrow(std::isfinite(v), ExcMessage(m.str()));
  }
}

/// Parses a time function and evaluates it over the run: an amplitude that is not
/// finite at some time is refused here rather than ending the run.
void
check_time_function(const std::string &text, const std::string &entry, const double end_time)
{
  const TimeFunction f(text, entry);
  constexpr unsigned int n_samples = 64;
  for (unsigned int i = 0; i <= n_samples; ++i)
  {
    const double t = end_time * i / n_samples, v = f(t);
    std::ostringstream m;
    m << "entry '" << entry << "' = '" << printable(text) << "' is " << v << " at t = " << t
      << " s; allowed: finite amplitudes from 0 to 'Time / End time' = " << end_time << " s";
    AssertThrow(std::isfinite(v), ExcMessage(m.str()));
  }
}

/// Expands '_n' repeats and '+-' pairs of one token list without brackets.
void
expand_tokens(const std::string &body, std::vector<double> &out, const std::string &text)
{
  for (const auto &tok : split(body, '/'))
  {
    AssertThrow(!tok.empty(), ExcMessage("entry 'Laminate / Layup' = '" + printable(text) +
                                         "': empty ply angle"));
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
      AssertThrow(n > 0, ExcMessage("entry 'Laminate / Layup' = '" + printable(text) +
                                    "': bad repeat in '" + printable(tok) + "'"));
      AssertThrow(n <= max_plies, ExcMessage(too_many_plies(text, n)));
    }
    bool pm = false;
    if (angle.rfind("+-", 0) == 0 || angle.rfind("±", 0) == 0)
    {
      pm = true;
      angle = angle.substr(angle[0] == '+' ? 2 : std::string("±").size());
    }
    double a = 0;
    AssertThrow(parse_number(angle, a) && std::abs(a) <= max_angle,
                ExcMessage("entry 'Laminate / Layup' = '" + printable(text) + "': '" +
                           printable(tok) + "' is not a ply angle; allowed: degrees from -" +
                           std::to_string(int(max_angle)) + " to " +
                           std::to_string(int(max_angle))));
    AssertThrow(out.size() + n * (pm ? 2 : 1) <= max_plies,
                ExcMessage(too_many_plies(text, out.size() + n * (pm ? 2 : 1))));
    for (unsigned int i = 0; i < n; ++i)
    {
      out.push_back(a);
      if (pm)
        out.push_back(-a);
    }
  }
}

/// The user material and the presets by name.
std::map<std::string, OrthotropicMaterial>
known_materials(SceneInput &in)
{
  in.user.source = "user material in " + in.scene.file;
  std::map<std::string, OrthotropicMaterial> known;
  for (const auto &m : material_presets())
    known[m.name] = m;
  known[in.user.name] = in.user;
  return known;
}

/// FNV-1a of a file's bytes, in hexadecimal.
std::string
content_digest(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 14695981039346656037ull;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
  {
    for (std::streamsize i = 0; i < in.gcount(); ++i)
      h = (h ^ static_cast<unsigned char>(buffer[i])) * 1099511628211ull;
    if (!in)
      break;
  }
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

/// A per-ply cell count @p list (non-empty) that no ply uses, since every ply takes its
/// in-plane mesh from a file, is refused rather than silently ignored.
void
check_ignored_cells(const SceneInput &in, const Entry<std::string> &list)
{
  if (list.value.find_first_not_of(" \t") == std::string::npos)
    return;
  for (const PlySpec &ply : in.scene.plies)
    if (ply.mesh_file.empty())
      return;
  AssertThrow(false, ExcMessage("entry '" + list.name + "' = '" + printable(list.value) +
                                "' sets cells no ply uses: every ply takes its in-plane mesh "
                                "from '" +
                                in.scene.plies.front().mesh_entry +
                                "'; allowed: empty, or 'grid' in 'Mesh / Ply mesh files' for "
                                "the plies that take them"));
}

/// What a fibre-aligned mesh cannot be combined with is refused.
void
check_fibre_aligned(const SceneInput &in)
{
  const Scene &s = in.scene;
  AssertThrow(in.in_plane_mesh.value != "fibre-aligned" || in.mesh_file.value.empty(),
              ExcMessage("entry '" + in.mesh_file.name + "' = '" + printable(in.mesh_file.value) +
                         "' and '" + in.in_plane_mesh.name +
                         "' = 'fibre-aligned' both give the plies their in-plane mesh; allowed: "
                         "one of them (or per ply, 'Mesh / Ply mesh files')"));
  const auto ply = std::find_if(s.plies.begin(), s.plies.end(),
                                [](const PlySpec &p) { return p.fibre_aligned; });
  if (ply == s.plies.end())
    return;
  const std::string which = "ply " + std::to_string(ply - s.plies.begin() + 1) + " (" +
                            format_number(ply->angle_degrees) + "°) has a fibre-aligned mesh ('" +
                            ply->mesh_entry + "')";
  const auto g = s.mesh.grading.kind;
  AssertThrow(g == GradingSpec::Kind::none || g == GradingSpec::Kind::point,
              ExcMessage("entry 'Mesh / Grading' = '" +
                         std::string(g == GradingSpec::Kind::line_x ? "line x" : "line y") +
                         "' grades towards a line, but " + which +
                         ", which is graded towards a point only; allowed: 'none' or 'point'"));
  AssertThrow(s.mesh.distortion == 0,
              ExcMessage("entry 'Mesh / Random distortion' = " +
                         format_number(s.mesh.distortion) + " distorts the grid, but " + which +
                         ", which is not distorted; allowed: 0 with fibre-aligned meshes"));
}

/// The plies from the layup and the per-ply lists, with admissible materials.
void
build_plies(SceneInput &in)
{
  Scene &s = in.scene;
  const auto known = known_materials(in);
  const auto angles = parse_layup(in.layup.value);
  const std::size_t n_plies = angles.size();
  // A per-ply list is empty or has one value per ply.
  auto per_ply = [&](const Entry<std::string> &list)
  {
    auto items = split(list.value, ',');
    if (items.size() == 1 && items[0].empty())
      items.clear();
    AssertThrow(items.empty() || items.size() == n_plies,
                ExcMessage("entry '" + list.name + "' has " + std::to_string(items.size()) +
                           " values but the layup '" + printable(in.layup.value) + "' has " +
                           std::to_string(n_plies) + " plies; give none or one per ply"));
    return items;
  };
  const auto thick = per_ply(in.thicknesses), mats = per_ply(in.materials),
             pnx = per_ply(in.ply_cells_x), pny = per_ply(in.ply_cells_y),
             pmesh = per_ply(in.ply_mesh_files);
  for (std::size_t p = 0; p < n_plies; ++p)
  {
    PlySpec ply;
    ply.angle_degrees = angles[p];
    ply.thickness = thick.empty() ? in.thickness : std::stod(thick[p]);
    ply.material = mats.empty() ? in.material.value : mats[p];
    const auto it = known.find(ply.material);
    AssertThrow(it != known.end(),
                ExcMessage("entry '" + (mats.empty() ? in.material.name : in.materials.name) +
                           "' = '" + printable(ply.material) +
                           "' is not a known material; allowed: " + preset_names() + ", " +
                           printable(in.user.name) + " (User material / Name)"));
    s.materials[ply.material] = it->second;
    ply.cells_x = pnx.empty() ? in.cells_x : std::stoul(pnx[p]);
    ply.cells_y = pny.empty() ? in.cells_y : std::stoul(pny[p]);
    ply.cells_z = in.cells_z;
    const std::string file = pmesh.empty() ? in.mesh_file.value : pmesh[p];
    const bool off_axis = std::abs(std::remainder(ply.angle_degrees, 90.0)) > 1e-9;
    if (file == "fibre-aligned" || (file.empty() && in.in_plane_mesh.value == "fibre-aligned"))
    {
      ply.mesh_entry = file.empty() ? in.in_plane_mesh.name : in.ply_mesh_files.name;
      ply.fibre_aligned = off_axis;
    }
    else if (!file.empty() && file != "grid")
    {
      ply.mesh_entry = pmesh.empty() ? in.mesh_file.name : in.ply_mesh_files.name;
      namespace fs = std::filesystem;
      // A relative name is taken from the directory of the file that set the entry
      // (an included scene names its meshes from where it lies).
      const std::string &set_in = pmesh.empty() ? in.mesh_file_directory : in.ply_mesh_files_directory;
      const fs::path base = set_in.empty() ? fs::path(s.file).parent_path() : fs::path(set_in);
      const fs::path path = fs::path(file).is_absolute() ? fs::path(file) : base / file;
      std::error_code ec;
      AssertThrow(fs::is_regular_file(path, ec) && std::ifstream(path).good(),
                  ExcMessage("entry '" + ply.mesh_entry + "' = '" + printable(file) +
                             "': no readable file '" + printable(path.string()) +
                             "'; allowed: a Gmsh .msh file (a relative name is taken from the directory of the scene file that sets it)"));
      ply.mesh_file = path.string();
    }
    s.plies.push_back(ply);
  }
  check_ignored_cells(in, in.ply_cells_x);
  check_ignored_cells(in, in.ply_cells_y);
  check_fibre_aligned(in);
  for (const auto &[name, m] : s.materials)
  {
    try
    {
      check_admissible(m, name == in.user.name ? "User material / " : "");
      (void)ply_stiffness(m);
    }
    catch (dealii::ExceptionBase &e)
    {
      std::ostringstream msg;
      e.print_info(msg);
      const auto b = msg.str().find_first_not_of(' ');
      AssertThrow(false, ExcMessage("Material '" + printable(name) + "' (" +
                                    (name == in.user.name ? "User material" : "preset") +
                                    "): " + (b == std::string::npos ? "" : msg.str().substr(b))));
    }
  }
}

/// One interface from the per-interface lists; a debonding law needs its four data.
InterfaceSpec
interface_spec(const SceneInput &in, const std::size_t k, const std::size_t n_interfaces)
{
  const InterfaceLists &l = in.lists;
  auto item = [&](const Entry<std::string> &list)
  {
    const std::vector<std::string> v = split(list.value, ',');
    AssertThrow(v.size() == 1 || v.size() == n_interfaces,
                ExcMessage("entry '" + list.name + "' has " + std::to_string(v.size()) +
                           " values but the layup '" + printable(in.layup.value) + "' has " +
                           std::to_string(n_interfaces) +
                           " interfaces; give one value for all or one per interface"));
    return v[v.size() == 1 ? 0 : k];
  };
  auto number = [&](const Entry<std::string> &list) { return std::stod(item(list)); };
  InterfaceSpec is;
  const std::string law = item(l.law);
  is.law = law == "free"                ? InterfaceSpec::Law::free
           : law == "mi-crisfield"      ? InterfaceSpec::Law::mi_crisfield
           : law == "benzeggagh-kenane" ? InterfaceSpec::Law::benzeggagh_kenane
                                        : InterfaceSpec::Law::tied;
  is.normal_strength = number(l.normal_strength);
  is.shear_strength = number(l.shear_strength);
  is.G_Ic = number(l.G_Ic);
  is.G_IIc = number(l.G_IIc);
  is.bk_exponent = number(l.eta);
  is.friction = number(l.friction);
  is.contact_stiffness = number(l.contact);
  is.released_contact_fraction = number(l.released);
  is.normal_stiffness = number(l.normal_stiffness);
  is.tangential_stiffness = number(l.tangential_stiffness);
  is.penalty_factor = number(l.penalty_factor);
  is.initial_crack = in.crack.value;
  is.nodal_quadrature = in.quadrature != "gauss";
  is.tie_intact = in.intact == "tie";
  is.kinematic_contact = is.tie_intact && in.released_contact == "kinematic";
  if (is.debonding())
    AssertThrow(is.normal_strength > 0 && is.shear_strength > 0 && is.G_Ic > 0 && is.G_IIc > 0,
                ExcMessage("entry '" + l.law.name + "' = '" + law + "' (interface " +
                           std::to_string(k + 1) +
                           ") needs 'Normal strength', 'Shear strength', 'Mode I fracture "
                           "energy' and 'Mode II fracture energy' > 0 there"));
  return is;
}

void
build_interfaces(SceneInput &in, const Corners &box)
{
  Scene &s = in.scene;
  if (!in.crack.value.empty())
    check_expression(in.crack.value, in.crack.name, box);
  const std::size_t n_interfaces = s.plies.empty() ? 0 : s.plies.size() - 1;
  for (std::size_t k = 0; k < n_interfaces; ++k)
  {
    s.interfaces.push_back(interface_spec(in, k, n_interfaces));
    // 'auto' (doc/theory.md §13): Gauss points where the study shows nodal ones cost
    // accuracy at the peak, debonding interfaces of degree-2 plies.
    // (Ties hold nodes: with them 'auto' keeps nodal points.)
    if (in.quadrature == "auto" && s.interfaces.back().debonding() && s.mesh.degree == 2 &&
        in.intact != "tie")
      s.interfaces.back().nodal_quadrature = false;
  }
  const bool debonds = std::any_of(s.interfaces.begin(), s.interfaces.end(),
                                   [](const InterfaceSpec &i) { return i.debonding(); });
  AssertThrow(in.crack.value.empty() || debonds,
              ExcMessage("entry '" + in.crack.name + "' = '" + printable(in.crack.value) +
                         "' needs a debonding interface, but '" + in.lists.law.name + "' = '" +
                         printable(in.lists.law.value) +
                         "' has none; allowed: an empty crack, or a law 'mi-crisfield' or "
                         "'benzeggagh-kenane' at some interface"));
  AssertThrow(in.intact != "tie" || in.quadrature != "gauss",
              ExcMessage("entry 'Interfaces / Intact points' = 'tie' ties nodes to faces and "
                         "needs nodal interface points, but 'Interfaces / Quadrature' = 'gauss'; "
                         "allowed: Quadrature 'auto' or 'nodal' with ties, or Intact points "
                         "'penalty'"));
}

void
build_boundary_conditions(SceneInput &in, const Corners &box)
{
  Scene &s = in.scene;
  for (const SlotInput &slot : in.bcs)
  {
    if (slot.type == "none")
      continue;
    BoundaryConditionSpec bc;
    bc.section = slot.section;
    bc.type = slot.type == "fixed"          ? BoundaryConditionSpec::Type::fixed
              : slot.type == "symmetry"     ? BoundaryConditionSpec::Type::symmetry
              : slot.type == "displacement" ? BoundaryConditionSpec::Type::displacement
              : slot.type == "support"      ? BoundaryConditionSpec::Type::support
                                            : BoundaryConditionSpec::Type::velocity;
    bc.region = slot.region.value;
    check_expression(bc.region, slot.region.name, box);
    const std::string &comps = slot.components.value;
    bc.components = {{comps.find('x') != std::string::npos, comps.find('y') != std::string::npos,
                      comps.find('z') != std::string::npos}};
    const unsigned int n_comp = bc.components[0] + bc.components[1] + bc.components[2];
    AssertThrow(n_comp > 0, ExcMessage("entry '" + slot.components.name +
                                       "' is empty; allowed: a selection of x, y, z"));
    AssertThrow(bc.type != BoundaryConditionSpec::Type::support || n_comp == 1,
                ExcMessage("entry '" + slot.components.name + "' = '" + comps +
                           "': a support holds exactly one component, the one that may not go "
                           "below zero (x, y or z)"));
    AssertThrow(bc.type != BoundaryConditionSpec::Type::symmetry || n_comp == 1,
                ExcMessage("entry '" + slot.components.name + "' = '" + comps +
                           "': a symmetry condition needs exactly one component, the plane "
                           "normal (x, y or z)"));
    bc.value = slot.value;
    bc.time_function = slot.time_function.value;
    check_time_function(bc.time_function, slot.time_function.name, s.time.end_time);
    s.boundary_conditions.push_back(bc);
  }
}

void
build_loads(SceneInput &in, const Corners &box)
{
  Scene &s = in.scene;
  for (const SlotInput &slot : in.loads)
  {
    if (slot.type == "none")
      continue;
    LoadSpec load;
    load.section = slot.section;
    load.type = slot.type == "point"   ? LoadSpec::Type::point
                : slot.type == "patch" ? LoadSpec::Type::patch
                                       : LoadSpec::Type::pressure;
    load.region = slot.region.value;
    if (load.type != LoadSpec::Type::point)
      check_expression(load.region, slot.region.name, box);
    load.point = slot.point;
    load.force = slot.force;
    load.pressure = slot.pressure;
    load.time_function = slot.time_function.value;
    check_time_function(load.time_function, slot.time_function.name, s.time.end_time);
    s.loads.push_back(load);
  }
  for (const SlotInput &slot : in.velocities)
  {
    if (slot.region.value.empty())
      continue;
    InitialVelocitySpec iv;
    iv.section = slot.section;
    iv.region = slot.region.value;
    check_expression(iv.region, slot.region.name, box);
    for (unsigned int c = 0; c < 3; ++c)
    {
      iv.velocity[c] = slot.velocity[c].value;
      check_expression(iv.velocity[c], slot.velocity[c].name, box);
    }
    s.initial_velocities.push_back(iv);
  }
}

/// Plastic plies need all nine strengths of their material (or none: elastic).
void
check_plasticity(const Scene &s)
{
  if (!s.plasticity.enabled)
    return;
  for (const auto &[name, m] : s.materials)
  {
    const auto &st = m.strengths;
    const int n_set = (st.Xt > 0) + (st.Xc > 0) + (st.Yt > 0) + (st.Yc > 0) + (st.Zt > 0) +
                      (st.Zc > 0) + (st.S12 > 0) + (st.S13 > 0) + (st.S23 > 0);
    AssertThrow(
        n_set == 0 || n_set == 9,
        ExcMessage("Material '" + printable(name) + "': " + std::to_string(n_set) +
                   " of the nine Hoffman strengths are set; set all nine (User material / Xt ... "
                   "S23) or none"));
    if (n_set == 9)
      (void)make_hoffman_model(ply_stiffness(m), st, 0, 0, 1e-12, 50, 1, name.c_str());
  }
}

/// Fracture: per-ply switches; where it is on, the data the crack law needs.
void
build_fracture(SceneInput &in)
{
  Scene &s = in.scene;
  FractureSpec &f = s.fracture;
  const std::vector<std::string> v = split(in.fracture_plies.value, ',');
  AssertThrow(v.size() == 1 || v.size() == s.plies.size(),
              ExcMessage("entry '" + in.fracture_plies.name + "' has " + std::to_string(v.size()) +
                         " values but the layup '" + printable(in.layup.value) + "' has " +
                         std::to_string(s.plies.size()) +
                         " plies; give one value for all or one per ply"));
  f.plies.clear();
  for (std::size_t p = 0; p < s.plies.size(); ++p)
  {
    const std::string &item = v[v.size() == 1 ? 0 : p];
    f.plies.push_back(item == "true" || item == "yes");
  }
  if (!f.any())
  {
    f.plies.clear();
    return;
  }
  const auto need = [&](const double value, const std::string &entry)
  {
    std::ostringstream text;
    text << value;
    AssertThrow(value > 0, ExcMessage("entry 'Fracture / " + entry + "' = " + text.str() +
                                          " but '" +
                                          in.fracture_plies.name + "' switches fracture on; "
                                          "allowed: a fracture energy > 0"));
  };
  need(f.matrix_G_Ic, "Matrix mode I fracture energy");
  need(f.matrix_G_IIc, "Matrix mode II fracture energy");
  need(f.fibre_G, "Fibre fracture energy");
  AssertThrow(s.mesh.degree == 1,
              ExcMessage("entry 'Mesh / Polynomial degree' = " + std::to_string(s.mesh.degree) +
                         " but '" + in.fracture_plies.name +
                         "' switches fracture on; allowed with fracture: degree 1"));
  for (std::size_t p = 0; p < s.plies.size(); ++p)
    if (f.plies[p])
    {
      const OrthotropicMaterial &m = s.materials.at(s.plies[p].material);
      // The facets' strengths: the scene's, or the material's Yt, S12, Xt.
      const auto strength = [&](const double given, const double material, const char *entry,
                                const char *name)
      {
        AssertThrow(given > 0 || material > 0,
                    ExcMessage("entry '" + in.fracture_plies.name + "' switches fracture on in ply " +
                               std::to_string(p + 1) + ", but 'Fracture / " + entry +
                               "' = 0 and its material '" + printable(m.name) + "' has no " + name +
                               "; allowed: a strength > 0 there, or a material with strengths "
                               "(User material / Xt ... S23)"));
      };
      strength(f.matrix_strength, m.strengths.Yt, "Matrix tensile strength", "Yt");
      strength(f.matrix_shear_strength, m.strengths.S12, "Matrix shear strength", "S12");
      strength(f.fibre_strength, m.strengths.Xt, "Fibre tensile strength", "Xt");
      AssertThrow(f.imminence == 0 || m.strengths.set(),
                  ExcMessage("entry 'Fracture / Imminence' > 0 gates cracks by Hoffman's index, but "
                             "the material '" + printable(m.name) + "' of ply " +
                             std::to_string(p + 1) +
                             " has no Hoffman strengths; allowed: 0, or a material with all nine "
                             "strengths (User material / Xt ... S23)"));
    }
}

/// The impactor: what its shape needs, and a footprint that meets the laminate.
void
build_impactor(SceneInput &in)
{
  const Scene &s = in.scene;
  const ImpactorSpec &im = s.impactor;
  if (!im.on())
    return;
  const auto need = [](const double value, const std::string &entry, const std::string &allowed)
  {
    std::ostringstream text;
    text << value;
    AssertThrow(value > 0, ExcMessage("entry 'Impactor / " + entry + "' = " + text.str() +
                                          " but 'Impactor / Shape' sets an impactor; allowed: " +
                                          allowed));
  };
  need(im.radius, "Radius", "a radius > 0 (m)");
  need(im.mass, "Mass", "a mass > 0 (kg)");
  if (im.shape == ImpactorSpec::Shape::cylinder)
    need(im.length, "Length", "a length > 0 (m) for a cylinder");
  // The nearest point of the laminate's plan to the axis (a cylinder: its centre line).
  const double half = im.shape == ImpactorSpec::Shape::cylinder ? 0.5 * im.length : 0.0;
  const double hx = im.along_x ? half : 0.0, hy = im.along_x ? 0.0 : half;
  const double dx = std::max({0.0, -(im.axis[0] + hx), im.axis[0] - hx - s.length_x});
  const double dy = std::max({0.0, -(im.axis[1] + hy), im.axis[1] - hy - s.length_y});
  std::ostringstream where;
  where << im.axis[0] << ", " << im.axis[1];
  AssertThrow(std::hypot(dx, dy) < im.radius,
              ExcMessage("entry 'Impactor / Position' = '" + where.str() +
                         "' puts the impactor beside the laminate (its footprint misses the plan "
                         "[0, Lx] x [0, Ly]); allowed: a position whose footprint meets it"));
}

/// The FE/DE regions: a box inside the plan that leaves a continuum around it.
void
build_regions(SceneInput &in)
{
  Scene &s = in.scene;
  RegionSpec &r = s.regions;
  const auto items = split(in.discrete_region.value, ',');
  r.on = !(items.empty() || (items.size() == 1 && items[0].empty()));
  if (!r.on)
    return;
  const std::string given = "entry '" + in.discrete_region.name + "' = '" +
                            printable(in.discrete_region.value) + "'";
  AssertThrow(items.size() == 4,
              ExcMessage(given + " has " + std::to_string(items.size()) +
                         " values; allowed: four, x0, x1, y0, y1 (m), or empty"));
  r.x0 = std::stod(items[0]);
  r.x1 = std::stod(items[1]);
  r.y0 = std::stod(items[2]);
  r.y1 = std::stod(items[3]);
  const double tol = 1e-9 * std::max(s.length_x, s.length_y);
  std::ostringstream plan;
  plan << "[0, " << s.length_x << "] x [0, " << s.length_y << "]";
  AssertThrow(r.x0 >= -tol && r.x1 <= s.length_x + tol && r.y0 >= -tol &&
                  r.y1 <= s.length_y + tol && r.x1 - r.x0 > tol && r.y1 - r.y0 > tol,
              ExcMessage(given + " is not a box inside the laminate's plan " + plan.str() +
                         "; allowed: 0 <= x0 < x1 <= Lx, 0 <= y0 < y1 <= Ly"));
  r.x0 = std::max(r.x0, 0.0);
  r.y0 = std::max(r.y0, 0.0);
  r.x1 = std::min(r.x1, s.length_x);
  r.y1 = std::min(r.y1, s.length_y);
  AssertThrow(r.x0 > tol || r.y0 > tol || r.x1 < s.length_x - tol || r.y1 < s.length_y - tol,
              ExcMessage(given + " covers the whole plan " + plan.str() +
                         ", which leaves no continuum; allowed: a smaller box, or empty for an "
                         "all-discrete laminate"));
  r.cell_size = in.continuum_cell_size.value;
  AssertThrow(r.cell_size > 0, ExcMessage("entry '" + in.continuum_cell_size.name +
                                          "' = " + format_number(r.cell_size) + " but " + given +
                                          " sets a continuum; allowed: a cell size > 0 (m)"));
  // Cells of the continuum's grid over the whole plan (those in the box are left out).
  const double n = std::ceil(s.length_x / r.cell_size + 2) * std::ceil(s.length_y / r.cell_size + 2);
  AssertThrow(n <= 1e7, ExcMessage("entry '" + in.continuum_cell_size.name +
                                   "' = " + format_number(r.cell_size) + " m gives about " +
                                   format_number(n) +
                                   " cells per layer; allowed: at most 1e7 (a larger cell "
                                   "size)"));
  r.plies_per_layer = std::min<unsigned int>(in.plies_per_layer.value, s.plies.size());
  for (const auto &ply : s.plies)
    AssertThrow(ply.mesh_file.empty(),
                ExcMessage(given + " sets FE/DE regions, but '" + ply.mesh_entry + "' = '" +
                           printable(ply.mesh_file) +
                           "' gives a ply an imported mesh; allowed with regions: the generated "
                           "grids over the box ('Cells in x', 'Cells in y')"));
}

/// The probes: 'name: x, y, z' items, each name once.
void
build_probes(SceneInput &in)
{
  OutputSpec &o = in.scene.output;
  for (const auto &item : split(in.probes.value, ';'))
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
      probe.name = split(item.substr(0, colon), ';').front();
      for (unsigned int c = 0; c < 3; ++c)
        ok = ok && parse_number(xyz[c], probe.point[c]);
    }
    AssertThrow(ok, ExcMessage("entry '" + in.probes.name + "': '" + printable(item) +
                               "' is not of the form 'name: x, y, z'"));
    // The name heads columns of history.csv: characters that need no CSV quoting.
    const std::string allowed = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.";
    const bool safe =
        !probe.name.empty() && probe.name.find_first_not_of(allowed) == std::string::npos;
    AssertThrow(safe,
                ExcMessage("entry '" + in.probes.name + "': the name '" + printable(probe.name) +
                           "' has characters other than letters, digits, '_', '-' and "
                           "'.'; allowed: a name of those (it heads columns of "
                           "history.csv)"));
    for (const auto &other : o.probes)
      AssertThrow(other.name != probe.name,
                  ExcMessage("entry '" + in.probes.name + "': the name '" + printable(probe.name) +
                             "' is given twice; allowed: a different name for every probe "
                             "(each names columns of history.csv)"));
    o.probes.push_back(probe);
  }
}

/// One-point integration exists for degree-1 hexahedra only.
void
check_integration(const Scene &s)
{
  if (!s.mesh.reduced_integration)
    return;
  AssertThrow(s.mesh.cell_type == CellType::hexahedron,
              ExcMessage("entry 'Mesh / Integration' = 'reduced' but 'Mesh / Cell type' = 'wedge'; "
                         "allowed with wedges: 'full'"));
  AssertThrow(s.mesh.degree == 1,
              ExcMessage("entry 'Mesh / Integration' = 'reduced' but 'Mesh / Polynomial degree' = " +
                         std::to_string(s.mesh.degree) + "; allowed with 'reduced': degree 1"));
}

/// Mass scaling: a step the run takes.
void
check_mass_scaling(const Scene &s)
{
  if (!(s.time.mass_scaling_step > 0))
    return;
  std::ostringstream v;
  v << s.time.mass_scaling_step;
  // Mass added for a step the run does not take buys nothing: the run takes the scaled
  // step (the automatic one), and more than one of them.
  AssertThrow(s.time.automatic_step,
              ExcMessage("entry 'Time / Time step' = " + format_number(s.time.fixed_step) +
                         " s with 'Time / Mass scaling step' = " + v.str() +
                         " s: the mass is added for the scaling step, which a fixed step "
                         "replaces; allowed with mass scaling: 0 (automatic, the run takes the "
                         "scaling step)"));
  AssertThrow(s.time.mass_scaling_step < s.time.end_time,
              ExcMessage("entry 'Time / Mass scaling step' = " + v.str() +
                         " s is not below 'Time / End time' = " + format_number(s.time.end_time) +
                         " s: the run would be a single step past its end, and the mass added for it "
                         "buys nothing; allowed: a step below the end time, or 0 (off)"));
}

/// The scene from what the file says: each section checked, then combined.
Scene
build_scene(SceneInput &in, const std::string &file)
{
  Scene &s = in.scene;
  s.file = file;
  build_plies(in);
  AssertThrow(s.time.end_time > 0, ExcMessage("entry 'Time / End time' must be > 0"));
  // Expressions in x, y, z are evaluated at these points here, at every node by the model.
  const Corners box = corners(s);
  build_interfaces(in, box);
  build_boundary_conditions(in, box);
  build_loads(in, box);
  check_plasticity(s);
  check_integration(s);
  build_fracture(in);
  check_mass_scaling(s);
  build_impactor(in);
  build_regions(in);
  s.output.directory = in.directory.value;
  AssertThrow(!s.output.directory.empty(),
              ExcMessage("entry '" + in.directory.name + "' is empty"));
  build_probes(in);
  return std::move(s);
}

Scene
read_text(const SceneText &text)
{
  ParameterHandler prm;
  Declarations d(prm);
  SceneInput in;
  declare_all(d, in);
  const std::string &name = text.name;
  try
  {
    std::istringstream stream(text.text);
    prm.parse_input(stream, name, "", false);
    const auto values = d.read(prm);
    in.mesh_file_directory = text.directory_of("Mesh / Mesh file");
    in.ply_mesh_files_directory = text.directory_of("Mesh / Ply mesh files");
    Scene s = build_scene(in, name);
    s.overridden = text.overridden;
    s.entries = values;
    // An imported mesh is part of the model: its content, so that a restart with the
    // file changed is refused like a changed entry.
    for (std::size_t p = 0; p < s.plies.size(); ++p)
      if (!s.plies[p].mesh_file.empty())
        s.entries.emplace_back("Mesh / content of ply " + std::to_string(p + 1) + "'s mesh file",
                               content_digest(s.plies[p].mesh_file));
    return s;
  }
  catch (InputError &)
  {
    throw;
  }
  catch (dealii::ExceptionBase &e)
  {
    std::ostringstream msg;
    e.print_info(msg);
    // Named after the file the line is in (an included one with its INCLUDE chain).
    std::string file = name;
    std::string m = printable_message(text.map_line_numbers(msg.str(), &file));
    while (!m.empty() && (m.back() == '\n' || m.back() == ' '))
      m.pop_back();
    throw InputError("bad input in " + printable(file) + ":\n" + m);
  }
  catch (std::exception &e)
  {
    throw InputError("bad input in " + printable(name) + ": " + printable_message(e.what()));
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
      AssertThrow(close != std::string::npos,
                  ExcMessage("entry 'Laminate / Layup' = '" + printable(text) + "': missing ']'"));
      std::vector<double> group;
      expand_tokens(rest.substr(pos + 1, close - pos - 1), group, text);
      std::size_t q = close + 1;
      unsigned long n = 0;
      // The count is capped while it is read: a long run of digits must not wrap round.
      while (q < rest.size() && std::isdigit(static_cast<unsigned char>(rest[q])))
        n = std::min<unsigned long>(10 * n + (rest[q++] - '0'), max_plies + 1);
      AssertThrow(group.size() * std::max(1ul, n) <= max_plies,
                  ExcMessage(too_many_plies(text, group.size() * std::max(1ul, n))));
      std::vector<double> repeated;
      for (unsigned long i = 0; i < std::max(1ul, n); ++i)
        repeated.insert(repeated.end(), group.begin(), group.end());
      if (q < rest.size() && rest[q] == 's')
      {
        repeated.insert(repeated.end(), repeated.rbegin(), repeated.rend());
        ++q;
      }
      angles.insert(angles.end(), repeated.begin(), repeated.end());
      AssertThrow(angles.size() <= max_plies, ExcMessage(too_many_plies(text, angles.size())));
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
      AssertThrow(angles.size() <= max_plies, ExcMessage(too_many_plies(text, angles.size())));
      pos = next == std::string::npos ? rest.size() : next;
    }
  }
  AssertThrow(!angles.empty(),
              ExcMessage("entry 'Laminate / Layup' = '" + text + "' has no plies"));
  return angles;
}

Scene
read_scene(const std::string &filename, const std::vector<std::string> &include_dirs)
{
  return read_text(expand_scene_file(filename, include_dirs));
}

Scene
read_scene_from_string(const std::string &text, const std::string &name)
{
  return read_text(expand_scene_text(text, name));
}

void
print_parameters(std::ostream &out)
{
  ParameterHandler prm;
  Declarations d(prm);
  SceneInput in;
  declare_all(d, in);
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
