// NLopt 2.7 backend (SLSQP by default). NLopt sees g_lower <= g <= g_upper as c(x) <= 0 and
// h(x) = 0; every result is re-checked by us, because 2.7.1's SLSQP can report success at an
// infeasible point and COBYLA returns its last rather than its best point.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "nlp/nlp.hpp"
#include "nlp/nlp_detail.hpp"

namespace heliodrone::nlp {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// One row of NLopt's constraint vector: sign * (g_i - bound) <= 0, or g_i - bound = 0.
struct ConstraintRow {
  int index;
  double sign;
  double bound;
};

// Evaluation state shared by NLopt's callbacks for one solve. g and its Jacobian are cached by
// x, since NLopt asks for the objective and each constraint group separately at the same point.
class Evaluator {
 public:
  Evaluator(const NlpProblem& problem, nlopt::opt& optimizer, double feasibility_tolerance)
      : problem_(problem),
        optimizer_(optimizer),
        tolerance_(feasibility_tolerance),
        n_(problem.num_variables()),
        m_(problem.num_constraints()),
        x_lower_(n_),
        x_upper_(n_),
        g_lower_(m_),
        g_upper_(m_),
        g_(m_),
        jacobian_(static_cast<std::size_t>(m_) * n_) {
    problem_.bounds(x_lower_, x_upper_, g_lower_, g_upper_);
  }

  std::vector<ConstraintRow> inequality_rows, equality_rows;

  const std::vector<double>& x_lower() const { return x_lower_; }
  const std::vector<double>& x_upper() const { return x_upper_; }
  const std::vector<double>& g_lower() const { return g_lower_; }
  const std::vector<double>& g_upper() const { return g_upper_; }

  bool evaluation_failed() const { return failed_; }
  bool saw_feasible_point() const { return !best_x_.empty(); }
  const std::vector<double>& best_feasible_x() const { return best_x_; }
  double best_feasible_objective() const { return best_f_; }

  double objective(const double* x, double* gradient) {
    if (failed_) return kInf;
    try {
      const std::span<const double> xs(x, static_cast<std::size_t>(n_));
      double f = 0;
      if (!problem_.objective(xs, f) || !std::isfinite(f)) return fail();
      if (gradient != nullptr) {
        std::span<double> grad(gradient, static_cast<std::size_t>(n_));
        if (!problem_.objective_gradient(xs, grad) || !all_finite(grad)) return fail();
      }
      // Keep the best feasible point seen: COBYLA may return a worse, later one.
      if (m_ == 0 || ensure_constraints(x, false)) {
        if (violation_at(x) <= tolerance_ && f < best_f_) {
          best_f_ = f;
          best_x_.assign(x, x + n_);
        }
      }
      return f;
    } catch (...) {
      return fail();
    }
  }

  // NLopt mfunc for a group of rows; gradient (rows x n) is null for derivative-free algorithms.
  void rows(const std::vector<ConstraintRow>& group, double* result, const double* x, double* gradient) {
    const auto rows_count = group.size();
    auto poison = [&] {
      for (std::size_t r = 0; r < rows_count; ++r) result[r] = kInf;
    };
    if (failed_) return poison();
    try {
      if (!ensure_constraints(x, gradient != nullptr)) {
        fail();
        return poison();
      }
      for (std::size_t r = 0; r < rows_count; ++r) {
        const ConstraintRow& row = group[r];
        result[r] = row.sign * (g_[row.index] - row.bound);
        if (gradient != nullptr) {
          for (int j = 0; j < n_; ++j) {
            gradient[r * n_ + j] = row.sign * jacobian_[static_cast<std::size_t>(row.index) * n_ + j];
          }
        }
      }
    } catch (...) {
      fail();
      poison();
    }
  }

 private:
  static bool all_finite(std::span<const double> values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  }

  // An evaluation error: NLopt has no "step back" protocol, so stop the run (kFailed).
  double fail() {
    failed_ = true;
    optimizer_.force_stop();
    return kInf;
  }

