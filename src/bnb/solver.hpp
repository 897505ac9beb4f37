#pragma once
// Branch-and-bound over catalogue subsets, and exhaustive enumeration (the ground truth).
//
//   auto problem = bnb::Problem::build(formulation, catalogue);   // Expected<Problem>
//   bnb::SolverOptions options;                                   // plain struct, defaults inline
//   if (auto why = options.validate(); !why.empty()) ...          // "" when valid
//   bnb::Summary s = bnb::solve(*problem, options);               // by value, never throws for
//   std::cout << s.brief_report();                                // search trouble
//
// A node holds a subset of each catalogue domain (pairs, ESCs, battery families, rotor counts,
// device counts). Its bound is the relaxed problem at the optimistic end of every property
// (bnb/box.hpp), solved by the NLP layer (Ipopt or NLopt) and cross-checked by the exact
// bracketing solve; propagation first removes items whose own probe is infeasible or cannot
// beat the incumbent. Branching splits one domain at the median of its most influential
// property; small nodes are enumerated; the first incumbent comes from a dive and from rounding
// each domain to its best-probing item.
//
// What the gap means. The hover model is nonconvex in the catalogue choices, but monotone in
// each property (physics/hover_model.hpp), so the optimistic corner's value bounds every leaf of a
// node; the remaining continuous problem at that corner is a 1-D unimodal or convex 2-D problem,
// so its local optimum is global, and the exact bracketing solve confirms it. The reported bound
// and gap are therefore true bounds of THIS model (momentum-theory hover with the catalogue's
// full-throttle thrust), up to the solver tolerances; they say nothing about model error. A
// node whose NLP fails twice keeps its parent's bound (still valid) and is counted.

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../nlp/nlp.hpp"
#include "problem.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone::bnb {

enum class SolverKind { kBranchAndBound, kEnumerate };
const char* to_string(SolverKind k);

// What a run found. kOptimal: the design is optimal within the gap tolerance (for enumerate:
// exactly, over the model); kInfeasible: no leaf satisfies the constraints (proved by the safe
// bounds); kLimit: a node, time or user limit stopped the search (best design may be absent).
// kCutoff: no design is better than SolverOptions::cutoff (the problem may be feasible).
enum class SolveStatus { kOptimal, kInfeasible, kLimit, kCutoff };
const char* to_string(SolveStatus s);

struct Progress {
  long nodes = 0;
  long open_nodes = 0;
  double incumbent = 0;  // objective units; NaN when none
  double bound = 0;
  double seconds = 0;
};

// Per-node NLP caps: small problems, so few iterations and a short CPU cap.
nlp::NlpOptions default_node_nlp_options();

// A design: the choice of each domain plus the continuous variables.
struct DesignPoint {
  Leaf leaf;
  double capacity_mAh = 0;
  double extra_payload_kg = 0;  // max-payload only
  double objective = 0;         // objective units
};

