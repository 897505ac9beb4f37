#pragma once
// Exact Pareto fronts over the catalogue: the epsilon-constraint method over the
// branch-and-bound (bnb::solve), on one built problem re-solved with other limits.
//
//   auto problem = bnb::Problem::build(formulation, catalogue);
//   pareto::DesignFront front = pareto::design_front(*problem, {ParetoObjective::kMass,
//                                                    ParetoObjective::kFlightTime}, {});
//
// How (Mavrotas 2009, Mavrotas & Florios 2013, adapted to a branch-and-bound):
//  - One objective is optimised (the first, or payload when it is listed: the extra payload is a
//    variable of max-payload only), each other is held by its constraint at an epsilon, the
//    tighter of the epsilon and the formulation's own limit, so the formulation's constraints
//    hold at every point.
//  - No weakly dominated point: AUGMECON's slack term rewards a point whose epsilon constraints
//    are slack; we test the slack directly. After each solve, each constrained objective is
//    tightened just past the point's own value (by 1e-7 of the objective's range) and solved again
//    with a cutoff at the point's optimum (+1e-12 relative: a tie, not a step along a curve): a design that is as good
//    in the optimised objective and better in a constrained one replaces the point. The cutoff makes a test that finds
//    nothing cost a few nodes.
//  - AUGMECON2's bypass: a point optimal at epsilon e is optimal at every e' between its own
//    values and e (the feasible set shrinks and keeps it), so no epsilon in that range is solved.
//  - Adaptive epsilons: the largest gap in objective space (the box two neighbouring points leave
//    open, as a share of the front's hypervolume) is bisected until it is below the hypervolume
//    tolerance or the front has `max_points` points. A gap whose bisection returns its own end is
//    tested for closure just past the other end (exact for fronts of stepped capacities).
//  - Warm starts: each solve gets its neighbours' catalogue choices as incumbents (re-solved under
//    the new limits) and, as cutoff, the objective of the neighbour it must improve on; a solve
//    that finds nothing better proves that neighbour optimal there.
//  - Two objectives with a continuous capacity: the front is the lower envelope of one curve per
//    catalogue combination (its capacity sweeps the curve). Where the winner changes, the switch
//    point is found by bisection on the two combinations' exact leaf solves to
//    `switch_tolerance` x the range, then checked by a full solve on each side (a third
//    combination found there is inserted and the switch found again). Segments are the winning
//    combination, its capacity range and its end points. With a capacity step (and no payload
//    objective) the front is a finite set of points, searched until every gap is closed:
//    segments are runs of one combination and switches lie between points, exact. A payload
//    objective keeps the stretches curves even with a capacity step (the extra payload is
//    continuous at each capacity), with jumps where the capacity steps.
//  - Three objectives, points only (no segments). Stepped capacities (a finite front): search
//    regions of the two epsilons (Kirlik & Sayin 2014), each solved at its upper corner and cut by
//    the box its optimum dominates, until every region is closed: exact. Continuous capacities:
//    rectangles of the two epsilons split in four where the box between their corners' optima is
//    largest, with the bypass as cache, until that box is below the hypervolume tolerance: a
//    sample of the surface, not exact (on the random instances of the tests, 100 points hold 96 to
//    99 % of the hypervolume of an enumeration on a 160-capacity grid).
// Models: under the thesis's closed form (bnb::relaxed_solve) each leaf curve is exact; under the
// data/motor propulsion or the lipo battery, leaf values are certified leaf solves
// (bnb/leaf_solve.hpp, the branch-and-bound's own, to its relative gap), so switch points are
// exact to their tolerance only where the two curves differ by more than that gap. Payload
// fronts are the slow case there (two-variable certified leaves: ~30 s on the shipped catalogue).
// What is exact and what is not: each point is an optimum of its scalarised problem to the
// branch-and-bound's gap (bnb/solver.hpp: a true gap of the model); segments are exact curves;
// switch points are exact to the stated tolerance. Between points, a combination that beats the
// labelled one only inside a gap smaller than the hypervolume tolerance can be missed.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"
#include "../core/expected.hpp"
#include "objectives.hpp"

