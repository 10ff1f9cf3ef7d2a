#pragma once
/**
 * @file
 * Face-to-face penalty interface between two plies: plain data and pure functions,
 * no deal.II (compiled for the host CPU like the element kernel).
 *
 * Each interface point is a quadrature point of a face of the "slave" ply paired with
 * its closest point on a face of the "master" ply. The gap is
 *   g = x_m - x_s - g0,   x = X + u interpolated with the face shape functions,
 * with g0 the reference gap of the pairing (zero for matching flat plies). The local
 * frame (n, t1, t2) follows the current slave face: t_k = T_k + sum_a u_a (dN_a/dX . T_k),
 * n = t1 x t2 / |t1 x t2|, so the split into normal and tangential gap is correct under
 * large rotations. The law turns the local gap into a local traction; the traction
 * times the point's area weight acts on the slave nodes (+) and the master nodes (-),
 * equal and opposite, so momentum is conserved.
 */
#include <array>
#include <vector>

namespace plydem
{
/// Linear penalty tie: t_N = k_N g_N, t_T = k_T g_T (bonded plies).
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
  unsigned int n_points       = 0;
  unsigned int nodes_per_side = 0; ///< face nodes of one side (3, 4, 6 or 9)
  /// [p][a]: global node, shape value, and for the slave side the tangential
  /// derivatives dN_a/dX . T1 and . T2.
  std::vector<unsigned int> slave_nodes, master_nodes;
  std::vector<double>       slave_values, master_values, slave_dt1, slave_dt2;
  /// [p][3]: reference tangents T1, T2 of the slave face and the reference gap g0.
  std::vector<double> t1, t2, g0;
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
 * internal minus contact forces); returns the stored energy. @p X are reference
 * positions and @p u displacements, 3 per global node.
 */
double
add_interface_forces(const InterfacePoints &points,
                     const TiedLaw         &law,
                     unsigned int           begin,
                     unsigned int           end,
                     const double          *X,
                     const double          *u,
                     double                *force);

/// The state of point @p p (output path).
InterfacePointState
interface_point_state(const InterfacePoints &points,
                      const TiedLaw         &law,
                      unsigned int           p,
                      const double          *X,
                      const double          *u);
} // namespace plydem
