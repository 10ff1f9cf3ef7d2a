#pragma once
/**
 * @file
 * Kinematic contact of released interface points (`Interfaces / Released contact =
 * kinematic`, with `Intact points = tie`; doc/theory.md §4d). A released point keeps its
 * law's springs, fitted to the elements' step, for the softening branch; where its faces
 * would interpenetrate at t^{n+1} an impulse along the normal closes the gap exactly
 * (the forward-increment Lagrange multiplier of Carpenter, Taylor & Katona 1991), shared
 * by the slave node and the master face's nodes by their masses:
 *   P = -g / (dt W),  W = sum_d n_d^2 (1/m_s + sum_b N_b^2 / M_b)  (constrained d: 0),
 *   dv_s = -P n / m_s,  dv_b = P N_b n / M_b.
 * Momentum is exact, the contact pushes only, and it costs nothing in the stable step.
 * A debonded point in contact also takes a Coulomb stick impulse on its relative
 * tangential velocity, at most mu P. The impulses' work, the trapezoid of their forces
 * over the velocities of the two half steps (as the reactions of constraints), is
 * booked as dissipation: normal claps in `released_contact`, sliding in `friction`.
 */
#include <plydem/solver/update_kernel.h>

#include <array>
#include <vector>

namespace plydem
{
class Model;
struct State;
struct Energies;
class TieSet;

/// Some interface of @p model holds its released points in contact kinematically.
bool
has_kinematic_contact(const Model &model);

/// Books @p work of ReleasedContact::apply() (summed over ranks) as dissipation: the
/// claps' in released_contact, the sliding's in friction, each with the pending half
/// of the step before.
void
book_released_contact(Energies &e, const std::array<double, 4> &work);

class ReleasedContact
{
public:
  /// The points of @p model's interfaces with kinematic released contact.
  explicit ReleasedContact(const Model &model);

  /// No interface of the model has kinematic released contact.
  bool
  empty() const
  {
    return points.empty();
  }

  /// Before the update: keeps v^{n-1/2} of the nodes of released points.
  void
  keep_velocities(const State &state);

  /// After the update, the constraints and the ties (v^{n+1/2}, u^{n+1}): impulses on
  /// the released points whose faces would interpenetrate, with @p mass the masses the
  /// update used. Adds their change of the kinetic energy to @p ke (as the update
  /// counts it). Returns the work of this rank's impulses (book_released_contact()
  /// books it, summed over ranks): {normal, friction} over [t^{n-1}, t^n] and, pending
  /// for the next step, over [t^n, t^{n+1}]. @p node_rank
  /// and @p rank tell which nodes this rank integrates (empty: all); a point with a node
  /// elsewhere is left to its springs. @p ties (may be null): points on a tie slave are left out.
  std::array<double, 4>
  apply(State &state,
        const double *mass,
        const UpdateCoefficients &c,
        double &ke,
        const std::vector<unsigned int> &node_rank,
        unsigned int rank,
        const TieSet *ties);

private:
  struct Point
  {
    unsigned int interface, point;
  };
  /// One point's nodes, weights and inverse masses per component (0 where a boundary
  /// condition holds the dof).
  struct ContactPair
  {
    unsigned int n = 0; ///< nodes: the slave first, then the master face's
    unsigned int node[10];
    double weight[10]; ///< 1 for the slave, -N_b for the masters
    double inverse_mass[10][3];

    /// axis . (sum_b N_b v_b - v_s): the rate of the gap along @p axis of @p v.
    double
    rate(const double *v, const double *axis) const
    {
      double r = 0;
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int d = 0; d < 3; ++d)
          r -= weight[a] * axis[d] * v[3 * std::size_t(node[a]) + d];
      return r;
    }
    /// sum of weight^2 axis_d^2 / m: the pair's inverse effective mass along @p axis.
    double
    inverse_effective_mass(const double *axis) const
    {
      double w = 0;
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int d = 0; d < 3; ++d)
          w += weight[a] * weight[a] * axis[d] * axis[d] * inverse_mass[a][d];
      return w;
    }
  };
  /// An impulse of the step: raises the pair's gap rate along axis by impulse times
  /// its inverse effective mass (normal: pushes apart; friction: against the slide).
  struct Impulse
  {
    ContactPair pair;
    double axis[3];
    double impulse = 0;
    bool friction = false;
  };
  /// The pair of @p pt; false where a node is another rank's or a tie's slave.
  bool
  make_pair(const State &state,
            const Point &pt,
            const double *mass,
            const std::vector<unsigned int> &node_rank,
            unsigned int rank,
            const TieSet *ties,
            ContactPair &pair) const;
  /// The normal gap of @p pair along @p normal at the current displacements, less its
  /// reference separation @p g0 (along the normal).
  double
  normal_gap(const State &state,
             const double *g0,
             const ContactPair &pair,
             const double *normal) const;
  /// Applies @p impulse along @p axis to the pair's nodes; returns the kinetic energy's
  /// change as the update counts it.
  double
  push(State &state,
       const ContactPair &pair,
       const double *axis,
       double impulse,
       const double *mass,
       const UpdateCoefficients &c) const;
  /// The direction and speed of the slave's slide on the master face after @p normal.
  bool
  stick(const State &state, const Impulse &normal, double *axis, double &speed) const;
  /// The work of the step's impulses (apply()).
  std::array<double, 4>
  work(const State &state, const UpdateCoefficients &c) const;
  const Model &model;
  std::vector<Point> points;
  /// Per dof: constrained by a boundary condition (infinite mass for the impulses).
  std::vector<unsigned char> fixed;
  /// v^{n-1/2} of the nodes of points that are not tied (3 per node; other entries
  /// stale).
  std::vector<double> v_old;
  /// u^n of the nodes the frames of those points read.
  std::vector<double> u_old;
  std::vector<Impulse> applied;
};
} // namespace plydem
