#pragma once
// One interface to the NLP solvers the branch-and-bound calls at its nodes:
//   minimise f(x)  subject to  g_lower <= g(x) <= g_upper,  x_lower <= x <= x_upper.
// Problems are small and dense (a handful of variables), so derivatives are dense arrays.
// Callbacks return false when they cannot evaluate at x (the solver then steps back); they must
// not throw. Backends: Ipopt (not thread-safe in Debian's 3.11 build: one solve at a time per
// process) and NLopt (SLSQP by default; its result is re-checked for feasibility by us).

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace heliodrone::nlp {

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  // (out) bounds; use +-kInfinity for none.
  virtual void bounds(std::span<double> x_lower, std::span<double> x_upper, std::span<double> g_lower,
                      std::span<double> g_upper) const = 0;
  // (in) x, (out) f.
  virtual bool objective(std::span<const double> x, double& f) const = 0;
  // (in) x, (out) gradient of f, size n.
  virtual bool objective_gradient(std::span<const double> x, std::span<double> gradient) const = 0;
  // (in) x, (out) g(x), size m.
  virtual bool constraints(std::span<const double> x, std::span<double> g) const = 0;
  // (in) x, (out) dense Jacobian of g, row-major m x n.
  virtual bool constraint_jacobian(std::span<const double> x, std::span<double> jacobian) const = 0;
  // Exact Hessian of the Lagrangian sigma f + sum lambda_i g_i, dense lower triangle row-major
  // (n (n + 1) / 2 entries). Problems without it return false from has_hessian(): the solver
  // then uses a quasi-Newton approximation.
  virtual bool has_hessian() const { return false; }
  virtual bool lagrangian_hessian(std::span<const double> x, double sigma, std::span<const double> lambda,
                                  std::span<double> hessian_lower) const {
    (void)x, (void)sigma, (void)lambda, (void)hessian_lower;
    return false;
  }
  // Names for reports ("thrust_to_weight", "capacity"); default "g0", "g1", ... and "x0", "x1", ...
  virtual std::string constraint_name(int i) const { return "g" + std::to_string(i); }
  virtual std::string variable_name(int i) const { return "x" + std::to_string(i); }
};

inline constexpr double kInfinity = 1e20;

// What a solve found. Callers may rely on: kOptimal -> x is a local optimum, feasible within
// the feasibility tolerance (re-checked by us for every backend); kInfeasible -> the solver
// concluded (locally) that no feasible point exists; kLimit -> an iteration or time cap hit
// first (x is the last iterate, maybe infeasible); kFailed -> numerical failure or evaluation
// error.
enum class NlpOutcome { kOptimal, kInfeasible, kLimit, kFailed };
const char* to_string(NlpOutcome outcome);

struct NlpOptions {
  int max_iterations = 300;
  double max_cpu_seconds = 2.0;         // per solve; Ipopt 3.11 has CPU time only, no wall time
  double tolerance = 1e-9;              // optimality tolerance (relative where the backend allows)
  double feasibility_tolerance = 1e-7;  // absolute, on g and on x bounds, re-checked after every solve
  bool use_exact_hessian = true;        // when the problem has one
  bool verbose = false;
  // x0 is (believed) at or next to the optimum, e.g. the exact solution of a related problem,
  // but no multipliers are known: Ipopt starts with a small barrier parameter and keeps x0 where
  // it is (mu_init 1e-6, bound pushes 1e-8, bound multipliers mu-based) instead of the cold
  // start's mu 0.1 and centring, which cost it most of its iterations. Less robust from a poor
  // x0: callers retry a failed solve cold. Ignored by NLopt and when warm multipliers are given.
  bool start_near_optimum = false;
  // Warm start from a parent node: multipliers of g (size m) and of the x bounds (size n each).
  // Empty means cold start.
  std::vector<double> warm_constraint_multipliers;
  std::vector<double> warm_lower_bound_multipliers;
  std::vector<double> warm_upper_bound_multipliers;
};

struct NlpResult {
  NlpOutcome outcome = NlpOutcome::kFailed;
  std::vector<double> x;
  double objective = 0;
  std::vector<double> constraints;              // g(x)
  std::vector<double> constraint_multipliers;   // lambda, sign convention of Ipopt (L = f + lambda g)
  std::vector<double> lower_bound_multipliers;  // z_L >= 0
  std::vector<double> upper_bound_multipliers;  // z_U >= 0
  double max_violation = 0;                     // worst of g and x bound violations at x
  int iterations = 0;
  std::string message;  // backend's own status text
};

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  // Solves from x0 (size n, clipped into the bounds). Never throws for solver trouble: the
  // outcome says what happened.
  virtual NlpResult solve(const NlpProblem& problem, std::span<const double> x0, const NlpOptions& options) = 0;
  virtual std::string name() const = 0;
  // False for Ipopt (Debian's MUMPS build): never run two of its solves at once in a process.
  virtual bool thread_safe() const = 0;
};

