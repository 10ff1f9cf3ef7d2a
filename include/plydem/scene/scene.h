#pragma once
/**
 * @file
 * The scene: everything a parameter file says, as plain structs. Filled and validated
 * by read_scene() (scene/parameters.h); read by the mesh, solver and io layers.
 * SI units throughout.
 */
#include <plydem/material/orthotropic.h>
#include <plydem/scene/input_error.h>

#include <array>
#include <algorithm>
#include <map>
#include <thread>
#include <utility>
#include <string>
#include <vector>

namespace plydem
{
/// Cell shape of every ply mesh.
enum class CellType
{
  hexahedron,
  wedge
};

/// One ply, bottom (z = 0) first.
struct PlySpec
{
  double angle_degrees = 0; ///< fibre angle about z, from the x axis
  double thickness = 0;     ///< m
  std::string material;     ///< key into Scene::materials
  unsigned int cells_x = 1, cells_y = 1, cells_z = 1;
  /// An in-plane Gmsh mesh extruded through the ply (empty: the generated grid), and
  /// the entry that names it (for messages).
  std::string mesh_file, mesh_entry;
  /// A generated mesh along the ply's fibres (an off-axis ply of 'Mesh / In-plane
  /// mesh' = fibre-aligned), not the grid.
  bool fibre_aligned = false;

  /// The ply's mesh is the laminate grid (not a file, not along its fibres).
  bool
  on_grid() const
  {
    return mesh_file.empty() && !fibre_aligned;
  }
};

/// Whether ply @p p is a strip of a single cell along x, along y (plane strain or a
/// beam: nothing varies along that direction).
inline std::array<bool, 2>
one_cell_directions(const PlySpec &p)
{
  return {{p.on_grid() && p.cells_x == 1, p.on_grid() && p.cells_y == 1}};
}

/// In-plane grading of the ply meshes.
struct GradingSpec
{
  enum class Kind
  {
    none,
    point,
    line_x, ///< grade in x towards the line x = x0
    line_y  ///< grade in y towards the line y = y0
  };
  Kind kind = Kind::none;
  std::array<double, 2> point = {{0, 0}};
  double exponent = 1; ///< x = x0 + L s^p, s uniform in [0, 1]
};

struct MeshSpec
{
  CellType cell_type = CellType::hexahedron;
  unsigned int degree = 1;
  GradingSpec grading;
  /// Random vertex displacement as a fraction of the local cell size (robustness and
  /// patch tests); the outer box and the ply faces stay plane.
  double distortion = 0;
  /// One-point hexahedra with hourglass control (degree-1 hexahedra only; doc/theory.md
  /// §2c) instead of the full Gauss rule.
  bool reduced_integration = false;
};

/// Boundary condition on the nodes selected by a region expression.
struct BoundaryConditionSpec
{
  enum class Type
  {
    fixed,
    symmetry,
    displacement,
    velocity,
    /// Unilateral: the selected component may not go below zero (a support the plate
    /// rests on and may lift off).
    support
  };
  Type type;
  std::string section;            ///< e.g. "Boundary condition 2", for messages
  std::string region;             ///< expression in x, y, z; a node is in it where != 0
  std::array<bool, 3> components; ///< constrained components (x, y, z)
  std::array<double, 3> value;    ///< m or m/s, times the time function
  std::string time_function;
};

/// External load: a point force, a total force spread over a patch of boundary faces
/// by area, or a pressure on boundary faces (dead load, reference normal).
struct LoadSpec
{
  enum class Type
  {
    point,
    patch,
    pressure
  };
  Type type;
  std::string section;
  std::string region;
  std::array<double, 3> point = {{0, 0, 0}};
  std::array<double, 3> force = {{0, 0, 0}}; ///< N
  double pressure = 0;                       ///< Pa, positive pushes into the body
  std::string time_function;
};

struct InitialVelocitySpec
{
  std::string section;
  std::string region;
  /// m/s; each component an expression in x, y, z
  std::array<std::string, 3> velocity;
};

/// How adjacent plies are joined.
struct InterfaceSpec
{
  enum class Law
  {
    tied,             ///< bonded: linear penalty springs in normal and tangential directions
    free,             ///< not connected
    mi_crisfield,     ///< coupled mode I/II damage (paper eqs. 7-19), contact, friction
    benzeggagh_kenane ///< B-K mixed-mode bilinear law (Camanho & Davila), contact, friction
  };
  Law law = Law::tied;
  double normal_stiffness = 0;     ///< N/m^3; 0: penalty factor x E3 / t
  double tangential_stiffness = 0; ///< N/m^3; 0: penalty factor x G13 / t
  double penalty_factor = 50;      ///< Turon et al.: alpha >= 50
  bool nodal_quadrature = true;    ///< false: Gauss points on the slave faces
  double normal_strength = 0;      ///< Pa (debonding laws)
  double shear_strength = 0;       ///< Pa
  double G_Ic = 0, G_IIc = 0;      ///< J/m^2
  double bk_exponent = 2;          ///< Benzeggagh-Kenane eta
  double friction = 0.3;           ///< Coulomb coefficient after debonding
  double contact_stiffness = 0;    ///< N/m^3; 0: the normal stiffness
  double released_contact_fraction = 0.125; ///< of the contact stiffness, once debonded and open
  std::string initial_crack; ///< expression in x, y, z: points where it is non-zero start debonded
  /// Intact points held by kinematic ties (`Interfaces / Intact points = tie`): a tied
  /// interface is a pure tie, a debonding one releases its points at onset (solver/ties.h).
  bool tie_intact = false;
  /// With ties: released points in contact held by impulses (`Interfaces / Released
  /// contact = kinematic`, solver/released_contact.h) rather than by their springs alone.
  bool kinematic_contact = false;