struct SolverOptions {
  SolverKind solver = SolverKind::kBranchAndBound;
  // NLP backend for node relaxations: "ipopt", "nlopt" (SLSQP), "nlopt-<alg>", or "none" (the
  // exact bracketing solve only).
  std::string nlp = "ipopt";
  // When set, makes the node NLP solver in place of `nlp` (tests inject failing solvers).
  std::function<std::unique_ptr<nlp::NlpSolver>()> nlp_factory;
  long max_nodes = 10'000'000;  // nodes processed (bnb)
  double time_limit_s = 3600;   // wall clock, checked after every NLP and leaf batch
  double relative_gap = 1e-9;   // stop when (bound - best) / max(|best|, 1e-12) <= this
  double absolute_gap = 1e-12;  // ... or bound - best <= this (objective units)
  long enumerate_below = 48;    // nodes with at most this many leaves are enumerated
  // Summary::ties_known: nodes pruned within 1e-9 of the incumbent with at most this many leaves
  // are enumerated (the node where the optimum is found often has its bound); 0: ties_known stays
  // false whenever such a node is pruned.
  long tie_enumerate_below = 0;
  int propagation_rounds = 4;  // probing passes per node
  // The N best distinct designs (by catalogue choice, one capacity each), best first; ties broken
  // by catalogue order. With top > 1 nothing that could tie the N-th is pruned, so the list is
  // exactly enumeration's; with top = 1 the gap tolerances apply.
  int top = 1;
  // Only designs strictly better than this objective value (objective units) are sought; when
  // none exists the status is kCutoff. For sequences of nearby solves (Pareto, ranging).
  std::optional<double> cutoff;
  // Designs to evaluate first (warm start): each leaf is re-solved under the problem's current
  // parameters, so a design of a neighbouring solve is a valid incumbent or is ignored.
  std::vector<DesignPoint> incumbents;
  // Relative tolerance within which a constraint of a returned design is reported active.
  double active_tolerance = 1e-3;
  // false: Summary::design and alternatives are left empty (best is set); for callers that
  // describe only the designs they keep (a Pareto front re-solves the same point many times).
  bool describe_designs = true;
  // Re-solve each improving leaf with the NLP backend too and count disagreements (tests).
  bool verify_leaves_with_nlp = false;
  // Leaves under the data, motor and lipo models (no closed form) are solved by the certified
  // leaf solve (bnb/leaf_solve.hpp), the same in bnb and enumeration: its local phase's NLP
  // backend ("nlopt", "nlopt-<alg>", "ipopt" or "none": the interval search alone) and its
  // certified relative gap (leaf_solve.hpp: its cost grows as 1 / sqrt(gap)). Ignored under the
  // thesis models.
  std::string leaf_nlp = kDefaultLeafNlp;
  double leaf_relative_gap = 1e-4;
  nlp::NlpOptions nlp_options = default_node_nlp_options();
  // Called about every progress_interval_s; return false to stop and keep the best design.
  std::function<bool(const Progress&)> progress;
  double progress_interval_s = 0.5;

  // "" when valid, else what is wrong ("relative_gap = -1: must be >= 0").
  std::string validate() const;
};

struct NlpCounts {
  long optimal = 0, infeasible = 0, limit = 0, failed = 0;
  long total() const { return optimal + infeasible + limit + failed; }
};

// One constraint re-checked at a design, in its unit (model/constraints.hpp).
struct ConstraintCheck {
  std::string name;
  Sense sense = Sense::kAtLeast;
  std::string unit;
  double value = 0;
  double limit = 0;
  double slack = 0;      // value - limit for ">=", limit - value for "<=": negative when broken
  double violation = 0;  // -slack / |limit|: > 0 when broken
  bool active = false;   // |slack| <= active_tolerance x |limit|
  bool lower_limit() const { return sense == Sense::kAtLeast; }
};

struct DesignCheck {
  bool ok = false;      // evaluate_hover ran
  std::string message;  // when !ok
  double flight_time_min = 0, auw_kg = 0, battery_mass_kg = 0, hover_power_w = 0, hover_current_a = 0;
  double motor_current_a = 0, thrust_to_weight = 0, battery_current_margin = 0, rpm = 0, torque_nm = 0;
  double cost_usd = 0, payload_kg = 0;
  double max_thrust_n = 0;  // all rotors at full throttle; inf when unknown
  // Under the lipo battery: loaded voltage and current at the end of the flight (where the
  // currents and full-throttle thrust are checked), and the state of charge there.
  double end_voltage_v = 0, end_current_a = 0, end_soc = 0;
  // With min_range_km on: the best-range airspeed (within the formulation's cruise range), the
  // headwind it flies into and the range there (the design's own pack at that speed's power).
  bool cruise = false;
  double cruise_speed_m_s = 0, cruise_headwind_m_s = 0, range_km = 0;
  bool cruise_at_min = false, cruise_at_max = false;  // the best speed is a bound of the cruise range
  std::string models;                                 // "propulsion data, battery lipo"
  std::vector<ConstraintCheck> constraints;           // the enabled, applicable ones, in table order
  double worst_violation = 0;                         // max over constraints (<= 0 when all hold)
};

// Independent re-check of a design under the problem's models, every constraint evaluated by the
// table: the thesis models with physics/sizing.hpp's evaluate_hover (not the optimiser's reduced
// model); the data, motor and lipo models with the pair's propulsion model (power_at, full
// throttle at the end-of-flight voltage) and a discharge of the design's own pack (not the
// per-Ah scaling the optimiser uses), the mass built up again from the items.
// `active_tolerance` is relative.
DesignCheck check_design(const Problem& problem, const DesignPoint& design, double active_tolerance = 1e-3);

