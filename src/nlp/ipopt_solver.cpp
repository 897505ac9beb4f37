// Ipopt 3.11 backend: a TNLP adapter over NlpProblem with dense derivatives as triplets.

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include <malloc.h>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "nlp/nlp.hpp"
#include "nlp/nlp_detail.hpp"

namespace heliodrone::nlp {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// What the adapter hands back after Ipopt's finalize_solution.
struct FinalPoint {
  bool received = false;
  std::vector<double> x, z_lower, z_upper, g, lambda;
  double objective = 0;
};

// Ipopt's view of an NlpProblem. Every callback catches everything: an exception crossing into
// Ipopt's Fortran-backed code would be undefined behaviour; a false return makes Ipopt cut its
// step back (or stop with an evaluation error at the start point).
class TnlpAdapter : public Ipopt::TNLP {
 public:
  TnlpAdapter(const NlpProblem& problem, std::span<const double> x0, const NlpOptions& options, FinalPoint& final_point)
      : problem_(problem),
        options_(options),
        final_(final_point),
        n_(problem.num_variables()),
        m_(problem.num_constraints()),
        x0_(x0.begin(), x0.end()),
        x_lower_(n_),
        x_upper_(n_),
        g_lower_(m_),
        g_upper_(m_) {
    problem_.bounds(x_lower_, x_upper_, g_lower_, g_upper_);
    detail::clip_into_bounds(x0_, x_lower_, x_upper_);
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;
    nnz_h_lag = n_ * (n_ + 1) / 2;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    // kInfinity (1e20) equals Ipopt's default nlp_lower/upper_bound_inf, so bounds pass through.
    std::copy_n(x_lower_.data(), n, x_l);
    std::copy_n(x_upper_.data(), n, x_u);
    std::copy_n(g_lower_.data(), m, g_l);
    std::copy_n(g_upper_.data(), m, g_u);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) std::copy_n(x0_.data(), n, x);
    // Only asked for with warm_start_init_point yes; a vector of the wrong size counts as zeros.
    auto fill = [](const std::vector<double>& source, Index size, Number* target) {
      if (static_cast<Index>(source.size()) == size)
        std::copy_n(source.data(), size, target);
      else
        std::fill_n(target, size, 0.0);
    };
    if (init_z) {
      fill(options_.warm_lower_bound_multipliers, n, z_L);
      fill(options_.warm_upper_bound_multipliers, n, z_U);
    }
    if (init_lambda) fill(options_.warm_constraint_multipliers, m, lambda);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    try {
      return problem_.objective({x, static_cast<std::size_t>(n)}, obj_value) && std::isfinite(obj_value);
    } catch (...) {
      return false;
    }
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    try {
      std::span<double> gradient(grad_f, static_cast<std::size_t>(n));
      return problem_.objective_gradient({x, static_cast<std::size_t>(n)}, gradient) && all_finite(gradient);
    } catch (...) {
      return false;
    }
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    try {
      std::span<double> values(g, static_cast<std::size_t>(m));
      return problem_.constraints({x, static_cast<std::size_t>(n)}, values) && all_finite(values);
    } catch (...) {
      return false;
    }
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {  // structure: dense row-major
      for (Index k = 0; k < nele_jac; ++k) {
        iRow[k] = k / n;
        jCol[k] = k % n;
      }
      return true;
    }
    try {
      std::span<double> jacobian(values, static_cast<std::size_t>(n) * m);
      return problem_.constraint_jacobian({x, static_cast<std::size_t>(n)}, jacobian) && all_finite(jacobian);
    } catch (...) {
      return false;
    }
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {  // structure: dense lower triangle, row-major
      Index k = 0;
      for (Index i = 0; i < n; ++i) {
        for (Index j = 0; j <= i; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      }
      return true;
    }
    try {
      std::span<double> hessian(values, static_cast<std::size_t>(n) * (n + 1) / 2);
      return problem_.lagrangian_hessian({x, static_cast<std::size_t>(n)}, obj_factor,
                                         {lambda, static_cast<std::size_t>(m)}, hessian) &&
             all_finite(hessian);
    } catch (...) {
      return false;
    }
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number* g, const Number* lambda, Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_.received = true;
    final_.x.assign(x, x + n);
    final_.z_lower.assign(z_L, z_L + n);
    final_.z_upper.assign(z_U, z_U + n);
    final_.g.assign(g, g + m);
    final_.lambda.assign(lambda, lambda + m);
    final_.objective = obj_value;
  }

  const std::vector<double>& start() const { return x0_; }
  double largest_constraint_bound() const {
    double largest = 1;
    for (int i = 0; i < m_; ++i) {
      if (detail::is_finite_bound(g_lower_[i])) largest = std::max(largest, std::abs(g_lower_[i]));
      if (detail::is_finite_bound(g_upper_[i])) largest = std::max(largest, std::abs(g_upper_[i]));
    }
    return largest;
  }