  /// A law that damages and debonds (Mi-Crisfield or Benzeggagh-Kenane).
  bool
  debonding() const
  {
    return law == Law::mi_crisfield || law == Law::benzeggagh_kenane;
  }
};

/// Hoffman plasticity (paper section 5) of the plies whose material has strengths.
struct PlasticitySpec
{
  bool enabled = false;
  double tolerance = 1e-12; ///< on |Phi|
  unsigned int max_iterations = 50;
  unsigned int max_substeps = 64;
  double hardening = 0; ///< strengths times 1 + h kappa
};

/**
 * Intra-ply fracture (paper section 2): cracks inserted along the cell facets of the
 * plies where it is switched on, when the Hoffman index says a crack is imminent and
 * the facet's traction reaches its strength; the new faces soften by the coupled mode
 * I/II law (doc/theory.md §8d).
 */
struct FractureSpec
{
  /// Per ply: cracks may be inserted (empty: nowhere, and nothing is paid for it).
  std::vector<bool> plies;
  /// Pa; 0 takes the ply material's Yt, S12 and Xt.
  double matrix_strength = 0, matrix_shear_strength = 0, fibre_strength = 0;
  /// J/m^2: G_Ic and G_IIc of matrix cracks, and the fibre fracture energy.
  double matrix_G_Ic = 0, matrix_G_IIc = 0, fibre_G = 0;
  /// K = alpha E / h of the crack faces (E across the facet, h the cell size).
  double penalty_factor = 2;
  /// The crack faces' springs fitted to the elements' step and their contact held by
  /// impulses (`Crack faces = fitted`), instead of K = alpha E / h and penalty contact.
  bool fitted_faces = false;
  double friction = 0.3; ///< Coulomb coefficient of crack faces in contact
  unsigned int check_interval = 10; ///< steps between checks
  /// > 0: facets are only checked in cells whose largest Hoffman index reaches this
  /// (0: every facet is checked).
  double imminence = 0;

  bool
  on(const unsigned int ply) const
  {
    return ply < plies.size() && plies[ply];
  }
  bool
  any() const
  {
    return std::find(plies.begin(), plies.end(), true) != plies.end();
  }
};

/**
 * A rigid striker guided along z (a drop-weight tower's carriage): it moves down onto
 * the laminate, its nose in frictionless penalty contact with every outer face of the
 * plies (the top surface, crack faces, fragments), and it rebounds. Gravity is left out
 * (m g is small beside the contact force of an impact).
 */
struct ImpactorSpec
{
  enum class Shape
  {
    none,       ///< no impactor (nothing is paid for it)
    hemisphere, ///< a hemispherical nose of radius R on a cylinder of radius R
    flat,       ///< a flat-ended cylinder of radius R
    cylinder    ///< a cylinder of radius R and length L lying along x or y
  };
  Shape shape = Shape::none;
  double radius = 0;           ///< m
  double length = 0;           ///< m (cylinder)
  bool along_x = true;         ///< cylinder axis along x, else along y
  std::array<double, 2> axis{}; ///< x, y of the nose's axis (centre of a cylinder)
  double gap = 0;              ///< m, the nose above the laminate's top at t = 0
  double mass = 0;             ///< kg, of the modelled part (a quarter model: a quarter)
  double velocity = 0;         ///< m/s towards the laminate (-z) at t = 0
  double penalty_factor = 1;   ///< contact stiffness k = alpha E3 / h per unit area
  double contact_stiffness = 0; ///< N/m^3; 0: from the penalty factor