// Ipopt 3.11 (interior point, MUMPS). Exact Hessian when the problem has one and
// use_exact_hessian, else limited-memory BFGS. Warm start (any warm_* multipliers non-empty; a
// vector of the wrong size counts as zeros): warm_start_init_point yes, mu_init 1e-6, bound and
// multiplier pushes 1e-8; start_near_optimum without multipliers: the same mu_init and pushes,
// bound multipliers mu-based. Iterative refinement only when the residual asks for it
// (min_refinement_steps 0). Outcome from Ipopt's status: Solve_Succeeded / Solved_To_Acceptable_Level
// / Feasible_Point_Found -> kOptimal, Infeasible_Problem_Detected -> kInfeasible, iteration, CPU
// time cap or user stop -> kLimit, anything else (restoration failed, search direction too small,
// evaluation error at the start, ...) -> kFailed; a kOptimal whose re-checked violation exceeds
// feasibility_tolerance becomes kFailed. Bound relaxation is kept below the feasibility tolerance.
// Caveat (Ipopt 3.11, fixed_variable_treatment make_parameter): variables with x_lower == x_upper
// get zero bound multipliers; their reduced cost is the variable's component of grad f + J^T lambda,
// which the caller must compute. One IpoptApplication is reused per solver object; solves are
// serialised by a process-wide mutex (thread_safe() is false all the same). No ipopt.opt is read.
// The first call tunes glibc's malloc for the process (M_MMAP_THRESHOLD 32 MiB, M_TRIM_THRESHOLD
// 64 MiB, M_TOP_PAD 16 MiB): MUMPS re-allocates its workspace on every factorisation, and this
// cuts the CPU time of a small solve 1.6-2.5x. Memory is then returned to the OS less eagerly.
std::unique_ptr<NlpSolver> make_ipopt_solver();
// NLopt 2.7: `algorithm`: "slsqp" (default), "mma", "ccsaq", "cobyla"; nullptr for another name.
// Rows g_lower == g_upper (within 0.1 feasibility_tolerance) become equalities (SLSQP, COBYLA) or
// two inequalities (MMA, CCSAQ take none); two-sided rows two inequalities. Stops on ftol_rel =
// xtol_rel = tolerance, maxeval = max_iterations (NLopt counts evaluations, reported as
// `iterations`) and maxtime = max_cpu_seconds (wall time). A callback returning false forces a
// stop -> kFailed. Every result is re-checked: the best feasible point seen replaces an end point
// that is infeasible or worse (COBYLA returns its last point); then converged (success codes or
// roundoff-limited) and feasible -> kOptimal; converged but violating with no feasible point ever
// visited and the violation above 1e3 feasibility_tolerance -> kInfeasible; converged but
// violating otherwise -> kFailed (NLopt 2.7.1's SLSQP can
// report success there); maxeval/maxtime -> kLimit. NLopt returns no multipliers: for a kOptimal
// result they are least-squares multipliers on the active set (least_squares_multipliers below,
// rows and bounds within 100 feasibility tolerances of a bound), with Ipopt's signs; otherwise
// the multiplier vectors are empty (use them as a cold start).
std::unique_ptr<NlpSolver> make_nlopt_solver(const std::string& algorithm = "slsqp");
// By name: "ipopt" or "nlopt" / "nlopt-<algorithm>". nullptr for an unknown name.
std::unique_ptr<NlpSolver> make_solver(const std::string& name);

// Worst violation of bounds and constraints at x, evaluating g; +inf when g cannot be evaluated.
double max_violation(const NlpProblem& problem, std::span<const double> x);

// Lagrange multipliers at x estimated from the active set, as OpenMDAO's
// compute_lagrange_multipliers does for optimisers that give none: a row or bound within
// active_tolerance x max(1, |bound|) of a finite bound is active, and the stationarity system
// grad f + J_A^T mu = 0 is solved in the least-squares sense (column-pivoted QR, so dependent
// active gradients give a solution too, not a unique one). Returned with Ipopt's signs
// (grad f + J^T lambda - z_L + z_U = 0): lambda_i for rows, z_U for active upper bounds, z_L for
// active lower bounds, 0 for everything inactive. A wrong sign (lambda < 0 at an upper bound,
// z < 0) means x is not a minimum with that active set. `ok` is false when x cannot be evaluated.
struct Multipliers {
  bool ok = false;
  std::vector<double> constraints, lower_bounds, upper_bounds;
  int active = 0;                    // rows and bounds taken as active
  double stationarity_residual = 0;  // |grad f + J^T lambda - z_L + z_U|_inf at the solution
};
Multipliers least_squares_multipliers(const NlpProblem& problem, std::span<const double> x, double active_tolerance);

}  // namespace heliodrone::nlp
