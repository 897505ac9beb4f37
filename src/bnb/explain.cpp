#include "bnb/explain.hpp"

#include <cmath>

#include <fmt/format.h>

namespace heliodrone::bnb {
namespace {

// Options for the re-solves: one design, exact bounds, no warm start or cutoff of the caller's.
SolverOptions resolve_options(const SolverOptions& options) {
  SolverOptions o = options;
  o.solver = SolverKind::kBranchAndBound;
  o.nlp = "none";
  o.nlp_factory = nullptr;
  o.top = 1;
  o.cutoff.reset();
  o.incumbents.clear();
  o.progress = nullptr;
  o.verify_leaves_with_nlp = false;
  return o;
}

bool is_requirement(const Problem& pb, Constraint c) {
  return c == Constraint::kMinFlightTime && objective_def(pb.parameters().objective).needs_flight_time;
}

Problem with_limits(const Problem& pb, const ConstraintLimits& limits) {
  Problem copy = pb;
  DesignParameters p = pb.parameters();
  p.limits = limits;
  if (auto s = copy.set_parameters(p); !s) throw HeliodroneError(s.error());
  return copy;
}

bool better(DesignObjective o, double a, double b) {
  const double tol = 1e-9 * std::max(1.0, std::abs(b));
  return is_maximised(o) ? a > b + tol : a < b - tol;
}

}  // namespace

std::vector<ExcludedDesign> excluded_better_designs(const Problem& problem, const Summary& solved,
                                                    const SolverOptions& options, int count) {
  std::vector<ExcludedDesign> out;
  if (!solved.best || count <= 0) return out;
  const auto objective = problem.parameters().objective;
  const ConstraintLimits& limits = problem.parameters().limits;
  ConstraintLimits relaxed = limits;
  std::vector<Constraint> deciding;
  for (const auto& d : constraint_table()) {
    if (limits.on(d.id) && !is_requirement(problem, d.id)) {
      deciding.push_back(d.id);
      relaxed.disable(d.id);
    }
  }
  if (deciding.empty()) return out;
  const Problem loose = with_limits(problem, relaxed);
  SolverOptions o = resolve_options(options);
  o.top = count;
  o.cutoff = solved.objective;
  const Summary s = solve(loose, o);
  for (const auto& alt : s.alternatives) {
    ExcludedDesign e;
    e.objective = alt.objective;
    e.design = describe_design(problem, alt.design.point, options.active_tolerance);
    for (Constraint c : deciding) {
      ConstraintLimits one = relaxed;
      one.setting(c) = limits.setting(c);
      const RelaxedSolution r = problem.solve_leaf(alt.design.point.leaf, one);
      if (!r.feasible || !better(objective, r.objective, solved.objective))
        e.excluded_by.push_back(constraint_def(c).key);
    }
    if (e.excluded_by.empty()) {
      e.jointly = true;
      for (const auto& row : e.design.check.constraints) {
        if (row.violation > 1e-9) e.excluded_by.push_back(row.name);
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<ConstraintRelaxation> infeasibility_relaxations(const Problem& problem, const SolverOptions& options,
                                                            double relative_tolerance) {
  std::vector<ConstraintRelaxation> out;
  const ConstraintLimits& limits = problem.parameters().limits;
  const SolverOptions o = resolve_options(options);
  for (const auto& d : constraint_table()) {
    if (!limits.on(d.id)) continue;
    ConstraintRelaxation r;
    r.constraint = d.key;
    r.unit = d.unit;
    r.has_limit = d.has_limit;
    r.limit = limits.limit(d.id);
    ConstraintLimits off = limits;
    off.disable(d.id);
    const Summary s = solve(with_limits(problem, off), o);
    if (!s.best) {
      out.push_back(std::move(r));
      continue;
    }
    r.alone_makes_feasible = true;
    // The value of this constraint at the design found without it: a limit it meets.
    const DesignRecord free_design = describe_design(problem, *s.best, options.active_tolerance);
    std::optional<double> reached;
    for (const auto& row : free_design.check.constraints) {
      if (row.name == d.key) reached = row.value;
    }
    if (!d.has_limit || !reached || !std::isfinite(*reached)) {
      r.only_off = d.has_limit;
      r.design = describe_design(with_limits(problem, off), *s.best, options.active_tolerance);
      out.push_back(std::move(r));
      continue;
    }
    // Bisect between the problem's limit (infeasible) and the reached value (feasible), inside
    // the limits the constraint allows.
    const bool at_least = d.sense == Sense::kAtLeast;
    double feasible = *reached;
    if (!d.limit_range.contains(feasible)) feasible = at_least ? d.limit_range.lo : d.limit_range.hi;
    auto solve_at = [&](double limit) {
      ConstraintLimits l = limits;
      l.setting(d.id).limit = limit;
      if (!d.limit_range.contains(limit)) return std::optional<DesignRecord>{};
      const Problem p = with_limits(problem, l);
      const Summary at = solve(p, o);
      if (!at.best) return std::optional<DesignRecord>{};
      return std::optional<DesignRecord>(describe_design(p, *at.best, options.active_tolerance));
    };
    auto best_design = solve_at(feasible);
    if (!best_design) {
      r.only_off = true;
      r.design = describe_design(with_limits(problem, off), *s.best, options.active_tolerance);
      out.push_back(std::move(r));
      continue;
    }
    double infeasible = r.limit;
    for (int i = 0;
         i < 60 && std::abs(feasible - infeasible) > relative_tolerance * std::max(std::abs(feasible), 1e-12); ++i) {
      const double mid = 0.5 * (feasible + infeasible);
      if (auto rec = solve_at(mid)) {
        feasible = mid;
        best_design = std::move(rec);
      } else {
        infeasible = mid;
      }
    }
    r.smallest_limit = feasible;
    r.design = std::move(best_design);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace heliodrone::bnb
