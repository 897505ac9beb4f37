#pragma once
// The exact solve of the continuous problem left once the catalogue choice is fixed (a leaf) or
// every property sits at its optimistic end (a node's relaxation): battery capacity, and for
// max-payload the extra payload, under the constraint table (model/constraints.hpp).
//
// Why it is exact: with the battery current I = kc m^1.5 and the mass m affine in capacity,
// every constraint reduces to "m <= constant", "m <= gamma C^(2/3)" (a convex set in C),
// "C <= constant" or "payload >= constant" (reduce_constraint), so the feasible capacities are one
// interval found by bracketing; flight time is unimodal in C (its maximum at C = 2 a / b), mass
// and cost rise with C, and the max-payload margin is concave in C. The optimum is therefore a
// closed form or a bracketed root, and a local optimum of the node NLP is the global one.

#include <vector>

#include "../model/constraints.hpp"
#include "../model/design_model.hpp"
#include "../model/objectives.hpp"
#include "../physics/constants.hpp"

namespace heliodrone::bnb {

// What the continuous problem optimises, and over which capacities.
struct SolveSetup {
  DesignObjective objective = DesignObjective::kMaxFlightTime;
  ConstraintLimits limits;
  double capacity_min_mAh = 0, capacity_max_mAh = kUnlimited;
  double capacity_step_mAh = 0;                               // 0: continuous
  double extra_payload_min_kg = 0, extra_payload_max_kg = 0;  // max-payload only
  std::vector<double> screening_capacities_mAh;
};

struct RelaxedSolution {
  bool feasible = false;
  double objective = 0;  // in the objective's own units (min, kg, USD)
  double capacity_mAh = 0;
  double extra_payload_kg = 0;
  bool bound_only = false;  // objective is a bound below the caller's threshold, not the optimum
};

// The capacities a solve may take (a node's packs narrow the setup's range).
struct CapacityRange {
  double min_mAh = 0, max_mAh = kUnlimited;
};

// Exact solve at fixed properties. Deterministic; no allocation beyond the result.
// With `prune_below_score` (a score: the objective for max-objectives, minus it for min ones),
// a min-mass or min-cost solve may return early with bound_only set and an objective that bounds
// the solve's optimum but scores below the threshold (a node the caller prunes anyway).
RelaxedSolution relaxed_solve(const DesignProperties<double>& p, const SolveSetup& setup, const PhysicsConstants& c,
                              CapacityRange capacity, double prune_below_score = -kUnlimited);
inline RelaxedSolution relaxed_solve(const DesignProperties<double>& p, const SolveSetup& setup,
                                     const PhysicsConstants& c) {
  return relaxed_solve(p, setup, c, {setup.capacity_min_mAh, setup.capacity_max_mAh});
}

// The state of a design at a solution (capacity and extra payload).
inline DesignState<double> state_at(const DesignProperties<double>& p, const SolveSetup& setup,
                                    const PhysicsConstants& c, double capacity_mAh, double extra_payload_kg) {
  return design_state<double>(p, capacity_mAh, extra_payload_kg, c, setup.limits.thrust_factor_2to1());
}

}  // namespace heliodrone::bnb
