#pragma once
// Bounds for a branch-and-bound node over several propulsion models (the combinations a node
// still holds), using only what every model guarantees: battery-side power rises with thrust.
//
// Power-law lower bound: on [T_lo, T_hi] every model's power satisfies P(T) >= k T^1.5 with
//   k = min over pieces [a, b] of P(a) / b^1.5
// (P(T) >= P(a) and T^1.5 <= b^1.5 on the piece). That holds for any increasing P, however it
// is computed (table, motor model, hybrid), and tends to the exact min of P / T^1.5 as the pieces
// shrink (geometric pieces: the gap is about 1.5 (b/a - 1)). The node's k is the minimum over
// its models, so a momentum-form relaxation P = k T^1.5 (the closed form the thesis's relaxation
// already solves, with k in place of 1 / (M sqrt(2 rho A)) / share) bounds every leaf below it.

#include <vector>

#include "../core/expected.hpp"
#include "../physics/propulsion.hpp"

namespace heliodrone {

struct PowerLawBound {
  double k = 0;  // W / N^1.5: P(T) >= k T^1.5 on the range
  double thrust_lo_n = 0, thrust_hi_n = 0;
  int pieces = 0;
};

// Rigorous k for one model on [thrust_lo_n, thrust_hi_n] (0 < lo < hi) with `pieces` geometric
// pieces. Fails when the model cannot give power somewhere in the range (e.g. beyond its
// full-throttle thrust: the caller bounds the range by the node's maximum thrust first).
Expected<PowerLawBound> power_law_lower_bound(const PropulsionModel& model, const AirAndSupply& where,
                                              double thrust_lo_n, double thrust_hi_n, int pieces = 64);

// The same k, refined where it matters: geometric pieces are halved (in log thrust) wherever a
// piece's lower bound P(a) / b^1.5 is below (1 - relative_gap) x the smallest P(t) / t^1.5 seen,
// until none is or `max_evaluations` is reached. Still rigorous for any increasing P; within
// `relative_gap` of the true min of P / T^1.5 on the range when it stops by the gap (`pieces`
// then says how many pieces it ended with). Uses power_curve_at (no full-throttle refusal), so
// ranges may extend beyond what the motor can make.
Expected<PowerLawBound> refined_power_law_lower_bound(const PropulsionModel& model, const AirAndSupply& where,
                                                      double thrust_lo_n, double thrust_hi_n,
                                                      double relative_gap = 0.002, int max_evaluations = 4000);

// The node's bound: the smallest k of its models on the same range.
Expected<PowerLawBound> node_power_law_lower_bound(const std::vector<const PropulsionModel*>& models,
                                                   const AirAndSupply& where, double thrust_lo_n, double thrust_hi_n,
                                                   int pieces = 64);

}  // namespace heliodrone
