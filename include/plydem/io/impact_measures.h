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
  /// Per interface of the model, per point: its region is in the raster.
  std::vector<std::vector<bool>> marked;
  /// Per interface, per point (CSR): the quadrilaterals it stands for, 4 corners of
  /// (x, y) each: its share of each slave face at whose corner it sits.
  std::vector<std::vector<std::size_t>> piece_offsets;
  std::vector<std::vector<double>> pieces;

  void
  mark_polygon(const double *xy, unsigned int n);
};

/**
 * The area of the plan covered by the debonded points of all ply interfaces (crack
 * faces inside plies do not count), m^2. A point at a corner of slave faces covers its
 * share of each (the quadrilateral of the corner, the two edge midpoints and the face's
 * centroid: the faces' exact partition among their corners); another point (Gauss
 * points, mid-side nodes) the square of its weight about it. The union is counted on a
 * raster of an eighth of the smallest point's half side (no coarser than 1/4000 of the
 * plan's mean side), doc/theory.md §8e.
 */
double
projected_delamination_area(const Model &model, const State &state);

/// The thickness lost under the impactor's axis: u_z of the laminate's bottom minus
/// u_z of its top there (positive: pressed in), m; 0 without an impactor.
double
indentation(const Model &model, const State &state);
} // namespace plydem
