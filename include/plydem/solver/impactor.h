#pragma once
/**
 * @file
 * A rigid impactor guided along z in frictionless penalty contact with the outer faces
 * of the plies (doc/theory.md §8e). Node-to-surface: a node that has entered the
 * impactor by p is pushed out along the impactor's surface normal with the force
 * k A p, where A is the node's share of the outer faces it lies on and k the contact
 * stiffness per unit area; the impactor takes the opposite z-force (a guide takes its
 * lateral part). The potential k A p^2 / 2 is the contact energy, so a step conserves
 * energy as central differences do, and the momentum the impactor loses is the
 * momentum the plies gain, to round-off.
 */
#include <plydem/scene/scene.h>

#include <vector>

namespace plydem
{
/// The impactor as the step sees it: its shape and every node it may touch.
struct ImpactorContact
{
  ImpactorSpec spec;
  /// z of the nose's lowest point at t = 0 (reference configuration).
  double tip_z0 = 0;
  /// Nodes on outer faces of the plies (global numbers), and their k A, N/m.
  std::vector<unsigned int> nodes;
  std::vector<double> stiffness;
  /// Per model ply and cell: the largest over the cell's nodes of 4 k A / m of its own
  /// outer faces' springs against its own share of the node's mass, 1/s^2. It bounds
  /// the contact's omega^2 (counted as in the stable step) at every node of the cell,
  /// whichever way a crack splits the node: what mass scaling by cells must lower.
  std::vector<std::vector<double>> cell_omega2;
  /// The nodes nearest the axis on the laminate's top and bottom (the indentation).
  unsigned int top_node = 0, bottom_node = 0;
};

/// How far the point @p x has entered the impactor whose lowest point is at @p tip_z
/// (<= 0: outside), and in @p n the unit direction that pushes it out.
double
impactor_penetration(const ImpactorSpec &spec, double tip_z, const double *x, double *n);

/// What the contact adds up at one evaluation.
struct ContactTotals
{
  double force_z = 0; ///< on the impactor, +z up, N
  double energy = 0;  ///< sum of k A p^2 / 2, J
  unsigned int nodes = 0; ///< nodes in contact
};

/**
 * Adds the contact forces at displacement @p u (reference positions @p X, 3 per node)
 * to @p force (internal minus external, so a push on a node subtracts), the tip at
 * @p tip_z. With @p skip, only the nodes k with skip[k] == 0 (a rank's own); with
 * @p each, node k's z-force on the impactor, energy and contact (1) go to each[3k], each[3k + 1],
 * each[3k + 2] (zero out of contact), so that totals over ranks can be summed in the nodes' order.
 */
ContactTotals
add_impactor_forces(const ImpactorContact &contact,
                    double tip_z,
                    const double *X,
                    const double *u,
                    double *force,
                    const unsigned char *skip = nullptr,
                    double *each = nullptr);

/// The totals of per-node contact values as add_impactor_forces() sums them.
ContactTotals
sum_impactor_contact(const std::vector<double> &each);

/// Nodes within the impactor's footprint in the plan (those it can reach without
/// the plies moving sideways by more than @p margin).
bool
in_footprint(const ImpactorSpec &spec, const double *x, double margin);
} // namespace plydem
