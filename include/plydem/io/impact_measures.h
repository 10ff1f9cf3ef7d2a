#pragma once
/**
 * @file
 * What an impact laboratory measures, from the state of a run: the projected
 * delamination area (what an ultrasonic C-scan shows: the plan area under a debonded
 * point of any ply interface) and the indentation under the impactor.
 */

#include <vector>

namespace plydem
{
class Model;
struct State;

/**
 * The projected delamination area kept up as a run goes: a raster of the plan whose
 * bins are set as points debond (a point never heals), so a history row pays for the
 * newly debonded points only. Started again when the model is rebuilt.
 */
class DelaminationMap
{
public:
  /// The area now, m^2 (see projected_delamination_area()).
  double
  area(const Model &model, const State &state);

private:
  void
  reset(const Model &model, const State &state);

  const Model *model = nullptr;
  unsigned long rebuilds = 0;
  double bin = 0;
  long long nx = 0, ny = 0;
  std::vector<bool> bins;
  unsigned long long covered = 0;
  /// Per interface of the model, per point: its square is in the raster.
  std::vector<std::vector<bool>> marked;
};

/**
 * The area of the plan covered by the debonded points of all ply interfaces (crack
 * faces inside plies do not count), m^2. Each debonded point covers the square of its
 * weight's area about its reference position (on an edge of the plan the half-cell
 * beside it, in a corner the quarter-cell); the union is counted on a raster of an
 * eighth of the smallest side of any point of those interfaces (no coarser than 1/4000
 * of the plan's mean side), doc/theory.md §8e.
 */
double
projected_delamination_area(const Model &model, const State &state);

/// The thickness lost under the impactor's axis: u_z of the laminate's bottom minus
/// u_z of its top there (positive: pressed in), m; 0 without an impactor.
double
indentation(const Model &model, const State &state);
} // namespace plydem
