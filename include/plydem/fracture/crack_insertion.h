#pragma once
/**
 * @file
 * Intra-ply fracture at run time (paper section 2): at most every `Fracture / Check
 * interval` steps, and more often as a facet nears its strength, the Hoffman index (paper section 5) at the quadrature points flags the cells
 * where a crack is imminent; their facets parallel to the fibres (matrix cracks) and
 * normal to them (fibre breaks) are checked against the facet criterion
 *   (<sigma_n> / sigma_N)^2 + (tau / sigma_T)^2 >= 1
 * on the traction sigma . n of the mean stress of the two cells (the onset surface of
 * the crack-face law, fracture/crack_law.h). The facets that pass are inserted, in the
 * order of (ply, cell, face): the ply's vertices are duplicated by the topological rule
 * (mesh/laminate_mesh.h, separate_faces), the model is rebuilt with the new crack set
 * and the state moved onto it (solver/rebuild.h), and each new crack point starts at
 * its facet's traction, so that no force jumps when the faces separate.
 */
#include <plydem/fracture/crack_law.h>
#include <plydem/solver/state.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace plydem
{
class Model;
class Ply;
struct HoffmanModel;

/// A facet that has reached its strength (insert() starts its faces at the traction
/// they carry when it inserts them).
struct CrackedFacet
{
  unsigned int ply = 0, cell = 0, face = 0;
  CrackKind kind = CrackKind::matrix;
  double area = 0; ///< m^2
};

class CrackInsertion
{
public:
  /// Prepares the imminence check of the plies of @p model where fracture is on.
  explicit CrackInsertion(const Model &model);
  ~CrackInsertion();

  /// Whether the check is due after the step @p state has just taken.
  bool
  due(const State &state) const;

  /// On several MPI ranks: the facets this rank checks (those of the cells it owns) and
  /// how the findings of all ranks are joined (every rank gets every facet found and
  /// the largest index of a facet left closed).
  struct Scope
  {
    std::function<bool(unsigned int ply, unsigned int cell)> mine;
    std::function<void(std::vector<CrackedFacet> &found, double &largest)> join;
  };

  /// The facets that have reached their strength at @p state, in insertion order; sets
  /// when the next check is due (state.crack_check). With @p scope, the facets of this
  /// rank's cells, joined with the other ranks' (the state must be whole on every rank).
  std::vector<CrackedFacet>
  check(const Model &model, State &state, const Scope *scope = nullptr);

  /**
   * Inserts @p facets: rebuilds @p model with their vertices duplicated and moves
   * @p state onto it, with the next time step from @p time_step (of the new model).
   * Returns the new model, or null when every facet was cracked already (nothing
   * changes). When @p time_step throws, @p state is left as it was.
   */
  std::unique_ptr<Model>
  insert(const Model &model,
         State &state,
         const std::vector<CrackedFacet> &facets,
         const std::function<double(const Model &)> &time_step);

  /// How many facets of ply @p ply of @p model may crack, by kind (matrix, fibre): facets
  /// within 5° of the fibre plane or normal to the fibres, not cracked yet. An off-axis
  /// ply on the laminate grid has none.
  static std::array<std::size_t, 2>
  facet_counts(const Model &model, const Ply &ply);

private:
  struct PlyFacets;
  std::vector<std::unique_ptr<HoffmanModel>> hoffman; ///< per ply (null: no Hoffman gate)
  std::vector<std::unique_ptr<PlyFacets>> facets;     ///< per ply, of the model last seen
  const Model *facets_of = nullptr;

  void
  build_facets(const Model &model);
  /// The facets of ply @p ply of @p model that may crack (not cracked yet), in the
  /// order of (cell, face).
  static std::unique_ptr<PlyFacets>
  ply_facets(const Model &model, const Ply &ply);
};

/// Whether a strip (@p one_cell: a single cell along x, along y) leaves out cracks of
/// @p kind in @p ply by its idealisation: their normal lies within 5° of the axis along
/// which nothing varies (plane strain), e.g. matrix cracks of a 0° ply in a beam along x.
bool
strip_leaves_out(const Ply &ply, CrackKind kind, const std::array<bool, 2> &one_cell);

/// A warning for ply @p ply, where fracture is on, that has no facet of one kind or of
/// either kind that can crack (@p counts from CrackInsertion::facet_counts), e.g. a ±45°
/// ply on the laminate grid; empty when it has both, or where the missing kind is one
/// that a strip (@p one_cell) leaves out anyway (strip_leaves_out).
std::string
uncrackable_ply(const Ply &ply,
                const std::array<std::size_t, 2> &counts,
                const std::array<bool, 2> &one_cell = {{false, false}});

/// The fragments of @p model at @p state.
Fragments
count_fragments(const Model &model, const State &state);

/// Interface points of @p model that are fully debonded at @p state (crack faces and ply
/// interfaces): the fragments can only have changed when this has or the model has.
unsigned long
count_debonded(const Model &model, const State &state);
} // namespace plydem
