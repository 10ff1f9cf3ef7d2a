#pragma once
/**
 * @file
 * What an impact laboratory measures, from the state of a run: the projected
 * delamination area (what an ultrasonic C-scan shows: the plan area under a debonded
 * point of any ply interface) and the indentation under the impactor.
 */

namespace plydem
{
class Model;
struct State;

/**
 * The area of the plan covered by the debonded points of all ply interfaces (crack
 * faces inside plies do not count), m^2. Each debonded point covers the square of its
 * weight's area about its reference position (on an edge of the plan the half-cell
 * beside it, in a corner the quarter-cell); the union is counted on a raster of an
 * eighth of the smallest side (doc/theory.md §8e).
 */
double
projected_delamination_area(const Model &model, const State &state);

/// The thickness lost under the impactor's axis: u_z of the laminate's bottom minus
/// u_z of its top there (positive: pressed in), m; 0 without an impactor.
double
indentation(const Model &model, const State &state);
} // namespace plydem
