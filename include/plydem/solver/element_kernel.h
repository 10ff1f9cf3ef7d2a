#pragma once
/**
 * @file
 * The internal-force kernel of the explicit step: total-Lagrangian, orthotropic
 * St Venant-Kirchhoff. Plain data and pure functions; no deal.II, so this translation
 * unit may be compiled for the host CPU.
 *
 * Per quadrature point: H = sum_a u_a (x) dN_a/dX, F = I + H,
 * E = (H + H^T + H^T H) / 2 (Green-Lagrange), S = C : E (2nd Piola-Kirchhoff),
 * f_a += F S dN_a/dX JxW (the discrete form of paper eq. 3 in the reference
 * configuration), W = S : E / 2 JxW.
 */
#include <plydem/material/hoffman.h>
#include <plydem/solver/hourglass.h>

#include <array>
#include <vector>

namespace plydem
{
/**
 * Quadrature-point state of Hoffman plasticity of one ply, keyed by (cell, point):
 * plastic Green-Lagrange strain (laminate frame, engineering shear) and equivalent
 * plastic strain. A cell whose points have never yielded is skipped without reading
 * its state.
 */
struct PlasticState
{
  std::vector<double> plastic_strain; ///< [cell][q][6]
  std::vector<double> kappa;          ///< [cell][q]
  std::vector<unsigned char> yielded; ///< [cell]
};

/// Below this largest Green-Lagrange strain the stretched cells' stiffening (at most
/// 1 + 3 e in omega^2) stays within the safety factor's margin: the step is kept
/// (stretched_step() in explicit_solver.h).
constexpr double stretch_strain_within_safety = 0.02;
/// Cells stretched beyond this Green-Lagrange strain (the stretched step a tenth of the
/// step at rest) end the run as a numerical failure: no laminate is torn that far
/// unbroken (the cells between the fragments of a punched plate reach about 3, cells
/// flowing under Hoffman plasticity beyond 5).
constexpr double stretch_strain_limit = 33;

/// What one call of the force kernel adds up.
struct KernelTotals
{
  double strain_energy = 0;     ///< including the hourglass energy
  double hourglass_energy = 0;  ///< of one-point cells' hourglass control
  double plastic_dissipation = 0; ///< sigma . d eps_p JxW of this call
  /// The largest over the points of a bound of the Green-Lagrange strain's largest
  /// eigenvalue, at least 0 (how far a cell is stretched).
  double stretch_strain = 0;
  unsigned int failed_cell = static_cast<unsigned int>(-1);
  unsigned int failed_point = 0;
};

/**
 * One ply's cells as the kernel sees them. Cells with the same reference geometry
 * (same shape-function gradients and weights, e.g. every cell of a uniform or graded
 * box mesh with equal size) share one geometry table, which keeps the tables in cache.
 */
struct ElementBlock
{
  unsigned int nodes_per_cell = 0;
  unsigned int n_qp = 0;
  unsigned int n_cells = 0;
  /// Global node index of local node a of cell c: cell_nodes[c * nodes_per_cell + a].
  std::vector<unsigned int> cell_nodes;
  /// Geometry table of each cell.
  std::vector<unsigned int> cell_geometry;
  /// Per geometry g: dN_a/dX_j at point q, stored [g][a][j][q] (q fastest).
  std::vector<double> gradients;
  /// The same gradients stored [g][q][j][a] (a fastest), for the kernels vectorised
  /// across the 8 nodes of a hexahedron of degree 1: the fully integrated one's force
  /// scatter, where the geometries are shared (at least two cells per table, so that the
  /// second copy stays in cache; empty otherwise, and the scatter reduces across
  /// points), and every one-point cell's gradient and forces
  /// (set_node_major_gradients()).
  std::vector<double> gradients_by_node;
  /// Per geometry g: JxW at point q, stored [g][q].
  std::vector<double> jxw;
  /// Laminate-frame stiffness, Voigt 11 22 33 23 13 12, engineering shear.
  std::array<double, 36> C;
  /// A body of several materials (the continuum of FE/DE regions): the stiffness of
  /// each material layer and each cell's layer; empty: every cell has C.
  std::vector<std::array<double, 36>> layer_C;
  std::vector<unsigned int> cell_layer;
  /// One-point hexahedra (n_qp = 1, `Mesh / Integration = reduced`): the hourglass
  /// control of each geometry; empty: the full quadrature, no hourglass modes.
  std::vector<HourglassCell> hourglass;
  /// The entries of K_hg that are non-zero in some geometry of the block (row 12 r + c
  /// packed as r, c), and per geometry their values in that order: a parallelepiped
  /// cell of a ply rotated about z has 34 of the 144 (set_hourglass_pattern()).
  std::vector<unsigned char> hourglass_row, hourglass_col;
  std::vector<double> hourglass_values;

  /// Finds the non-zero pattern of the hourglass stiffnesses and packs their values.
  void
  set_hourglass_pattern();
  /// Fills gradients_by_node for 8-node cells: one-point cells always, fully integrated
  /// ones where the block has at least two cells per geometry (call once the gradients
  /// are complete).
  void
  set_node_major_gradients();
  /// Hoffman plasticity of this ply; null: elastic (and no cost for plasticity).
  const HoffmanModel *hoffman = nullptr;

  /// The stiffness of cell @p c.
  const double *
  stiffness(const unsigned int c) const
  {
    return cell_layer.empty() ? C.data() : layer_C[cell_layer[c]].data();
  }
};

/**
 * Adds the internal forces of cells [begin, end) to @p force (3 entries per global
 * node) for the displacement @p u; returns their strain energy and, with plasticity
 * (@p plastic not null, block.hoffman set), advances the plastic state to @p u (call
 * once per step).
 */
KernelTotals
add_internal_forces(const ElementBlock &block,
                    PlasticState *plastic,
                    unsigned int begin,
                    unsigned int end,
                    const double *u,
                    double *force);

/// Seconds per pass over the cells of an elastic degree-1 hexahedron block, by phase
/// (for bench/): the gather of u and the displacement gradient; the strain, stress and
/// P; the scatter of the forces (the whole kernel minus the first two); the whole.
struct ElementPhaseTimes
{
  double gradient = 0, stress = 0, scatter = 0, whole = 0;
};

/// Times the phases of add_internal_forces() over @p repeats passes (zeros for other
/// kinds of cells and for plastic blocks); adds the forces, repeats times, to @p force.
ElementPhaseTimes
time_element_phases(const ElementBlock &block, const double *u, double *force, unsigned int repeats);

/** * Green-Lagrange strain and 2nd Piola-Kirchhoff stress at point @p q of @p cell
 * (with @p plastic: S = C (E - E_p) of the stored plastic strain),
 * tensor components 11 22 33 23 13 12, laminate frame.
 */
void
point_strain_stress(const ElementBlock &block,
                    const PlasticState *plastic,
                    unsigned int cell,
                    unsigned int q,
                    const double *u,
                    std::array<double, 6> &strain,
                    std::array<double, 6> &stress);

/**
 * Volume averages over one cell of the Green-Lagrange strain and the 2nd
 * Piola-Kirchhoff stress, tensor components 11 22 33 23 13 12, laminate frame.
 */
void
cell_average_strain_stress(const ElementBlock &block,
                           const PlasticState *plastic,
                           unsigned int cell,
                           const double *u,
                           std::array<double, 6> &strain,
                           std::array<double, 6> &stress);
} // namespace plydem
