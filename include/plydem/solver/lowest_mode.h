#pragma once
/**
 * @file
 * The model's lowest natural frequency before a run, for the loading-rate advice of
 * `--check` (doc/theory.md §13): Lanczos iteration on M^-1/2 K M^-1/2 with the lumped
 * mass M and the stiffness K applied matrix-free by the explicit step's own force
 * evaluation about the initial state, every constrained degree of freedom held at zero.
 */

namespace plydem
{
class Model;

/// What lowest_mode() found.
struct LowestMode
{
  /// Hz. The smallest Ritz value bounds the lowest eigenvalue from above, so this is an
  /// upper bound of the lowest frequency, within a few per cent where converged.
  double frequency = 0;
  /// |K s - lambda M s| / (lambda |M s|) of the Ritz pair (its eigenvalue lies within
  /// this fraction of the true one).
  double residual = 0;
  unsigned int iterations = 0;
  bool converged = false;
  /// Nothing holds the model: its lowest mode is a rigid-body motion (frequency 0).
  bool rigid = false;
};

/// The lowest natural frequency of @p model as it starts (reference configuration,
/// intact interfaces, pre-cracks open), at most @p max_iterations force evaluations on
/// @p threads threads (0: the scene's setting). Contact of pre-cracked faces enters
/// only where they close, so it is an estimate where they would.
LowestMode
lowest_mode(const Model &model, unsigned int max_iterations, unsigned int threads = 0);
} // namespace plydem
