#pragma once
// Front arithmetic in the minimisation form (every objective minimised): dominance, the
// non-dominated filter, hypervolume and the knee. Pure functions on small vectors.
//
// Hypervolume: the measure of the region the points dominate and the reference point bounds.
// Our exact code (2-D: one sweep; 3-D: slices along the third objective, each a 2-D sweep) is
// cross-checked in the tests against pagmo2's (hv2d, hv3d), which pagmo_hypervolume calls.

#include <string>
#include <vector>

namespace heliodrone::pareto {

using Vec = std::vector<double>;

// a weakly dominates b: a <= b + tol in every objective (tol scaled per objective).
bool weakly_dominates(const Vec& a, const Vec& b, const Vec& tol);
// a dominates b: weakly, and better by more than tol in one objective.
bool dominates(const Vec& a, const Vec& b, const Vec& tol);

// Indices of the points no other point dominates, and of which no earlier point is a duplicate
// (within tol in every objective), in their input order.
std::vector<std::size_t> nondominated(const std::vector<Vec>& points, const Vec& tol);

// Exact hypervolume for 2 or 3 objectives (throws std::invalid_argument otherwise). Points that do
// not dominate the reference add nothing.
double hypervolume(const std::vector<Vec>& points, const Vec& reference);
// The same by pagmo2 (pagmo::hypervolume, its exact hv2d/hv3d); the points that do not strictly
// dominate the reference are left out first, as they add nothing. Names the algorithm in `by`.
double pagmo_hypervolume(const std::vector<Vec>& points, const Vec& reference, std::string* by = nullptr);

// The default reference point: the worst value of each objective over the points, moved out by
// 10 % of the objective's range (or 1 % of its size, or 1, when the range is 0).
Vec default_reference(const std::vector<Vec>& points);

// The knee (Branke et al. 2004; Deb & Gupta 2011), every objective scaled to [0, 1] over the
// points: the point farthest beyond the hyperplane through the extreme points (each the best in
// one objective) on the ideal's side; when extremes coincide, the hyperplane through the distinct
// ones whose normal is nearest the ideal's direction; when no point lies beyond it (a concave
// front), the point nearest the normalised ideal. -1 only with fewer than three points.
int knee_index(const std::vector<Vec>& points);

}  // namespace heliodrone::pareto