// A design that reads without its Problem: catalogue ids, figures, constraints, the parts whose
// price is an estimate, and whether the capacity lies beyond the packs its battery line was
// fitted to. `point` stays valid for re-use with the same built problem (warm starts).
struct DesignRecord {
  DesignPoint point;
  std::string label;                                        // Problem::describe
  std::string motor, propeller, combination, esc, battery;  // combination "" under rule pairing
  int cells = 0, rotors = 0, devices = 0;
  double diameter_in = 0, pitch_in = 0;
  double capacity_mAh = 0, extra_payload_g = 0, objective = 0;
  bool capacity_extrapolated = false;
  std::string extrapolation_note;
  std::vector<std::string> price_notes;  // estimated parts
  DesignCheck check;                     // performance and constraints
};

DesignRecord describe_design(const Problem& problem, const DesignPoint& design, double active_tolerance = 1e-3);

// One of the N best designs, with what it loses against the best (objective units, >= 0).
struct Alternative {
  DesignRecord design;
  double objective = 0;
  double loses_by = 0;
};

struct Summary {
  SolveStatus status = SolveStatus::kLimit;
  std::string message = "solve() did not run";
  SolverKind solver = SolverKind::kBranchAndBound;
  std::string nlp_backend;
  std::optional<DesignPoint> best;
  std::optional<DesignRecord> design;     // best, self-contained (solve() fills it)
  std::vector<Alternative> alternatives;  // the `top` best, best first (the first is `design`)
  double objective = 0;                   // of best; NaN when none
  double best_bound = 0;                  // objective units; for min-objectives a lower bound
  double gap = 0;                         // relative; 0 when proved optimal, inf when no design
  // The leaves that could tie with the optimum: when ties_known, tied_leaves lists every other
  // leaf whose value comes within 1e-9 (relative) of it; the rest are worse by more (every box
  // pruned within that band was solved leaf by leaf; see SolverOptions::tie_enumerate_below).
  // Top 1 and a finished search only. The Pareto fronts use it to spare their tie-break solve.
  bool ties_known = false;
  std::vector<Leaf> tied_leaves;
  double combinations = 0;  // leaves of the problem
  long nodes = 0;           // nodes processed (bnb) / leaves visited (enumerate)
  long leaf_solves = 0;     // leaves solved exactly (bracketing, or the certified leaf solve)
  // The certified leaf solves (data, motor, lipo models): their local-phase NLPs, interval
  // bounds, and leaves whose certificate fell short (interval cap or capacity resolution).
  long leaf_nlps = 0, leaf_nlps_optimal = 0, leaf_intervals = 0, uncertified_leaves = 0;
  std::string models;          // "propulsion thesis, battery thesis" (what the leaves flew)
  long node_solves = 0;        // exact solves at node boxes (probes and bounds): with leaf_solves, the
                               // model evaluations a peer method's budget is compared against
  NlpCounts relaxation_nlps;   // node NLPs through the backend, by outcome
  long nlp_retries = 0;        // second starts after a failed node NLP
  long failed_nodes = 0;       // nodes whose NLP failed twice (kept with the parent's bound)
  long nlp_disagreements = 0;  // NLP optimum off the exact relaxed optimum by > 1e-6 relative
  long items_removed = 0;      // by propagation
  long pruned_nodes = 0;
  long infeasible_nodes = 0;
  double worst_violation = 0;                       // best design re-checked by check_design
  std::vector<std::string> infeasible_constraints;  // when infeasible: what no item could meet at the root
  std::vector<std::string> notes;                   // from the problem builder
  double seconds_total = 0, seconds_propagation = 0, seconds_nlp = 0, seconds_leaves = 0;

  long nlp_solves() const { return leaf_solves + relaxation_nlps.total(); }
  std::string brief_report() const;
  std::string full_report() const;
};

// Never throws for search trouble; an unknown NLP backend or invalid options give kLimit with
// the reason in `message` (validate first to report it as bad input).
Summary solve(const Problem& problem, const SolverOptions& options);

}  // namespace heliodrone::bnb