 private:
  static bool all_finite(std::span<const double> values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  }

  const NlpProblem& problem_;
  const NlpOptions& options_;
  FinalPoint& final_;
  int n_, m_;
  std::vector<double> x0_, x_lower_, x_upper_, g_lower_, g_upper_;
};

NlpOutcome classify(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return NlpOutcome::kOptimal;  // still subject to our feasibility re-check
    case Ipopt::Infeasible_Problem_Detected:
      return NlpOutcome::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:
      return NlpOutcome::kLimit;
    default:
      // Restoration_Failed, Search_Direction_Becomes_Too_Small, Diverging_Iterates, evaluation
      // errors, invalid problem, internal errors: nothing the caller may rely on.
      return NlpOutcome::kFailed;
  }
}

const char* status_text(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt status";
}

bool has_warm_start(const NlpOptions& options) {
  return !options.warm_constraint_multipliers.empty() || !options.warm_lower_bound_multipliers.empty() ||
         !options.warm_upper_bound_multipliers.empty();
}

class IpoptSolver final : public NlpSolver {
 public:
  NlpResult solve(const NlpProblem& problem, std::span<const double> x0, const NlpOptions& options) override {
    std::lock_guard<std::mutex> lock(detail::ipopt_process_mutex());
    NlpResult result;
    const int n = problem.num_variables();
    const int m = problem.num_constraints();
    result.message = detail::start_point_error(problem, x0);
    if (!result.message.empty()) return result;
    try {
      if (!prepare_application(options.verbose)) {
        result.message = "Ipopt initialisation failed";
        return result;
      }
      const bool warm = has_warm_start(options);
      FinalPoint final_point;
      Ipopt::SmartPtr<TnlpAdapter> tnlp = new TnlpAdapter(problem, x0, options, final_point);
      set_options(options, warm, problem.has_hessian(), tnlp->largest_constraint_bound());

      const Ipopt::ApplicationReturnStatus status = app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
      result.outcome = classify(status);
      result.message = status_text(status);
      Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->Statistics();
      if (Ipopt::IsValid(stats)) result.iterations = stats->IterationCount();

      if (final_point.received) {
        result.x = std::move(final_point.x);
        result.objective = final_point.objective;
        result.constraints = std::move(final_point.g);
        result.constraint_multipliers = std::move(final_point.lambda);
        result.lower_bound_multipliers = std::move(final_point.z_lower);
        result.upper_bound_multipliers = std::move(final_point.z_upper);
      } else {
        // Ipopt stopped before it had an iterate (invalid problem, error at the start point).
        result.x = tnlp->start();
        result.outcome = NlpOutcome::kFailed;
        result.constraints.assign(m, 0.0);
        result.constraint_multipliers.assign(m, 0.0);
        result.lower_bound_multipliers.assign(n, 0.0);
        result.upper_bound_multipliers.assign(n, 0.0);
        try {
          if (!problem.objective(result.x, result.objective))
            result.objective = std::numeric_limits<double>::quiet_NaN();
          if (m > 0 && !problem.constraints(result.x, result.constraints))
            result.constraints.assign(m, std::numeric_limits<double>::quiet_NaN());
        } catch (...) {
          result.objective = std::numeric_limits<double>::quiet_NaN();
        }
      }
    } catch (const std::exception& error) {
      result.outcome = NlpOutcome::kFailed;
      result.message = std::string("Ipopt threw: ") + error.what();
    } catch (...) {
      result.outcome = NlpOutcome::kFailed;
      result.message = "Ipopt threw an unknown exception";
    }
    recheck(problem, options, result);
    return result;
  }

  std::string name() const override { return "ipopt"; }
  bool thread_safe() const override { return false; }

 private:
  // One application per solver object: creating and initialising it costs more than a small
  // node solve. The console journal's level is fixed at Initialize(), so a change of verbosity
  // re-initialises.
  bool prepare_application(bool verbose) {
    if (Ipopt::IsValid(app_) && verbose == verbose_) return true;
    if (Ipopt::IsNull(app_)) app_ = new Ipopt::IpoptApplication();
    app_->Options()->SetIntegerValue("print_level", verbose ? 5 : 0);
    app_->Options()->SetStringValue("sb", verbose ? "no" : "yes");  // the banner
    verbose_ = verbose;
    // "" skips reading ipopt.opt from the working directory: options come from us only.
    return app_->Initialize("") == Ipopt::Solve_Succeeded;
  }