  bool same_x(const double* x) const {
    return !cached_x_.empty() && std::memcmp(cached_x_.data(), x, sizeof(double) * n_) == 0;
  }

  bool ensure_constraints(const double* x, bool need_jacobian) {
    if (!same_x(x)) {
      cached_x_.clear();
      has_jacobian_ = false;
      const std::span<const double> xs(x, static_cast<std::size_t>(n_));
      if (!problem_.constraints(xs, g_) || !all_finite(g_)) return false;
      cached_x_.assign(x, x + n_);
    }
    if (need_jacobian && !has_jacobian_) {
      const std::span<const double> xs(x, static_cast<std::size_t>(n_));
      if (!problem_.constraint_jacobian(xs, jacobian_) || !all_finite(jacobian_)) return false;
      has_jacobian_ = true;
    }
    return true;
  }

  // Violation at x using the cached g (call ensure_constraints first).
  double violation_at(const double* x) const {
    double worst = 0;
    for (int j = 0; j < n_; ++j) {
      if (detail::is_finite_bound(x_lower_[j])) worst = std::max(worst, x_lower_[j] - x[j]);
      if (detail::is_finite_bound(x_upper_[j])) worst = std::max(worst, x[j] - x_upper_[j]);
    }
    for (int i = 0; i < m_; ++i) {
      if (detail::is_finite_bound(g_lower_[i])) worst = std::max(worst, g_lower_[i] - g_[i]);
      if (detail::is_finite_bound(g_upper_[i])) worst = std::max(worst, g_[i] - g_upper_[i]);
    }
    return worst;
  }

  const NlpProblem& problem_;
  nlopt::opt& optimizer_;
  double tolerance_;
  int n_, m_;
  std::vector<double> x_lower_, x_upper_, g_lower_, g_upper_, g_, jacobian_;
  std::vector<double> cached_x_;
  bool has_jacobian_ = false;
  bool failed_ = false;
  std::vector<double> best_x_;
  double best_f_ = kInf;
};

double objective_trampoline(unsigned, const double* x, double* gradient, void* data) {
  return static_cast<Evaluator*>(data)->objective(x, gradient);
}

void inequality_trampoline(unsigned, double* result, unsigned, const double* x, double* gradient, void* data) {
  auto* evaluator = static_cast<Evaluator*>(data);
  evaluator->rows(evaluator->inequality_rows, result, x, gradient);
}

void equality_trampoline(unsigned, double* result, unsigned, const double* x, double* gradient, void* data) {
  auto* evaluator = static_cast<Evaluator*>(data);
  evaluator->rows(evaluator->equality_rows, result, x, gradient);
}

struct AlgorithmInfo {
  nlopt::algorithm algorithm;
  bool supports_equalities;
};

bool lookup_algorithm(const std::string& name, AlgorithmInfo& info) {
  if (name == "slsqp")
    info = {nlopt::LD_SLSQP, true};
  else if (name == "mma")
    info = {nlopt::LD_MMA, false};
  else if (name == "ccsaq")
    info = {nlopt::LD_CCSAQ, false};
  else if (name == "cobyla")
    info = {nlopt::LN_COBYLA, true};
  else
    return false;
  return true;
}

double nlopt_bound(double bound, double infinite) { return detail::is_finite_bound(bound) ? bound : infinite; }

class NloptSolver final : public NlpSolver {
 public:
  NloptSolver(std::string algorithm_name, AlgorithmInfo info) : name_(std::move(algorithm_name)), info_(info) {}