namespace heliodrone::pareto {

struct ObjectiveRange {
  ParetoObjective objective;
  std::optional<double> lo, hi;  // native units
};

struct FrontProgress {
  int points = 0;
  long solves = 0;
  double gap_share = 0;  // largest open gap over the hypervolume
  double seconds = 0;
};

struct FrontOptions {
  // Continuous stretches: sampled points (plus two beside each switch point). A finite front
  // (stepped capacities, no payload objective) is always searched to the end; when it has more
  // points than this, this many are listed and the rest are counted (DesignFront::listing).
  int max_points = 60;
  double hv_tolerance =
      1e-3;  // continuous fronts: stop when the largest open gap is below this share of the hypervolume
  double switch_tolerance = 1e-6;  // switch points to this share of the epsilon objective's range
  std::string nlp = "none";        // node NLP of the branch-and-bound (none: exact bracketing)
  double time_limit_s = 600;
  double active_tolerance = 1e-3;  // constraint activity in the design records
  // Bounds on objectives: the bound in the direction its constraint holds (an upper mass, a lower
  // flight time) is a constraint of every solve; the other end only bounds the sweep.
  std::vector<ObjectiveRange> ranges;
  std::optional<std::vector<double>> reference;        // hypervolume reference point, native units, user's order
  std::function<bool(const FrontProgress&)> progress;  // false stops the sweep (the front found so far stays)
  std::string validate() const;
};

struct FrontPoint {
  std::vector<double> values;  // native units, in the order the objectives were given
  bnb::DesignRecord design;    // under the limits of the solve that found it
  bnb::SolveStatus status = bnb::SolveStatus::kOptimal;
  double gap = 0;
  // `heliodrone design F --set K=V ...` with these reproduces the point.
  std::vector<std::pair<std::string, std::string>> reproduce;
};

struct Segment {
  std::string combination;  // Problem::describe of the winning catalogue choice
  bnb::Leaf leaf;
  double capacity_from_mAh = 0, capacity_to_mAh = 0;
  std::vector<double> from, to;            // native, user's order; from before to along the first objective
  int points = 0;                          // front points on it
  bool continuous = true;                  // a curve (false: a run of stepped-capacity points)
  std::vector<std::vector<double>> curve;  // designs along it (native, user's order), for plots
};

struct SwitchPoint {
  ParetoObjective objective;          // the epsilon objective it is located in
  double value = 0;                   // where the winner changes (native)
  double tolerance = 0;               // native; 0 when exact (stepped capacities, gap closed)
  bool resolved = true;               // false: the gap around it was left open (point limit)
  std::string from, to;               // combinations, along the first objective
  std::vector<double> before, after;  // the two designs at the switch (native, user's order)
  bool jump = false;                  // the front is not continuous there
};

struct FrontEnd {
  ParetoObjective objective;
  double value = 0;  // native
  std::string reason;
};

// A two-objective front with curves (continuous stretches) dominates more than its points: the
// value counts each curve by its samples (every one a design), and `upper` bounds what the curves
// hold between them (each is monotone, so it lies inside the box two neighbouring samples span).
// The exact measure of the front is in [value, upper]; without curves, value = upper = points.
struct Hypervolume {
  double value = 0;               // native units' product: the points and the curves' samples
  std::vector<double> reference;  // native, user's order
  std::string by;                 // the algorithm
  double ours = 0;                // our exact code on the same set, for the record (equal to value)
  double points = 0;              // the points alone (what a point set of another method compares with)
  double upper = 0;               // the curves' bound: value <= the front's measure <= upper
  bool counts_curves = false;     // curves were counted (a 2-D front with continuous stretches)
};

enum class FrontStatus { kFront, kInfeasible, kFailed };
const char* to_string(FrontStatus s);

struct FrontStats {
  long solves = 0, nodes = 0, leaf_solves = 0, node_solves = 0, leaf_curve_solves = 0;
  double seconds = 0;
  bool converged = false;        // every gap below the tolerance or closed (not stopped by a limit)
  bool complete = false;         // a finite front searched to the end: every non-dominated point found
  double largest_gap_share = 0;  // the largest open gap over the hypervolume at the end
  std::string stopped_by;        // "", "points", "time", "progress"
  long evaluations() const { return leaf_solves + node_solves + leaf_curve_solves; }
};

// A finite front with more points than FrontOptions::max_points lists that many (the extremes,
// the points beside each change of combination, then the points farthest from those listed).
struct FrontListing {
  int found = 0;   // non-dominated points found (all of them when the front is complete)
  int listed = 0;  // in DesignFront::points
  // Per objective (user's order, native units): the largest difference between neighbours
  // along that objective among the listed points (what the listing leaves unseen).
  std::vector<double> largest_gap;
};

// A front stopped before its search ended (time limit, progress callback, a solve's limit):
// the points are optimal, but points may be missing between them.
struct FrontPartial {
  bool partial = false;
  std::string stopped_by;  // "time limit", "stopped by the caller", "solver limit"
  std::string missing;     // what is left unsearched, in words
};

struct DesignFront {
  FrontStatus status = FrontStatus::kFailed;
  std::string message;
  std::vector<ParetoObjective> objectives;             // user's order
  ParetoObjective optimised = ParetoObjective::kMass;  // the scalarised one
  std::vector<FrontPoint> points;                      // sorted along objectives[0]
  std::vector<Segment> segments;                       // sorted along objectives[0]
  std::vector<SwitchPoint> switches;
  std::vector<FrontEnd> ends;
  Hypervolume hypervolume;
  int knee = -1;           // index into points, -1 none
  int combinations = 0;    // distinct catalogue choices on the front
  bool continuous = true;  // capacity continuous (no step)
  bool finite = false;     // a finite set of points (stepped capacities, no payload objective)
  FrontListing listing;
  FrontPartial partial;
  std::vector<std::string> notes;
  std::vector<std::string> infeasible_constraints;  // when infeasible
  FrontStats stats;
};

// The front of `objectives` (2 or 3 design objectives) on `problem`, whose parameters are the
// formulation's (they are restored before returning). An Error (kInvalidInput) for bad
// objectives, ranges or options; never throws.
Expected<DesignFront> design_front(bnb::Problem& problem, const std::vector<ParetoObjective>& objectives,
                                   const FrontOptions& options);

// The design objectives' values of a design (native units, in `objectives` order), from the model.
std::vector<double> objective_values(const bnb::Problem& problem, const bnb::DesignPoint& point,
                                     const std::vector<ParetoObjective>& objectives);

}  // namespace heliodrone::pareto
