#pragma once
/**
 * @file
 * A change of topology at run time: one ply's triangulation replaced (e.g. with the
 * vertices of some faces duplicated) and the State moved onto the new model. The new
 * model is built from the scene and the changed Topology, so it is the model a restart
 * builds from a checkpoint. The state moves by the old-cell map of the change: the
 * local node a of a new cell is the local node a of its old cell, which gives every new
 * node its old node (a node and its twins inherit u and v); the lumped mass is
 * re-lumped from the new cells; quadrature history follows its cell; interface points
 * keep their history and follow their partner faces; constraints, loads and probes are
 * derived again on the new nodes.
 */
#include <plydem/solver/model.h>
#include <plydem/solver/state.h>

#include <memory>
#include <vector>

namespace plydem
{
/// A new mesh for one ply.
struct PlyChange
{
  unsigned int ply = 0;
  PlyMesh mesh;
  /// For every cell of the new mesh, the cell of the current mesh it replaces (the same
  /// vertex order); empty: the identity.
  std::vector<unsigned int> old_cell;
  /// Faces the change has separated, tied together again (empty: left free).
  std::vector<FacePair> tied_faces;
  double tie_stiffness = 0; ///< N/m^3
};

/// The new model of @p model after @p change.
std::unique_ptr<Model>
rebuild_model(const Model &model, const PlyChange &change);

/// For every node of @p after, its node in @p before (global numbers).
std::vector<unsigned int>
old_node_of_new(const Model &before, const Model &after, const PlyChange &change);

/// @p state of @p before moved onto @p after, with the time step @p new_dt for the next
/// step (the caller takes it from the new model's stable step, which a stiff tie lowers).
State
transfer_state(const Model &before, const State &state, const Model &after, const PlyChange &change,
               double new_dt);
} // namespace plydem
