#pragma once
/**
 * @file
 * The discrete model of a scene: the plies, the paired interfaces between them, the
 * constrained degrees of freedom, the nodal loads, initial velocities and probes, in
 * one node numbering, ply by ply. It holds nothing that a step changes (that is the
 * State); a run that changes the topology (a ply rebuilt with duplicated vertices)
 * builds a new Model from the scene and the changed Topology and moves the State onto
 * it (solver/rebuild.h).
 */
#include <plydem/fracture/crack_law.h>
#include <plydem/interface/crack_tie.h>
#include <plydem/interface/interface_builder.h>
#include <plydem/scene/scene.h>
#include <plydem/scene/time_function.h>
#include <plydem/solver/impactor.h>
#include <plydem/solver/ply.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace plydem
{
/// Master shape values of a tie at or below this are round-off (a slave node on the edge
/// of its partner face): the tie leaves those nodes out.
constexpr double tie_weight_floor = 1e-12;

/// One interface between adjacent plies with its law.
struct ModelInterface
{
  PairedInterface paired;
  /// The penalty stiffnesses: the tie, or the undamaged stiffness of a debonding law.
  TiedLaw law;
  /// A debonding law (Mi-Crisfield or Benzeggagh-Kenane); otherwise the plies are tied.
  bool debonding = false;
  CohesiveParameters cohesive;
  /// Points inside the scene's initial crack (they start debonded).
  std::vector<bool> initially_debonded;
  /// Joins two sides of one ply separated by a rebuild (a crack tie or the faces of a
  /// crack), not two plies.
  bool internal = false;
  /// The crack set of the topology whose faces this interface joins (crack faces only).
  unsigned int crack_set = static_cast<unsigned int>(-1);
  /// Ties a discrete ply's side faces to the continuum of FE/DE regions (below: the ply,
  /// above: the continuum body); never debonds.
  bool transition = false;
  /// Intact points held by kinematic ties (`Interfaces / Intact points = tie`,
  /// solver/ties.h): per point, whether it can be tied (its slave node is in no other
  /// tie, none of its master nodes is a slave, its constraints are its masters'); empty:
  /// the penalty form.
  std::vector<unsigned char> tie_eligible;
  /// A tied interface all of whose points are tied: no springs, no work in the step.
  bool pure_tie = false;
  /// Debonding with ties: the stiffness of the springs a released point starts with
  /// (normal and tangential), fitted to the elements' step; 0 otherwise (N/m^3).
  double release_stiffness = 0;
  /// Released points in contact are held by impulses (solver/released_contact.h).
  bool kinematic_contact = false;

  bool
  is_crack() const
  {
    return crack_set != static_cast<unsigned int>(-1);
  }
};

/**
 * The cracked facets of one ply of one kind and face shape, in the order they were
 * inserted; their faces are joined by the crack-face law (fracture/crack_law.h).
 */
struct CrackSet
{
  unsigned int ply = 0;
  CrackKind kind = CrackKind::matrix;
  unsigned int corners = 4; ///< corners of the facets (4 quadrilaterals, 3 triangles)
  std::vector<FacePair> faces;
};

/// Faces of one ply separated by a rebuild and tied together again.
struct CrackTie
{
  unsigned int ply = 0;
  std::vector<FacePair> faces;
  double stiffness = 0; ///< N/m^3, normal and tangential
};

/**
 * What a run has changed of the scene's model: the meshes of rebuilt plies and the
 * ties across their duplicated vertices. Empty: the scene's model. A checkpoint
 * stores it, so that a restart rebuilds the same model.
 */
struct Topology
{
  /// Per ply: its mesh, or no cells for the scene's generated mesh.
  std::vector<PlyMesh> meshes;
  /// Per ply: the scene's mesh where it is costly to make (fibre-aligned, through Gmsh),
  /// kept so that a rebuild of another ply does not make it again; no cells otherwise.
  /// Not in checkpoints: a restart makes it again, the same.
  std::vector<PlyMesh> generated;
  std::vector<CrackTie> ties;
  /// Cracks inserted so far (fracture/).
  std::vector<CrackSet> cracks;
  /// With mass scaling: the eigenvalue targets (1/s^2) of the cells and of the springs
  /// that the first model chose, kept so that every rebuild adds the same mass to each
  /// cell and twins split it as they split the cell's own (0: not chosen yet).
  double mass_scaling_cell_target = 0, mass_scaling_spring_target = 0;
};

/// A constrained degree of freedom (global dof = 3 node + component).
struct Constraint
{
  enum class Kind
  {
    zero,
    displacement,
    velocity,
    /// Unilateral: u >= 0, a support the dof may leave (Type = support).
    support
  };
  unsigned int dof;
  Kind kind;
  double value;               ///< times the time function
  unsigned int time_function; ///< index into Model::time_functions
  unsigned int condition;     ///< index into Scene::boundary_conditions
};

/// A constraint that moves its degree of freedom (a nonzero displacement or velocity):
/// a driven loading, as the advisor and the quasi-static verdict count them.
inline bool
is_driven(const Constraint &c)
{
  return c.kind != Constraint::Kind::zero && c.value != 0;
}

/// A load as a sparse nodal vector times an amplitude.
struct NodalLoad
{
  std::vector<unsigned int> dofs;
  std::vector<double> values;
  unsigned int time_function;
  std::array<double, 3> total = {{0, 0, 0}}; ///< sum of the nodal forces
  std::string section;
};

struct Probe
{
  std::string name;
  unsigned int node;
  std::array<double, 3> position;
};

/// The stable time step and what limits it.
struct StableStep
{
  double element = 0;   ///< 2 / omega_max of the elements alone
  double interface = 0; ///< of the interface springs alone (inf if none)
  /// omega^2 of the ply interfaces' and cracks' springs alone, and of the impactor's
  /// contact springs alone, 1/s^2 (the larger sets `interface`).
  double spring_omega2 = 0, impactor_omega2 = 0;
  double combined = 0;  ///< 2 / sqrt(omega_e^2 + omega_i^2)
  std::string limited_by;
};

/// What selective mass scaling added (`Time / Mass scaling step`; doc/theory.md §3b).
struct MassScaling
{
  double step = 0;                   ///< the step asked for (0: off)
  double model_mass = 0;             ///< the model's mass before scaling, kg
  double added = 0;                  ///< total added, kg
  std::vector<double> added_per_ply; ///< kg, model ply order
  std::vector<double> added_mass;    ///< per node, kg (empty: off)
  unsigned int cells = 0, nodes = 0; ///< cells made heavier; nodes that got mass
};

class Model
{
public:
  /// Builds everything; throws InputError when the scene selects nothing it must.
  explicit Model(const Scene &scene, const Topology &topology = Topology());
  /**
   * The model of @p topology, which differs from @p previous's in ply @p changed alone (a
   * crack has rebuilt its mesh): the other plies, and the ply interfaces that do not
   * touch @p changed, are taken from @p previous and renumbered, not built again; the
   * same model as the scene's constructor builds, at a fraction of the cost.
   */
  Model(const Scene &scene, const Topology &topology, const Model &previous, unsigned int changed);
  ~Model();

  const Scene &scene;
  Topology topology;
  /// The plies, bottom first (model ply p is scene ply p), then the continuum body of
  /// FE/DE regions if the scene has one.
  std::vector<std::unique_ptr<Ply>> plies;
  std::vector<ModelInterface> interfaces;
  unsigned int n_nodes = 0;
  std::vector<double> X, mass; ///< 3 per node, 1 per node
  std::vector<Constraint> constraints;
  std::vector<NodalLoad> loads;
  std::vector<TimeFunction> time_functions;
  std::vector<double> initial_velocity; ///< 3 per node
  std::vector<Probe> probes;
  /// The rigid impactor and the nodes it may touch (null: none in the scene).
  std::unique_ptr<ImpactorContact> impactor;
  StableStep stable_step;
  MassScaling mass_scaling;

  /// The node nearest to @p point (reference configuration).
  unsigned int
  nearest_node(const std::array<double, 3> &point) const;

  /// "interface 2 (plies 2/3)", "the crack faces in ply 3", ... of interfaces[@p k].
  std::string
  interface_name(unsigned int k) const;

  unsigned int
  n_cells() const;
  /// The continuum body of FE/DE regions, or null.
  const Ply *
  continuum() const
  {
    return !plies.empty() && plies.back()->continuum() ? plies.back().get() : nullptr;
  }
  /// Interface points over all interfaces.
  unsigned int
  n_interface_points() const;
  /// Memory of the model and the solver's vectors, bytes.
  std::size_t
  memory_estimate(unsigned int threads) const;
  /// The ply that holds @p node.
  unsigned int
  ply_of_node(unsigned int node) const;

private:
  /// What the constructors share.
  void
  build();
  /// While a reuse constructor runs: the model to take unchanged parts from, and the
  /// ply that changed.
  const Model *previous = nullptr;
  unsigned int changed_ply = 0;
  /// Takes ply @p p from previous, renumbered from n_nodes; false where it changed.
  bool
  reuse_ply(unsigned int p);
  /// previous's interface between plies @p below and below + 1, renumbered; false where
  /// either ply changed.
  bool
  reuse_interface(unsigned int below);
  void
  build_plies();
  void
  build_interfaces();
  ModelInterface
  make_interface(unsigned int below) const;
  /// The transition ties of FE/DE regions: each ply's side faces to the continuum.
  void
  build_transitions();
  void
  build_ties();
  /// Which points of the interfaces with `Intact points = tie` can be tied (after the
  /// constraints).
  void
  build_tie_eligibility();
  void
  build_cracks();
  void
  build_constraints();
  void
  build_loads();
  void
  build_initial_velocity();
  void
  build_impactor();
  /// The (cell, face) pairs of ply @p ply that cracks and crack ties separated.
  std::set<std::pair<unsigned int, unsigned int>>
  opened_faces(unsigned int ply) const;
  void
  compute_stable_step();
  /// Per node, the largest Gershgorin row of the interface springs (counted as in the
  /// stable step) and of the impactor's contact springs: omega^2 = row / m.
  std::vector<double>
  spring_rows() const;
  /// Adds mass where the stable step is below `Time / Mass scaling step` / safety.
  void
  apply_mass_scaling();
  /// The eigenvalue targets of the cells and the springs for the scaling step, into
  /// topology (kept by every rebuild).
  void
  choose_mass_scaling_targets();
  /// Throws InputError when the scaled stable step falls short of the one asked for
  /// (a limit the added mass does not raise).
  void
  check_mass_scaling_reached() const;
  /// The elements' bound after mass scaling (0: the plies' own).
  double scaled_element_step = 0;
  /// Raises @p omega2 (with what limits it) by the impactor's contact springs.
  void
  impactor_stable_step(double &omega2, std::string &limit) const;
};
} // namespace plydem
