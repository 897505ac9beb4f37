#pragma once
// Post-optimal sensitivity of a parametric NLP by its KKT system (research-minlp.md section 6):
//
//   min f(x, p)  s.t.  g_L(p) <= g(x, p) <= g_U(p),  x_L(p) <= x <= x_U(p)
//
// At a local solution x* with multipliers, the active rows and bounds c_k(x, p) = 0 (k in A;
// c = g_i - bound for a row, x_j - bound for a variable bound) and the Lagrangian
// L = f + sum_k mu_k c_k (Ipopt's convention: mu = lambda for rows, z_U - z_L for bounds):
//
//   [ H    A^T ] [ dx/dp  ]     [ d(grad_x L)/dp ]
//   [ A    0   ] [ dmu/dp ] = - [ dc_A/dp        ],   H = Hessian of L in x, A = dc_A/dx,
//
// and the objective's derivative is the envelope theorem's df*/dp = dL/dp (partial in p at x*).
// The result holds only where the active set is stable and the solution regular, so three
// conditions are checked and reported, and nothing is computed when one fails:
//   LICQ     the active gradients are linearly independent (smallest singular value of A),
//   strict complementarity   every active multiplier is nonzero with its right sign,
//   SOSC     the Hessian is positive definite on the null space of A (reduced Hessian).
//
// Derivatives in x are the NLP's own (exact: dual numbers in heliodrone's problems; a Hessian by
// central differences of the exact gradient when the NLP has none). A problem that is only C1
// (ParametricNlp::twice_differentiable false) has its one-sided differences compared too. Derivatives in p come from
// central differences of those exact x-derivatives and of f, g and the bounds (one-sided
// second-order differences at the edge of a parameter's range), since the problems are built
// from parameters through code that is not templated on the scalar; each step is stated by the
// problem (parameter_step).
//
// Linear algebra: dense Eigen (full-pivot LU for the solve, SVD for LICQ and the null space,
// self-adjoint eigenvalues for SOSC) up to KktOptions::dense_up_to; above it the KKT matrix is
// assembled from its nonzeros and factorised once by SuiteSparse KLU (LGPL, through Eigen's
// KLUSupport) for all parameters at once, LICQ by Eigen's sparse QR and SOSC by a sparse
// Cholesky of H + rho A^T A (Debreu: positive definite for some rho > 0 exactly when H is on
// the null space of A; a failure at the rho tried is reported as "not established").
// The NLP interface is dense today (nlp/nlp.hpp); the sparse path takes its nonzeros, so a
// large problem (fleet level, richer physics) uses it unchanged, and a sparse NLP interface
// would feed the same assembly.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../nlp/nlp.hpp"

namespace heliodrone::sensitivity {

// A continuous problem as a function of its parameters p.
class ParametricNlp {
 public:
  virtual ~ParametricNlp() = default;
  virtual int num_parameters() const = 0;
  virtual std::vector<double> parameter_values() const = 0;  // p0, where the solution is
  // The NLP at p, or nullptr when it cannot be built there. Variables and rows must be the same
  // at every p (the structure is fixed) and its scaling must not depend on p.
  virtual std::unique_ptr<nlp::NlpProblem> at(std::span<const double> p) const = 0;
  // Central-difference step of parameter k, and whether p_k may take `value` (else one-sided).
  virtual double parameter_step(int k) const = 0;
  virtual bool parameter_allowed(int k, double value) const = 0;
  // False when f and g are only C1 in x or p at places (measured tables are monotone cubic
  // interpolants: the second derivative jumps at their nodes). Then the Hessian's and the
  // parameter partials' one-sided differences are compared as well, and a parameter whose
  // derivatives differ on the two sides is flagged (KktSensitivity::parameter_note) instead of
  // reported as the average of two one-sided derivatives.
  virtual bool twice_differentiable() const { return true; }
  // Quantities to report derivatives of: q(x, p) and dq/dx (row-major num_outputs x n).
  virtual int num_outputs() const { return 0; }
  virtual bool outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
                       std::span<double> dq_dx) const {
    (void)p, (void)x, (void)q, (void)dq_dx;
    return false;
  }
};

