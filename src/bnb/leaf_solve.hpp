#pragma once
// The certified solve of one leaf's continuous problem under the data, motor and lipo models
// (model/flight_model.hpp), where it is no longer the thesis's closed form: power from a
// measured table is only C1 and not convex in thrust, so flight time need not be unimodal in
// capacity and the feasible capacities need not be one interval.
//
// How the global optimum is certified (a 1-D branch-and-bound over capacity):
//  1. Local phase: the leaf NLP (bnb/leaf_nlp.hpp, exact first derivatives) through the NLP
//     layer from the middle of the range; its point is re-checked exactly (every constraint of
//     the table at flight_point) and, when feasible, is the first incumbent.
//  2. Interval bound: on capacities [C_a, C_b] the optimistic state (optimistic_point: mass and
//     currents at C_a, C-rating and time factor at C_b, cost at C_a) is at least as good as any
//     point of the interval, by the models' monotonicity; its objective bounds the interval, and
//     when it breaks a constraint no point of the interval is feasible.
//  3. Best-first over intervals: the best bound is split at its middle, the middle is evaluated
//     exactly (an incumbent when feasible), until no interval's bound beats the incumbent by more
//     than max(relative_tolerance |objective|, absolute_tolerance). The bound of an interval
//     converges to the objective as it shrinks, so this ends.
//     The interval bound is first order (its gap is about (t / C) x width even at a smooth
//     interior optimum), so certifying a relative gap eps at a flat interior optimum takes about
//     15 / sqrt(eps) intervals (measured on synthetic leaves: 1 500 at 1e-4, 4 600 at 1e-5,
//     15 000 at 1e-6): 1e-4 is the default (0.004 min of a 40 min flight, 0.2 g of a 2 kg payload).
// Max-payload has two variables: at fixed capacity every constraint but the payload floor
// tightens as the payload grows, so the largest payload of an interval is found by bisection on
// the optimistic state (payload floor taken at the top of the payload range), and the interval
// search runs over capacity as above. A capacity step makes capacity discrete: intervals are
// ranges of step multiples, single ones evaluated exactly. Screening (fixed capacities) needs
// no search.
// Deterministic: the same leaf and options give the same answer, so the branch-and-bound and
// enumeration (which both call this) agree exactly on every leaf they share. Feasible sets
// narrower than about 1e-13 of the capacity range are treated as empty (`certified` false if one
// could have held a better design).

#include <limits>

#include "../model/flight_model.hpp"
#include "../nlp/nlp.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone::bnb {

struct LeafSolveOptions {
  double relative_tolerance = 1e-4;   // certified gap, relative to |objective| (see the file comment)
  double absolute_tolerance = 1e-12;  // ... or absolute, objective units
  int max_intervals = 20000;          // interval bounds per leaf before giving up the certificate
  nlp::NlpSolver* local = nullptr;    // the local phase's backend; null: the interval search alone
  nlp::NlpOptions nlp_options = default_leaf_nlp_options();

  static nlp::NlpOptions default_leaf_nlp_options();
};

struct LeafSolveStats {
  long intervals = 0;    // interval bounds computed
  long evaluations = 0;  // states evaluated (points and bounds)
  long nlp_solves = 0;   // local phase
  long nlp_optimal = 0;
  bool certified = true;  // false: stopped by max_intervals or the capacity resolution
  double unresolved_bound = std::numeric_limits<double>::quiet_NaN();  // objective units, when not certified
  void add(const LeafSolveStats& o);
};

// The leaf's optimum (capacity, extra payload, objective in its units), or infeasible.
RelaxedSolution certified_leaf_solve(const FlightLeaf& leaf, const SolveSetup& setup, const LeafSolveOptions& options,
                                     LeafSolveStats* stats = nullptr);

// Whether a state meets every enabled constraint of `limits` that applies (the exact check the
// solve uses for incumbents; cell_voltage is the catalogue choice's and is not checked here).
bool meets_all(const FlightPoint<double>& point, const ConstraintLimits& limits);

}  // namespace heliodrone::bnb
