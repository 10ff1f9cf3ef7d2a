#pragma once
/**
 * @file
 * Face-to-face penalty interface between two plies: plain data and pure functions,
 * no deal.II (compiled for the host CPU like the element kernel).
 *
 * Each interface point is a quadrature point of the faces of the "slave" ply paired
 * with its closest point on a face of the "master" ply. The displacement jump is
 *   [u] = sum_b N_b u_b (master) - sum_a N_a u_a (slave),
 * and the local frame (n, t1, t2) follows the current master face at the partner
 * point: a_r = A_r + sum_b dN_b/dr u_b (likewise a_s), n = +-a_r x a_s / |a_r x a_s|
 * oriented from slave to master, t1 = a_r / |a_r|, t2 = n x t1; so the split into
 * normal and tangential gap is correct under large rotations. The law turns the local
 * gap into a local traction; the traction times the point's area weight acts on the
 * slave nodes (+) and the master nodes (-), equal and opposite, so momentum is
 * conserved.
 */
#include <plydem/interface/cohesive_law.h>

#include <array>
#include <vector>

namespace plydem
{
/// Linear penalty tie: t_N = k_N g_N, t_T = k_T g_T (bonded plies). The gap is the
/// displacement jump, so the plies are stress-free in the reference configuration
/// whatever the pairing tolerance.
struct TiedLaw
{
  double normal_stiffness;     ///< N/m^3
  double tangential_stiffness; ///< N/m^3

  /// Local traction from the local gap (normal first); returns the stored energy
  /// density (J/m^2).
  double
  traction(const double gap[3], double t[3]) const
  {
    t[0] = normal_stiffness * gap[0];
    t[1] = tangential_stiffness * gap[1];
    t[2] = tangential_stiffness * gap[2];
    return 0.5 * (t[0] * gap[0] + t[1] * gap[1] + t[2] * gap[2]);
  }
};

/// The paired points of one interface.
struct InterfacePoints
{
  unsigned int n_points = 0;
  unsigned int slave_per_point = 0;  ///< 1 for nodal quadrature, the face's nodes for Gauss
  unsigned int master_per_point = 0; ///< the master face's nodes (3, 4, 6 or 9)
  /// +1 when a_r x a_s of the master face points from the slave to the master, else -1.
  double normal_sign = 1;
  /// [p][a]: slave nodes and shape values.
  std::vector<unsigned int> slave_nodes;
  std::vector<double> slave_values;
  /// [p][b]: master nodes, shape values and derivatives along the unit-face axes r, s.
  std::vector<unsigned int> master_nodes;
  std::vector<double> master_values, master_dr, master_ds;
  /// [p][3]: reference tangents A_r, A_s of the master face, and the reference gap
  /// x_m - x_s of the pairing (zero for matching flat plies).
  std::vector<double> tangent_r, tangent_s, g0;
  /// [p]: area weight (m^2).
  std::vector<double> weight;
};

/// Gap and traction of one interface point in the local frame, with the frame.
struct InterfacePointState
{
  double gap[3], traction[3];
  double normal[3], tangent1[3], tangent2[3];
};

/**
 * Subtracts the interface forces of points [begin, end) from @p force (which holds
 * internal minus contact forces); returns the stored energy. @p u are displacements,
 * 3 per global node.
 */
double
add_interface_forces(const InterfacePoints &points,
                     const TiedLaw &law,
                     unsigned int begin,
                     unsigned int end,
                     const double *u,
                     double *force);

/// What a debonding interface adds up in one call.
struct InterfaceTotals
{
  double stored = 0;   ///< recoverable energy, J
  double fracture = 0; ///< fracture energy released in this call, J
  double friction = 0; ///< frictional work of this call, J
};

/**
 * The same with a debonding law (Mi-Crisfield or Benzeggagh-Kenane with contact and
 * friction): advances the history @p state of points [begin, end) (call once per step).
 */
InterfaceTotals
add_debonding_interface_forces(const InterfacePoints &points,
                               const CohesiveParameters &parameters,
                               CohesiveState *state,
                               unsigned int begin,
                               unsigned int end,
                               const double *u,
                               double *force);

/// The state of point @p p of a debonding interface, from a copy of its history.
InterfacePointState
interface_point_state(const InterfacePoints &points,
                      const CohesiveParameters &parameters,
                      CohesiveState state,
                      unsigned int p,
                      const double *u);

/// The state of point @p p (output path).
InterfacePointState
interface_point_state(const InterfacePoints &points,
                      const TiedLaw &law,
                      unsigned int p,
                      const double *u);
} // namespace plydem
