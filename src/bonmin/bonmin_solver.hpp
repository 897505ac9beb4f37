#pragma once
// The peer baseline: the design problem handed to Bonmin 1.8.9 (coinor-libbonmin-dev) as a
// TMINLP, solved by its NLP branch-and-bound (B-BB by default) on the same Ipopt 3.11.
//
// Model (one-hot): a binary per item of each catalogue domain (pairs, ESCs, battery families,
// rotor counts, device counts) with sum = 1 per domain (optionally also declared SOS1, weights
// = item order); battery capacity continuous in Ah (an integer count of steps when the
// formulation sets capacity_step_mAh; absent for the screening score, whose capacities are
// fixed); extra payload continuous for max-payload. Each hover-model property is an expression
// in the binaries that equals the chosen items' property at every 0/1 point: linear ones
// sum(y_i p_i), and products where two domains meet (rotors x pair/ESC mass and price, rotors x
// diameter for the frame, pair x cell count for max thrust). Cell-count compatibility is linear:
// y_pair <= sum of the families whose cell count the pair accepts (likewise ESCs); family
// capacity ranges are linear rows on the capacity. The hover model (bnb/hover_model.hpp) and
// the design card's constraint rows are evaluated on those expressions, with exact first
// derivatives by dual numbers and a limited-memory Hessian. Unlimited ratings (motor/ESC
// current, thrust) enter as large finite values so the row set is the same for every item.
//
// Bonmin is a local method on this nonconvex model: its "optimal" is a local optimum of the
// one-hot relaxation tree; it can miss the best leaf and can fail to find a feasible one. The
// returned design is re-evaluated with our model at Bonmin's leaf and capacity, and re-checked
// with bnb::check_design.

#include <string>
#include <vector>

#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"

// For callers that compile the Bonmin path conditionally (src/cli/design_command.cpp).
#define HELIODRONE_HAVE_BONMIN_SOLVER 1

namespace heliodrone::bonmin {

struct BonminOptions {
  std::string algorithm = "B-BB";  // Bonmin's bonmin.algorithm: B-BB, B-OA, B-QG, B-Hyb, B-Ecp, B-iFP
  double time_limit_s = 600;       // Bonmin's own limit: checked between NLPs (Bonmin#51)
  long node_limit = 1'000'000;
  double nlp_max_cpu_s = 5;  // per node NLP, so one long solve cannot overrun the limit
  int nlp_max_iterations = 500;
  bool sos1 = false;  // declare each domain SOS1 too (Cbc branches the set)
  // Bonmin's bonmin.variable_selection. B-BB's implicit choice, nlp-strong-branching, trips
  // Cbc's OsiSimpleInteger::createBranch assertion on some of our models (2 of 30 small
  // synthetic instances); strong-branching (Bonmin's documented default) did not on the same 30.
  std::string variable_selection = "strong-branching";
  // When the child aborts, the solve is repeated with these in turn (strong-branching crashes
  // in Cbc's CbcNode::chooseDynamicBranch on formulations/thesis-40min.toml). Only with isolate.
  std::vector<std::string> fallback_variable_selections = {"reliability-branching", "most-fractional"};
  int num_resolve_at_node = 0;  // Bonmin's random re-solves of node NLPs (nonconvex aid)
  bool verbose = false;         // Bonmin, Cbc and Ipopt logs on stdout
  // Run Bonmin in a forked child process: Bonmin/Cbc abort() on failed internal assertions
  // (coin-or/Bonmin#40), which then ends only the child (reported as kLimit, "Bonmin aborted").
  bool isolate = true;
  // More options in bonmin.opt syntax ("bonmin.variable_selection most-fractional\n"), applied
  // last. No options file is ever read.
  std::string extra_options;
};

// Never throws for solver trouble: Bonmin exceptions and aborts become kLimit with the reason in
// `message`. status: kOptimal when Bonmin reports FeasibleOptimal (a local optimum on this
// model), kInfeasible for ProvenInfeasible (may be wrong: a locally infeasible root NLP), kLimit
// otherwise (best design kept when one was found). `nodes` is Bonmin's node count, `best_bound`
// its bestBound() in objective units (not a valid bound on a nonconvex model); Bonmin does not
// report its NLP count, so the NLP counters stay 0. `worst_violation` is check_design's.
bnb::Summary solve_with_bonmin(const bnb::Problem& problem, const BonminOptions& options = {});

// BonminOptions from the branch-and-bound's options: time_limit_s and max_nodes carry over;
// the node NLP caps stay Bonmin's own (BonminOptions defaults), the NLP backend is always Ipopt.
BonminOptions bonmin_options_from(const bnb::SolverOptions& options);

}  // namespace heliodrone::bonmin

namespace heliodrone::bnb {
// The same solve with the branch-and-bound's options (found by argument-dependent lookup from
// code that calls solve_with_bonmin(problem, bnb_options)).
Summary solve_with_bonmin(const Problem& problem, const SolverOptions& options);
}  // namespace heliodrone::bnb
