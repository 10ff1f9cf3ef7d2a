#pragma once
/**
 * @file
 * Kinematic ties of intact interface points (`Interfaces / Intact points = tie`,
 * doc/theory.md §4c): the slave node of a tied point follows its partner point on the
 * master face, u_s = sum_b N_b u_b (LS-DYNA's tied contact, Abaqus/Explicit's *TIE).
 * Within a step its force and its mass are carried to the master nodes,
 *   f_b += N_b f_s,  M_b += N_b m_s  (lumped),
 * the masters are integrated with them, and the slave takes the interpolated velocity.
 * Momentum is exact (sum_b N_b = 1), the tie does no work (its forces on the slave and
 * the masters are equal and opposite at the same velocity), and the kinetic energy is
 * that of the masters' tied masses. A tie costs nothing in the stable step: it stiffens
 * nothing, it only joins masses.
 *
 * The tie's force on the slave is what it takes to move it with its partner point,
 *   lambda = m_s (v_new / damp_b - damp_a v_old) / h + f_s,
 * and lambda / w (w the point's area) in the point's frame is its traction: on a
 * debonding interface a point whose traction reaches the onset criterion
 * (<t_N> / sigma_N)^2 + (t_T / sigma_T)^2 >= 1 is released, and its law starts there on
 * the softening branch (Model's release law; the start as for crack faces).
 */
#include <plydem/solver/update_kernel.h>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace plydem
{
class Model;
struct State;

/// Some interface of @p model has points that may be tied.
bool
has_ties(const Model &model);

/// What a user should know before trusting the ties of @p model (empty: nothing): on
/// degree-2 plies ties take nodal interface points, which delaminate more than the Gauss
/// points of the penalty form's default (the 6.2 plates: 1.27-1.36 x the area; ties and
/// springs at the same nodal points within 6 %; doc/performance.md, "Ties against
/// penalty springs").
std::string
tie_caveat(const Model &model);

class TieSet
{
public:
  /// The ties @p model's interfaces allow (empty without `Intact points = tie`).
  explicit TieSet(const Model &model);

  /// No interface of the model has ties.
  bool
  empty() const
  {
    return candidates.empty();
  }

  /// The ties of the points that are tied in @p state (call when they may have changed:
  /// a new state, a restart, a release), and the masses they give.
  void
  refresh(const State &state);

  /// Per node: its mass with the tied slaves' carried to it (a tied slave keeps its
  /// own, unused: it is not integrated).
  const std::vector<double> &
  mass() const
  {
    return tied_mass;
  }

  /// Whether @p node is the slave of a tie now (its constraints are its masters').
  bool
  is_slave(const unsigned int node) const
  {
    return !slave_flag.empty() && slave_flag[node] != 0;
  }

  /// Every node any tie may touch (sorted): the solver leaves them to the update pass.
  const std::vector<unsigned int> &
  nodes() const
  {
    return touched;
  }

  /// Before the update: keeps each tied slave's force and velocity, carries its force to
  /// its masters and zeroes it (the slave then coasts, undone by follow()).
  void
  carry_forces(double *force, const State &state);

  /// Sets the velocity of every tied slave in @p v to that of its partner point.
  void
  interpolate_slaves(std::vector<double> &v) const;

  /// After the update and the constraints: each tied slave takes the velocity of its
  /// partner point and its displacement step; the kinetic energy @p ke and damping sum
  /// @p dd lose the slave's coasting terms (UpdateSums).
  void
  follow(State &state, const UpdateCoefficients &c, double &ke, double &dd) const;

  /// Releases the tied points of debonding interfaces whose tie traction has reached
  /// the onset criterion: their law starts at that traction (scaled back onto the onset
  /// surface where the step overshot it). Returns the energy their springs hold at the
  /// start less the kinetic energy the release of a non-matching tie loses (J); on one
  /// process refreshes the ties when any was released (on several
  /// ranks the solver shares the released points first, then refreshes).
  double
  release_at_onset(State &state, const UpdateCoefficients &c);

  /// On several ranks: this rank integrates the ties whose slave @p node_rank gives it
  /// (partition_model() puts a slave with its masters). Throws InputError where a tie's
  /// master nodes lie on several ranks (a non-matching pair across the partition).
  void
  set_rank(const std::vector<unsigned int> &node_rank,
           unsigned int rank,
           const std::string &scene_file);

  /// The points release_at_onset() released in its last call (interface, point).
  const std::vector<std::pair<unsigned int, unsigned int>> &
  last_released() const
  {
    return released_points;
  }

private:
  struct Tie
  {
    unsigned int interface, point, slave;
    unsigned int n_masters;
    std::array<unsigned int, 9> masters;
    std::array<double, 9> values;
  };
  /// The kinetic energy the release of @p t loses, as its masters' velocities are kept
  /// and its slave's mass leaves them (J).
  double
  kinetic_loss(const Tie &t, const State &state) const;

  const Model &model;
  /// Every point that may be tied, and the nodes they touch.
  std::vector<Tie> candidates;
  std::vector<unsigned int> touched;
  /// The ties now, with their slaves' force and old velocity of the step.
  std::vector<Tie> ties;
  std::vector<std::array<double, 6>> kept;
  std::vector<double> tied_mass;
  std::vector<unsigned char> slave_flag;
  std::vector<std::pair<unsigned int, unsigned int>> released_points;
  /// Per node, its rank, and this rank (empty: one process, every tie is this one's).
  std::vector<unsigned int> node_rank;
  unsigned int rank = 0;
  /// The ties this rank integrates: indices into ties.
  std::vector<unsigned int> own;
};
} // namespace plydem