enum class LinearSolver { kAuto, kDense, kKlu };
const char* to_string(LinearSolver s);

struct KktOptions {
  // A row or bound within this x max(1, |bound|) of it is active (rows of heliodrone's NLPs are
  // scaled to O(1)).
  double active_tolerance = 1e-6;
  // An active multiplier smaller than this x max(1, |grad f|_inf) breaks strict complementarity.
  double multiplier_tolerance = 1e-7;
  // LICQ: smallest over largest singular value of A (and of |grad|'s scale) above this.
  double rank_tolerance = 1e-9;
  // SOSC: smallest eigenvalue of the reduced Hessian above this x max(1, |H|).
  double curvature_tolerance = 1e-9;
  // Stationarity residual |grad f + A^T mu|_inf below this x max(1, |grad f|_inf).
  double stationarity_tolerance = 1e-5;
  LinearSolver linear_solver = LinearSolver::kAuto;
  int dense_up_to = 200;  // KKT size (n + |A|) up to which kAuto solves densely
};

struct ActiveConstraint {
  enum Kind { kRow, kLowerBound, kUpperBound };
  Kind kind = kRow;
  int index = 0;          // row i or variable j
  bool upper = true;      // which bound of a row is active
  double multiplier = 0;  // mu_k in L = f + sum mu_k c_k (Ipopt's signs)
};

struct Validity {
  bool evaluated = false;  // the NLP could be evaluated at x
  bool stationary = false, licq = false, strict_complementarity = false, second_order = false;
  double stationarity_residual = 0;    // relative
  double smallest_singular_value = 0;  // of A, relative (1 when A is empty)
  double smallest_multiplier = 0;      // |mu| over the active set, relative (inf when empty)
  double smallest_curvature = 0;       // of the reduced Hessian, relative (inf when the null space is empty)
  std::string why;                     // "" when valid, else what failed, in words
  bool valid() const { return evaluated && stationary && licq && strict_complementarity && second_order; }
};

struct KktSensitivity {
  Validity validity;
  std::vector<ActiveConstraint> active;
  int n = 0, parameters = 0, outputs = 0;
  // Per parameter: false when the problem could not be built on either side of it.
  std::vector<bool> parameter_ok;
  // Per parameter: "" or why its derivatives are not two-sided (twice_differentiable() false:
  // the one-sided results differ, a node of a C1 table or a switch of the battery's stop lies
  // within the difference steps). dx_dp, df_dp and dq_dp hold the central values either way.
  std::vector<std::string> parameter_note;
  // Filled when validity.valid(); row-major.
  std::vector<double> dx_dp;        // n x parameters
  std::vector<double> dmu_dp;       // |A| x parameters, in the order of `active`
  std::vector<double> df_dp;        // d f*/dp by the envelope theorem (partial of L in p)
  std::vector<double> df_dp_chain;  // df/dp + grad f . dx/dp: the same number, a check
  std::vector<double> dq_dp;        // outputs x parameters: dq/dp + dq/dx dx/dp
  std::vector<double> q;            // outputs at x*
  // Always filled (for the multipliers' conversion and for tests): partial derivatives in p at x*.
  std::vector<double> f_p;  // parameters
  std::vector<double> c_p;  // |A| x parameters
  LinearSolver solver_used = LinearSolver::kDense;
  int kkt_size = 0;
  long kkt_nonzeros = 0;
  std::string message;  // evaluation trouble, when any
};

// Sensitivity at x with the multipliers a solve returned (Ipopt's, or least-squares ones for a
// backend without: nlp::least_squares_multipliers). Multipliers of inactive rows and bounds are
// ignored. Bound multipliers of fixed variables (x_L == x_U: Ipopt 3.11 reports 0) are taken
// from stationarity. Never throws for evaluation trouble: validity says what happened.
KktSensitivity kkt_sensitivity(const ParametricNlp& problem, std::span<const double> x,
                               std::span<const double> constraint_multipliers,
                               std::span<const double> lower_bound_multipliers,
                               std::span<const double> upper_bound_multipliers, const KktOptions& options = {});

}  // namespace heliodrone::sensitivity
