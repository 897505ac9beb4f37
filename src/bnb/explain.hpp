#pragma once
// Answers that explain themselves: which constraints decided the winner, and what would make an
// infeasible problem feasible. Both re-solve copies of a built problem with other limits
// (Problem::set_parameters), with the exact bracketing bounds (no node NLP needed: the result is
// the same, and it is faster).

#include <optional>
#include <string>
#include <vector>

#include "problem.hpp"
#include "solver.hpp"

namespace heliodrone::bnb {

// A design with a better objective than the winner's that the constraints excluded.
struct ExcludedDesign {
  DesignRecord design;  // at its best capacity with the deciding constraints off; its constraint rows
                        // are evaluated against the problem's limits, so the broken ones show
  double objective = 0;
  // The constraints that exclude it alone: with only that one switched back on (and the
  // requirement), this design no longer beats the winner.
  std::vector<std::string> excluded_by;
  bool jointly = false;  // no single one does: `excluded_by` lists those it breaks together
};

// The up to `count` best designs better than `solved`'s winner when every enabled constraint but
// the objective's requirement (the required flight time of min-mass, min-cost, max-payload) is
// switched off, each with the constraints that excluded it. Empty when none is better (no
// constraint decided the winner) or when `solved` has no design.
std::vector<ExcludedDesign> excluded_better_designs(const Problem& problem, const Summary& solved,
                                                    const SolverOptions& options, int count);

// For an infeasible problem: what relaxing each enabled constraint alone does.
struct ConstraintRelaxation {
  std::string constraint;
  std::string unit;
  double limit = 0;       // the problem's
  bool has_limit = true;  // false: a switch (cell_voltage)
  bool alone_makes_feasible = false;
  // The least relaxed limit at which a design exists (found by bisection to `relative_tolerance`);
  // absent for a switch, or when no limit in the constraint's allowed range suffices (then only
  // switching it off does: `only_off`).
  std::optional<double> smallest_limit;
  bool only_off = false;
  std::optional<DesignRecord> design;  // the optimum at smallest_limit (or with the constraint off)
};

std::vector<ConstraintRelaxation> infeasibility_relaxations(const Problem& problem, const SolverOptions& options,
                                                            double relative_tolerance = 1e-4);

}  // namespace heliodrone::bnb