  bool
  on() const
  {
    return shape != Shape::none;
  }
};

/**
 * FE/DE regions (paper section 2, Fig. 1): the plies are discrete bodies only inside a
 * box of the plan (the damage-prone region: debonding interfaces, cracks); outside it
 * the laminate is one continuum body, the plies merged through the thickness on a
 * coarser in-plane grid, with no interfaces and no fracture. Tied, non-matching
 * transition interfaces join each discrete ply's side faces to the continuum.
 */
struct RegionSpec
{
  bool on = false; ///< off: the whole laminate is discrete
  /// The discrete box in the plan: x0 <= x <= x1, y0 <= y <= y1.
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  double cell_size = 0;             ///< m, in-plane cell size of the continuum
  unsigned int plies_per_layer = 1; ///< plies merged into one continuum cell layer
  double penalty_factor = 10;       ///< transition tie k = alpha E_max / h

  /// (x, y) lies inside the discrete box (within @p tol).
  bool
  inside(const double x, const double y, const double tol = 0) const
  {
    return x > x0 - tol && x < x1 + tol && y > y0 - tol && y < y1 + tol;
  }
};

struct TimeSpec
{
  double end_time = 0;
  bool automatic_step = true;
  double safety_factor = 0.9;
  double fixed_step = 0;
  double damping = 0;       ///< mass-proportional damping coefficient, 1/s
  unsigned int threads = 0; ///< 0: all cores
  /// Selective mass scaling (doc/theory.md §3b): the time step the run should take
  /// (0: off), and the most mass it may add, as a fraction of the model's.
  double mass_scaling_step = 0, max_added_mass = 0.1;
  /// Inertia is what the scene is about (`Time / Response = dynamic`): its driven
  /// loadings are not held to the quasi-static lag.
  bool dynamic = false;

  /// The threads a run asks for: @p option (the command line) if set, else this
  /// scene's setting, where 0 means all cores.
  unsigned int
  requested_threads(const unsigned int option = 0) const
  {
    const unsigned int n = option > 0 ? option : threads;
    return n > 0 ? n : std::max(1u, std::thread::hardware_concurrency());
  }
};

struct ProbeSpec
{
  std::string name;
  std::array<double, 3> point;
};

struct OutputSpec
{
  std::string directory = "output";
  double vtu_interval = 0;     ///< s; 0: first and last state only
  double history_interval = 0; ///< s; 0: every step
  double progress_seconds = 2;
  double checkpoint_interval = 0;     ///< s (simulated); 0: none
  double checkpoint_wall_seconds = 0; ///< s (wall clock); 0: none
  bool write_vtu = true;
  std::vector<ProbeSpec> probes;
};

/// An entry set more than once: the last value counts (appending overrides to a
/// scene is allowed); `--check` lists them.
struct OverriddenEntry
{
  std::string entry;     ///< "Time / End time"
  std::string value;     ///< the value that was overridden
  std::string place;     ///< where it was set: "line 12" or "common.prm line 3"
  std::string new_value; ///< the value that replaced it
  std::string new_place;
};

struct Scene
{
  std::string file; ///< where it was read from
  /// Entries of the file set more than once, in the order of the overriding lines.
  std::vector<OverriddenEntry> overridden;
  double length_x = 0, length_y = 0;
  std::vector<PlySpec> plies;
  std::map<std::string, OrthotropicMaterial> materials;
  MeshSpec mesh;
  std::vector<BoundaryConditionSpec> boundary_conditions;
  std::vector<LoadSpec> loads;
  std::vector<InitialVelocitySpec> initial_velocities;
  /// One per ply interface, bottom first (interface k joins plies k and k + 1).
  std::vector<InterfaceSpec> interfaces;
  PlasticitySpec plasticity;
  FractureSpec fracture;
  ImpactorSpec impactor;
  RegionSpec regions;
  TimeSpec time;
  OutputSpec output;
  /// Every entry as read, ("Section / Entry", value): what a restart compares.
  std::vector<std::pair<std::string, std::string>> entries;
};
} // namespace plydem
