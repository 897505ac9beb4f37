#pragma once
// The joint optimum: stations S, device count k, cycles per day c, water per device w, drones n
// and the drone's components chosen together, beyond the thesis's one-pass loop.
//
// How it searches, honestly: the flight-path model is a black box (a discrete-event
// simulation) whose outputs for the sizing are integers (k, c, n, S) and the water, which for a
// given k and c is fixed from below by the tank rule (a day's water over c plus the margin,
// within one fill and the largest tank). So the search enumerates S (1..max_stations), k
// (1..devices_max, those keeping the buffer), c (from the fewest the longest flight allows for
// the fewest drones without a battery limit, to max_cycles_per_day or joint_cycles_span above
// it) and w (the tank rule's minimum, then the water steps up to joint_water_span_l above it,
// never past the largest tank: a bigger tank means fewer water trips, sometimes a shorter design
// flight time). The drones are not enumerated: for min-fleet-cost and max-flight-time each point
// takes the fewest that meet the period (CoupledEvaluator::evaluate_fleet, a search with the
// sectors rebuilt for each n); for min-field-time, max_drones. Bounds prune whole branches:
//   - min-fleet-cost: the fewest drones without a battery limit x (cheapest drone the sizer has
//     + k x device price) + the stations' price >= incumbent (charging only adds time, so a
//     charged fleet is no smaller; the sectors' balance is a search, so this is a bound of the
//     model as run, not a proof);
//   - min-field-time: the same point's run without charging is a lower bound of its field time;
//   - max-flight-time: the longest flight with that water is an upper bound.
// For each point the drone comes from the sizer (src/bnb) with flight time >= the point's
// design flight time. Every point is evaluated by CoupledEvaluator, the same definition as the
// loop's; the loop's fixed point is evaluated first as the incumbent, so the joint optimum is
// never worse than the loop's design on the joint objective. Over the enumerated grid it is
// exact but for the drones (the fewest found) and the bounds above; w between grid points is
// not searched (the flight-path outputs are step functions of w).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coupled_loop.hpp"

namespace heliodrone {

struct JointProgress {
  long evaluated = 0, pruned = 0;
  int drones = 0, devices = 0, stations = 1;
  double best = 0;  // objective units, NaN when none yet
  double seconds = 0;
};

struct JointResult {
  JointObjective objective = JointObjective::kMinFleetCost;
  DesignObjective drone_objective = DesignObjective::kMinCost;  // what the sizer optimised per point
  std::optional<PointEvaluation> best;
  double value = 0;       // objective units (USD, s, min)
  double loop_value = 0;  // the loop's design on the same objective (NaN without a loop)
  long evaluated = 0, pruned = 0, infeasible = 0;
  long path_runs = 0, drone_solves = 0;
  double seconds = 0;
  std::vector<std::string> notes;
};

// The objective in its units at a point (fleet cost USD, field time s, flight time min).
double joint_value(JointObjective o, const PointEvaluation& p);
// True when a is strictly better than b on o.
bool joint_better(JointObjective o, double a, double b);
// The sizer objective that serves a joint objective.
DesignObjective drone_objective_for(JointObjective o, DesignObjective loop_objective);

// Sees every point the joint search evaluates (feasible or not), in the order evaluated. With
// evaluate_all the search prunes nothing by its own objective, so a Pareto front over other
// objectives (pareto/coupled_front.hpp) gets every point of the grid, not only the ones that
// could beat the incumbent on one objective.
struct JointObserver {
  std::function<void(const PointEvaluation&)> on_point;
  bool evaluate_all = false;
};

// `loop` may be null (no seed). `progress` is called after each evaluated point; may be empty.
// `observer` may be null.
JointResult run_joint_search(CoupledEvaluator& ev, const LoopResult* loop,
                             const std::function<void(const JointProgress&)>& progress = {},
                             const JointObserver* observer = nullptr);

}  // namespace heliodrone