  NlpResult solve(const NlpProblem& problem, std::span<const double> x0, const NlpOptions& options) override {
    NlpResult result;
    const int n = problem.num_variables();
    const int m = problem.num_constraints();
    result.message = detail::start_point_error(problem, x0);
    if (!result.message.empty()) return result;
    bool saw_feasible = false;
    bool evaluation_failed = false;
    std::vector<double> best_x;
    double best_f = kInf;
    nlopt::result code = nlopt::FAILURE;
    std::string thrown;
    try {
      nlopt::opt optimizer(info_.algorithm, static_cast<unsigned>(n));
      Evaluator evaluator(problem, optimizer, options.feasibility_tolerance);
      std::vector<double> lower(n), upper(n);
      for (int j = 0; j < n; ++j) {
        lower[j] = nlopt_bound(evaluator.x_lower()[j], -HUGE_VAL);
        upper[j] = nlopt_bound(evaluator.x_upper()[j], HUGE_VAL);
      }
      optimizer.set_lower_bounds(lower);
      optimizer.set_upper_bounds(upper);
      add_constraint_rows(evaluator, m, options.feasibility_tolerance);
      optimizer.set_min_objective(objective_trampoline, &evaluator);
      if (!evaluator.inequality_rows.empty()) {
        optimizer.add_inequality_mconstraint(
            inequality_trampoline, &evaluator,
            std::vector<double>(evaluator.inequality_rows.size(), 0.5 * options.feasibility_tolerance));
      }
      if (!evaluator.equality_rows.empty()) {
        optimizer.add_equality_mconstraint(
            equality_trampoline, &evaluator,
            std::vector<double>(evaluator.equality_rows.size(), 0.5 * options.feasibility_tolerance));
      }
      optimizer.set_ftol_rel(options.tolerance);
      optimizer.set_xtol_rel(options.tolerance);
      // NLopt counts evaluations, not iterations: the cap is max_iterations evaluations.
      optimizer.set_maxeval(std::max(1, options.max_iterations));
      optimizer.set_maxtime(std::max(1e-6, options.max_cpu_seconds));  // wall time in NLopt

      result.x.assign(x0.begin(), x0.end());
      detail::clip_into_bounds(result.x, evaluator.x_lower(), evaluator.x_upper());
      double f = kNan;
      try {
        code = optimizer.optimize(result.x, f);
      } catch (const nlopt::roundoff_limited&) {
        code = nlopt::ROUNDOFF_LIMITED;  // often "converged to floating-point limits": verify below
      } catch (const nlopt::forced_stop&) {
        code = nlopt::FORCED_STOP;
      } catch (const std::exception& error) {
        code = optimizer.last_optimize_result();
        thrown = error.what();
      }
      result.iterations = optimizer.get_numevals();
      saw_feasible = evaluator.saw_feasible_point();
      evaluation_failed = evaluator.evaluation_failed();
      best_x = evaluator.best_feasible_x();
      best_f = evaluator.best_feasible_objective();
    } catch (const std::exception& error) {
      result.outcome = NlpOutcome::kFailed;
      result.message = std::string("NLopt setup failed: ") + error.what();
      return result;
    }

    finish(problem, options, code, evaluation_failed, saw_feasible, best_x, best_f, thrown, result);
    return result;
  }

  std::string name() const override { return "nlopt-" + name_; }
  bool thread_safe() const override { return true; }

 private:
  void add_constraint_rows(Evaluator& evaluator, int m, double tolerance) const {
    for (int i = 0; i < m; ++i) {
      const double lo = evaluator.g_lower()[i];
      const double hi = evaluator.g_upper()[i];
      const bool has_lo = detail::is_finite_bound(lo);
      const bool has_hi = detail::is_finite_bound(hi);
      if (has_lo && has_hi && std::abs(hi - lo) <= 0.1 * tolerance && info_.supports_equalities) {
        evaluator.equality_rows.push_back({i, 1.0, 0.5 * (lo + hi)});
        continue;
      }
      // Two-sided rows become two inequalities (and equalities do for MMA/CCSAQ, which take none).
      if (has_lo) evaluator.inequality_rows.push_back({i, -1.0, lo});
      if (has_hi) evaluator.inequality_rows.push_back({i, 1.0, hi});
    }
  }