  void set_options(const NlpOptions& options, bool warm, bool problem_has_hessian, double largest_bound) {
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app_->Options();
    o->SetIntegerValue("max_iter", std::max(0, options.max_iterations));
    o->SetNumericValue("max_cpu_time", std::max(1e-6, options.max_cpu_seconds));
    o->SetNumericValue("tol", options.tolerance);
    o->SetNumericValue("constr_viol_tol", 0.5 * options.feasibility_tolerance);
    o->SetNumericValue("acceptable_constr_viol_tol", 0.5 * options.feasibility_tolerance);
    // Ipopt relaxes every bound by bound_relax_factor * max(1, |bound|); keep that well inside
    // our absolute feasibility tolerance so converged points pass the re-check.
    o->SetNumericValue("bound_relax_factor", std::min(1e-8, 0.1 * options.feasibility_tolerance / largest_bound));
    o->SetStringValue("honor_original_bounds", "yes");
    const bool exact = options.use_exact_hessian && problem_has_hessian;
    o->SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
    // Monotone barrier: Ipopt would pick the adaptive one for limited-memory, whose
    // quality-function oracle adds MUMPS solves per iteration; measured 1.5-2x the CPU time of
    // monotone on our tiny problems for the same iteration count.
    o->SetStringValue("mu_strategy", "monotone");
    // Refine a step only when its residual asks for it (Ipopt's default refines at least once):
    // every refinement is one more MUMPS solve call, and each call costs ~0.1 ms of MUMPS 5.5
    // bookkeeping (dmumps_compute_memory_save) on this problem size, more than the solve itself.
    o->SetIntegerValue("min_refinement_steps", 0);
    if (warm) {
      o->SetStringValue("warm_start_init_point", "yes");
      o->SetNumericValue("mu_init", 1e-6);
      o->SetNumericValue("warm_start_bound_push", 1e-8);
      o->SetNumericValue("warm_start_bound_frac", 1e-8);
      o->SetNumericValue("warm_start_slack_bound_push", 1e-8);
      o->SetNumericValue("warm_start_slack_bound_frac", 1e-8);
      o->SetNumericValue("warm_start_mult_bound_push", 1e-8);
    } else if (options.start_near_optimum) {
      // A primal point at the optimum: a barrier already near zero and the point kept where it
      // is (measured 9 -> 3 iterations on the bnb's node NLPs started at the exact solution).
      o->SetStringValue("warm_start_init_point", "no");
      o->SetNumericValue("mu_init", 1e-6);
      o->SetNumericValue("bound_push", 1e-8);
      o->SetNumericValue("bound_frac", 1e-8);
      o->SetNumericValue("slack_bound_push", 1e-8);
      o->SetNumericValue("slack_bound_frac", 1e-8);
      o->SetStringValue("bound_mult_init_method", "mu-based");
    } else {
      o->SetStringValue("warm_start_init_point", "no");
      o->SetNumericValue("mu_init", 0.1);
    }
    if (!options.start_near_optimum || warm) {
      // Ipopt's defaults (the options list keeps what an earlier solve set).
      o->SetNumericValue("bound_push", 1e-2);
      o->SetNumericValue("bound_frac", 1e-2);
      o->SetNumericValue("slack_bound_push", 1e-2);
      o->SetNumericValue("slack_bound_frac", 1e-2);
      o->SetStringValue("bound_mult_init_method", "constant");
    }
  }

  // Our own verdict on feasibility, whatever Ipopt reported.
  static void recheck(const NlpProblem& problem, const NlpOptions& options, NlpResult& result) {
    result.max_violation =
        result.x.empty() ? std::numeric_limits<double>::infinity() : max_violation(problem, result.x);
    if (result.outcome == NlpOutcome::kOptimal && !(result.max_violation <= options.feasibility_tolerance)) {
      result.outcome = NlpOutcome::kFailed;
      result.message +=
          "; re-check: max violation " + detail::format_number(result.max_violation) + " exceeds feasibility tolerance";
    }
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  bool verbose_ = false;
};

// MUMPS allocates and frees its workspace on every factorisation. With glibc's defaults each
// solve then pays for mmap/munmap or brk growth and trimming, and page faults (measured: 1.6x
// to 2.5x the CPU time of a small solve). Keeping up to 32 MiB blocks on the heap and the heap
// untrimmed below 64 MiB removes that. Process-wide, set once, when an Ipopt solver is made.
// (Setting any of these turns off glibc's dynamic mmap threshold, so all three are set.)
void pad_heap_for_mumps() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_TOP_PAD, 16 << 20);
  });
}

}  // namespace

namespace detail {

// Debian's Ipopt 3.11 runs sequential MUMPS, which keeps global state and is not protected by a
// lock in 3.11: every solve in this process goes through this mutex, so accidental concurrent use
// serialises instead of corrupting memory.
std::mutex& ipopt_process_mutex() {
  static std::mutex mutex;
  return mutex;
}

void pad_heap_for_ipopt() { pad_heap_for_mumps(); }

}  // namespace detail

std::unique_ptr<NlpSolver> make_ipopt_solver() {
  pad_heap_for_mumps();
  return std::make_unique<IpoptSolver>();
}

}  // namespace heliodrone::nlp