  static void finish(const NlpProblem& problem, const NlpOptions& options, nlopt::result code, bool evaluation_failed,
                     bool saw_feasible, const std::vector<double>& best_x, double best_f, const std::string& thrown,
                     NlpResult& result) {
    const double tol = options.feasibility_tolerance;
    result.message = nlopt_result_to_string(static_cast<nlopt_result>(code));
    if (!thrown.empty()) result.message += ": " + thrown;
    evaluate(problem, result);
    const bool converged = code == nlopt::SUCCESS || code == nlopt::FTOL_REACHED || code == nlopt::XTOL_REACHED ||
                           code == nlopt::STOPVAL_REACHED || code == nlopt::ROUNDOFF_LIMITED;
    // The verdict is on the end point. Then the best feasible point seen replaces the end point
    // when that is infeasible (the outcome stays non-optimal: the point is only a feasible one) or
    // feasible but worse (COBYLA returns its last point, not its best).
    result.outcome = detail::classify_nlopt_result(static_cast<int>(code), evaluation_failed, saw_feasible,
                                                   result.max_violation, tol);
    if (saw_feasible && !evaluation_failed) {
      const bool end_feasible = result.max_violation <= tol && std::isfinite(result.objective);
      if (!end_feasible || best_f < result.objective) {
        result.x = best_x;
        evaluate(problem, result);
      }
    }
    if (result.outcome == NlpOutcome::kOptimal) {
      // NLopt has no multipliers: estimate them on the active set (for sensitivity reports).
      const Multipliers mu = least_squares_multipliers(problem, result.x, 100 * tol);
      if (mu.ok) {
        result.constraint_multipliers = mu.constraints;
        result.lower_bound_multipliers = mu.lower_bounds;
        result.upper_bound_multipliers = mu.upper_bounds;
      }
    }
    if (evaluation_failed) {
      result.message += "; evaluation failed (callback returned false)";
    } else if (converged && result.outcome != NlpOutcome::kOptimal) {
      result.message += "; re-check: max violation " + detail::format_number(result.max_violation) +
                        (result.outcome == NlpOutcome::kInfeasible ? ", no feasible point visited"
                                                                   : " exceeds feasibility tolerance");
    }
  }

  // Fills objective, constraints and max_violation at result.x.
  static void evaluate(const NlpProblem& problem, NlpResult& result) {
    const int m = problem.num_constraints();
    result.constraints.assign(m, kNan);
    result.objective = kNan;
    try {
      double f = 0;
      if (problem.objective(result.x, f)) result.objective = f;
      if (m > 0 && !problem.constraints(result.x, result.constraints)) result.constraints.assign(m, kNan);
    } catch (...) {
      result.objective = kNan;
    }
    result.max_violation = max_violation(problem, result.x);
  }

  std::string name_;
  AlgorithmInfo info_;
};

}  // namespace

namespace detail {

NlpOutcome classify_nlopt_result(int code, bool evaluation_failed, bool saw_feasible, double violation,
                                 double feasibility_tolerance) {
  const bool converged = code == NLOPT_SUCCESS || code == NLOPT_FTOL_REACHED || code == NLOPT_XTOL_REACHED ||
                         code == NLOPT_STOPVAL_REACHED || code == NLOPT_ROUNDOFF_LIMITED;
  const bool feasible = violation <= feasibility_tolerance;  // false for NaN
  if (evaluation_failed) return NlpOutcome::kFailed;
  if (code == NLOPT_MAXEVAL_REACHED || code == NLOPT_MAXTIME_REACHED) return NlpOutcome::kLimit;
  if (converged && feasible) return NlpOutcome::kOptimal;
  // Converged to a clearly violating point without ever visiting a feasible one: the local
  // conclusion is infeasibility (NLopt 2.7.1's SLSQP may still have said "success"). A marginal
  // violation (COBYLA on an equality) is a numerical failure, not evidence of infeasibility.
  if (converged && !saw_feasible && violation > kClearViolationFactor * feasibility_tolerance) {
    return NlpOutcome::kInfeasible;
  }
  return NlpOutcome::kFailed;
}

}  // namespace detail

std::unique_ptr<NlpSolver> make_nlopt_solver(const std::string& algorithm) {
  AlgorithmInfo info{};
  if (!lookup_algorithm(algorithm, info)) return nullptr;
  return std::make_unique<NloptSolver>(algorithm, info);
}

}  // namespace heliodrone::nlp
