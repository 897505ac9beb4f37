#include "sensitivity/kkt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Dense>
#include <Eigen/KLUSupport>
#include <Eigen/Sparse>
#include <Eigen/SparseQR>

namespace heliodrone::sensitivity {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Triplet = Eigen::Triplet<double>;
using SparseMatrix = Eigen::SparseMatrix<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite_bound(double b) { return std::isfinite(b) && std::abs(b) < 0.5 * nlp::kInfinity; }

// Everything evaluated at one parameter vector and the fixed x.
struct Point {
  bool ok = false;
  double f = 0;
  std::vector<double> grad, g, jac, xl, xu, gl, gu, q, dq_dx;
};

Point evaluate(const ParametricNlp& pp, std::span<const double> p, std::span<const double> x, bool want_q) {
  Point pt;
  auto problem = pp.at(p);
  if (!problem) return pt;
  const int n = problem->num_variables(), m = problem->num_constraints();
  if (n != static_cast<int>(x.size())) return pt;
  pt.grad.resize(n);
  pt.g.resize(m);
  pt.jac.resize(static_cast<std::size_t>(m) * n);
  pt.xl.resize(n), pt.xu.resize(n), pt.gl.resize(m), pt.gu.resize(m);
  try {
    problem->bounds(pt.xl, pt.xu, pt.gl, pt.gu);
    if (!problem->objective(x, pt.f) || !problem->objective_gradient(x, pt.grad)) return pt;
    if (m > 0 && (!problem->constraints(x, pt.g) || !problem->constraint_jacobian(x, pt.jac))) return pt;
    if (want_q && pp.num_outputs() > 0) {
      pt.q.resize(static_cast<std::size_t>(pp.num_outputs()));
      pt.dq_dx.resize(static_cast<std::size_t>(pp.num_outputs()) * n);
      if (!pp.outputs(p, x, pt.q, pt.dq_dx)) return pt;
    }
  } catch (...) {
    return pt;  // callbacks must not throw; a point they cannot take is unusable
  }
  pt.ok = true;
  return pt;
}

// The Hessian of the Lagrangian (sigma = 1, multipliers `lambda`), full and symmetric.
// Without an NLP Hessian, `forward` and `backward` (when given) receive the one-sided
// differences whose mean is h.
bool lagrangian_hessian(const ParametricNlp& pp, std::span<const double> p, std::span<const double> x,
                        std::span<const double> lambda, MatrixXd& h, MatrixXd* forward = nullptr,
                        MatrixXd* backward = nullptr) {
  auto problem = pp.at(p);
  if (!problem) return false;
  const int n = problem->num_variables(), m = problem->num_constraints();
  h = MatrixXd::Zero(n, n);
  if (problem->has_hessian()) {
    std::vector<double> lower(static_cast<std::size_t>(n) * (n + 1) / 2);
    if (!problem->lagrangian_hessian(x, 1.0, lambda, lower)) return false;
    std::size_t k = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j, ++k) h(i, j) = h(j, i) = lower[k];
    }
    return h.allFinite();
  }
  // No Hessian: central differences of the exact gradient of the Lagrangian.
  auto grad_l = [&](std::vector<double> xs, VectorXd& out) {
    std::vector<double> gf(n), jac(static_cast<std::size_t>(m) * n);
    if (!problem->objective_gradient(xs, gf)) return false;
    if (m > 0 && !problem->constraint_jacobian(xs, jac)) return false;
    out = Eigen::Map<VectorXd>(gf.data(), n);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) out(j) += lambda[i] * jac[static_cast<std::size_t>(i) * n + j];
    }
    return true;
  };
  VectorXd centre;
  if ((forward || backward) && !grad_l(std::vector<double>(x.begin(), x.end()), centre)) return false;
  if (forward) *forward = MatrixXd::Zero(n, n);
  if (backward) *backward = MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    const double step = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> up(x.begin(), x.end()), down(x.begin(), x.end());
    up[j] += step;
    down[j] -= step;
    VectorXd a, b;
    if (!grad_l(up, a) || !grad_l(down, b)) return false;
    h.col(j) = (a - b) / (2 * step);
    if (forward) forward->col(j) = (a - centre) / step;
    if (backward) backward->col(j) = (centre - b) / step;
  }
  h = 0.5 * (h + h.transpose());
  if (forward) *forward = 0.5 * (*forward + forward->transpose());
  if (backward) *backward = 0.5 * (*backward + backward->transpose());
  return h.allFinite();
}

// A C1 problem's derivatives against those from one-sided differences (the Hessian from either
// side of x, the parameter partials from [p + h, p + 2h] and [p - 2h, p - h]; all four
// pairings): a parameter whose dx/dp or df/dp moves by more than 1 % (the smooth case moves
// them by the steps' truncation, about 1e-4) has a node of the problem's second derivatives
// within two difference steps, and is reported without a two-sided derivative.
void one_sided_check(KktSensitivity& out, std::span<const double> x, double f0, const MatrixXd& h_forward,
                     const MatrixXd& h_backward, const MatrixXd& a, const VectorXd& mu, const MatrixXd& side_plus,
                     const MatrixXd& side_minus, const MatrixXd& dx, const ParametricNlp& pp) {
  const int n = static_cast<int>(x.size());
  const int na = static_cast<int>(a.rows());
  const int np = out.parameters;
  const int size = n + na;
  for (int k = 0; k < np; ++k) {
    if (!out.parameter_ok[static_cast<std::size_t>(k)] || !side_plus.col(k).allFinite() ||
        !side_minus.col(k).allFinite()) {
      continue;
    }
    // Floor: 1e-3 of x (of f) over the parameter's scale (the steps are 1e-4 of the scale), above
    // the one-sided differences' truncation where a derivative is near 0.
    const double scale = 1e4 * pp.parameter_step(k);
    const double df_c = out.df_dp[static_cast<std::size_t>(k)];
    double worst = 0;  // relative excess over the tolerance, > 1: differs
    for (const MatrixXd* hs : {&h_forward, &h_backward}) {
      MatrixXd kk = MatrixXd::Zero(size, size);
      kk.topLeftCorner(n, n) = *hs;
      kk.topRightCorner(n, na) = a.transpose();
      kk.bottomLeftCorner(na, n) = a;
      Eigen::FullPivLU<MatrixXd> lu(kk);
      if (!lu.isInvertible()) {
        worst = 2;
        continue;
      }
      for (const MatrixXd* side : {&side_plus, &side_minus}) {
        VectorXd rhs(size);
        rhs.head(n) = -side->col(k).segment(1, n);
        rhs.tail(na) = -side->col(k).segment(1 + n, na);
        const VectorXd sol = lu.solve(rhs);
        for (int j = 0; j < n; ++j) {
          const double c = out.dx_dp[static_cast<std::size_t>(j) * np + k];
          const double tol = 1e-2 * std::abs(c) + 1e-3 * std::max(1.0, std::abs(x[j])) / scale;
          worst = std::max(worst, std::abs(sol(j) - c) / tol);
        }
        const double df = (*side)(0, k) + mu.dot(side->col(k).segment(1 + n, na));
        const double tol = 1e-2 * std::abs(df_c) + 1e-3 * std::max(1.0, std::abs(f0)) / scale;
        worst = std::max(worst, std::abs(df - df_c) / tol);
      }
    }
    (void)dx;
    if (worst > 1) {
      out.parameter_note[static_cast<std::size_t>(k)] =
          "the one-sided derivatives differ (the continuous problem is only once differentiable here: a node of a "
          "measured table's interpolant, or the battery's stop changing between the depth of discharge and the "
          "cut-off, lies at this point)";
    }
  }
}

std::string join(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

}  // namespace

const char* to_string(LinearSolver s) {
  switch (s) {
    case LinearSolver::kAuto:
      return "auto";
    case LinearSolver::kDense:
      return "dense LU (Eigen)";
    case LinearSolver::kKlu:
      return "sparse LU (SuiteSparse KLU)";
  }
  return "?";
}

KktSensitivity kkt_sensitivity(const ParametricNlp& pp, std::span<const double> x, std::span<const double> lambda_in,
                               std::span<const double> z_lower, std::span<const double> z_upper, const KktOptions& o) {
  KktSensitivity out;
  Validity& v = out.validity;
  const std::vector<double> p0 = pp.parameter_values();
  const int np = pp.num_parameters();
  const int nq = pp.num_outputs();
  out.parameters = np;
  out.outputs = nq;
  const Point base = evaluate(pp, p0, x, true);
  if (!base.ok) {
    v.why = "the problem cannot be evaluated at the solution";
    out.message = v.why;
    return out;
  }
  v.evaluated = true;
  const int n = static_cast<int>(x.size());
  const int m = static_cast<int>(base.g.size());
  out.n = n;
  out.q = base.q;

  // Multipliers: the solver's, or least-squares ones when it gave none.
  std::vector<double> lambda(lambda_in.begin(), lambda_in.end());
  std::vector<double> zl(z_lower.begin(), z_lower.end()), zu(z_upper.begin(), z_upper.end());
  if (static_cast<int>(lambda.size()) != m || static_cast<int>(zl.size()) != n || static_cast<int>(zu.size()) != n) {
    auto problem = pp.at(p0);
    const nlp::Multipliers mu = nlp::least_squares_multipliers(*problem, x, o.active_tolerance);
    lambda = mu.constraints, zl = mu.lower_bounds, zu = mu.upper_bounds;
    if (!mu.ok) {
      v.why = "no multipliers could be estimated at the solution";
      return out;
    }
  }

  // The active set, by the primal values.
  auto near = [&](double value, double bound) {
    return finite_bound(bound) && std::abs(value - bound) <= o.active_tolerance * std::max(1.0, std::abs(bound));
  };
  std::vector<double> lambda_active(m, 0.0);
  for (int i = 0; i < m; ++i) {
    const bool up = near(base.g[i], base.gu[i]), lo = near(base.g[i], base.gl[i]);
    if (!up && !lo) continue;
    out.active.push_back({ActiveConstraint::kRow, i, up, lambda[i]});
    lambda_active[i] = lambda[i];
  }
  const Eigen::Map<const VectorXd> grad(base.grad.data(), n);
  VectorXd grad_l = grad;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) grad_l(j) += lambda_active[i] * base.jac[static_cast<std::size_t>(i) * n + j];
  }
  for (int j = 0; j < n; ++j) {
    const bool up = near(x[j], base.xu[j]), lo = near(x[j], base.xl[j]);
    if (!up && !lo) continue;
    // A fixed variable's bound multipliers are 0 from Ipopt 3.11: its reduced cost from stationarity.
    const bool fixed = finite_bound(base.xl[j]) && base.xl[j] == base.xu[j];
    const double nu = fixed ? -grad_l(j) : (up ? zu[j] : -zl[j]);
    out.active.push_back({up ? ActiveConstraint::kUpperBound : ActiveConstraint::kLowerBound, j, up, nu});
  }
  const int na = static_cast<int>(out.active.size());
  MatrixXd a = MatrixXd::Zero(na, n);
  for (int k = 0; k < na; ++k) {
    const auto& ac = out.active[static_cast<std::size_t>(k)];
    if (ac.kind == ActiveConstraint::kRow) {
      for (int j = 0; j < n; ++j) a(k, j) = base.jac[static_cast<std::size_t>(ac.index) * n + j];
    } else {
      a(k, ac.index) = 1.0;
    }
  }
  VectorXd mu(na);
  for (int k = 0; k < na; ++k) mu(k) = out.active[static_cast<std::size_t>(k)].multiplier;

  std::vector<std::string> why;
  const double grad_scale = std::max(1.0, grad.lpNorm<Eigen::Infinity>());
  v.stationarity_residual = (grad + a.transpose() * mu).lpNorm<Eigen::Infinity>() / grad_scale;
  v.stationary = v.stationarity_residual <= o.stationarity_tolerance;
  if (!v.stationary) why.push_back(fmt::format("not stationary (residual {:.2e})", v.stationarity_residual));

  // Strict complementarity: every active multiplier clearly nonzero, with its sign.
  v.strict_complementarity = true;
  v.smallest_multiplier = kInf;
  for (const auto& ac : out.active) {
    const double rel = std::abs(ac.multiplier) / grad_scale;
    v.smallest_multiplier = std::min(v.smallest_multiplier, rel);
    const bool equality = ac.kind == ActiveConstraint::kRow && near(base.g[ac.index], base.gl[ac.index]) &&
                          near(base.g[ac.index], base.gu[ac.index]);
    const bool sign_ok = equality || (ac.upper ? ac.multiplier >= 0 : ac.multiplier <= 0);
    if (rel <= o.multiplier_tolerance || !sign_ok) v.strict_complementarity = false;
  }
  if (!v.strict_complementarity) {
    why.push_back(
        "an active constraint has a zero (or wrong-signed) multiplier: weakly active, the active set "
        "changes at this point");
  }

  MatrixXd h, h_forward, h_backward;
  const bool c1 = !pp.twice_differentiable();
  if (!lagrangian_hessian(pp, p0, x, lambda_active, h, c1 ? &h_forward : nullptr, c1 ? &h_backward : nullptr)) {
    v.why = "the Hessian of the Lagrangian cannot be evaluated at the solution";
    return out;
  }
  const int size = n + na;
  out.kkt_size = size;
  const bool sparse =
      o.linear_solver == LinearSolver::kKlu || (o.linear_solver == LinearSolver::kAuto && size > o.dense_up_to);
  out.solver_used = sparse ? LinearSolver::kKlu : LinearSolver::kDense;
  const double h_scale = std::max(1.0, h.cwiseAbs().maxCoeff());

  if (!sparse) {
    // LICQ and the null space from the SVD of A; SOSC on the reduced Hessian.
    if (na > n) {
      v.licq = false;
      v.smallest_singular_value = 0;
    } else if (na == 0) {
      v.licq = true;
      v.smallest_singular_value = 1;
    } else {
      Eigen::JacobiSVD<MatrixXd> svd(a, Eigen::ComputeFullV);
      const auto& s = svd.singularValues();
      v.smallest_singular_value = s(s.size() - 1) / std::max(1.0, s(0));
      v.licq = v.smallest_singular_value > o.rank_tolerance;
    }
    if (v.licq) {
      MatrixXd z;
      if (na == 0) {
        z = MatrixXd::Identity(n, n);
      } else if (na < n) {
        Eigen::JacobiSVD<MatrixXd> svd(a, Eigen::ComputeFullV);
        z = svd.matrixV().rightCols(n - na);
      }
      if (z.cols() == 0) {
        v.second_order = true;  // as many active constraints as variables: a vertex
        v.smallest_curvature = kInf;
      } else {
        const MatrixXd reduced = z.transpose() * h * z;
        Eigen::SelfAdjointEigenSolver<MatrixXd> eig(reduced, Eigen::EigenvaluesOnly);
        v.smallest_curvature = eig.eigenvalues()(0) / h_scale;
        v.second_order = v.smallest_curvature > o.curvature_tolerance;
      }
    }
  } else {
    // LICQ by a sparse rank-revealing QR of A^T; SOSC by Debreu's lemma with a sparse Cholesky.
    std::vector<Triplet> at_triplets;
    for (int k = 0; k < na; ++k) {
      for (int j = 0; j < n; ++j) {
        if (a(k, j) != 0) at_triplets.emplace_back(j, k, a(k, j));
      }
    }
    if (na > n) {
      v.licq = false;
    } else if (na == 0) {
      v.licq = true;
      v.smallest_singular_value = 1;
    } else {
      SparseMatrix at_m(n, na);
      at_m.setFromTriplets(at_triplets.begin(), at_triplets.end());
      at_m.makeCompressed();
      Eigen::SparseQR<SparseMatrix, Eigen::COLAMDOrdering<int>> qr;
      qr.setPivotThreshold(o.rank_tolerance);
      qr.compute(at_m);
      v.licq = qr.info() == Eigen::Success && qr.rank() == na;
      v.smallest_singular_value = kNaN;  // not computed on the sparse path
    }
    if (v.licq) {
      v.smallest_curvature = kNaN;
      SparseMatrix hs = h.sparseView();
      SparseMatrix ata(n, n);
      if (na > 0) {
        SparseMatrix at_m(n, na);
        at_m.setFromTriplets(at_triplets.begin(), at_triplets.end());
        ata = at_m * SparseMatrix(at_m.transpose());
        ata.makeCompressed();
      }
      const double ata_scale = ata.nonZeros() > 0 ? std::max(1e-300, ata.coeffs().cwiseAbs().maxCoeff()) : 1.0;
      v.second_order = false;
      for (double rho : {1e2, 1e4, 1e6}) {
        SparseMatrix penalised = hs + (rho * h_scale / ata_scale) * ata;
        Eigen::SimplicialLLT<SparseMatrix> llt(penalised);
        if (llt.info() == Eigen::Success) {
          v.second_order = true;
          break;
        }
      }
    }
  }
  if (!v.licq) {
    why.push_back(na > n
                      ? fmt::format("{} active constraints on {} variables: the active gradients are dependent "
                                    "(LICQ fails; the multipliers are not unique)",
                                    na, n)
                      : "the active constraints' gradients are dependent (LICQ fails; the multipliers are not unique)");
  } else if (!v.second_order) {
    why.push_back(
        "the Hessian is not positive definite on the active constraints' null space (second-order "
        "sufficiency fails or is not established: not a strict local minimum)");
  }

  // Partial derivatives in p at the fixed x: f, grad_x L, c_A and q, by central differences
  // (one-sided, second order, at the edge of a parameter's range).
  out.parameter_ok.assign(static_cast<std::size_t>(np), false);
  out.parameter_note.assign(static_cast<std::size_t>(np), "");
  // C1 problems: the one-sided parameter partials (forward, backward; NaN when one-sided
  // second-order differences were used at a range edge).
  MatrixXd side_plus = MatrixXd::Constant(1 + n + na + nq, np, kNaN), side_minus = side_plus;
  out.f_p.assign(static_cast<std::size_t>(np), kNaN);
  out.c_p.assign(static_cast<std::size_t>(na) * np, kNaN);
  MatrixXd lxp = MatrixXd::Zero(n, np), cp = MatrixXd::Zero(na, np), qp = MatrixXd::Zero(nq, np);
  VectorXd fp = VectorXd::Zero(np);
  auto stack = [&](const Point& pt, VectorXd& s) {
    // [f; grad_x L (lambda fixed); c_A; q]
    s.resize(1 + n + na + nq);
    s(0) = pt.f;
    for (int j = 0; j < n; ++j) {
      double gl = pt.grad[j];
      for (int i = 0; i < m; ++i) gl += lambda_active[i] * pt.jac[static_cast<std::size_t>(i) * n + j];
      s(1 + j) = gl;
    }
    for (int k = 0; k < na; ++k) {
      const auto& ac = out.active[static_cast<std::size_t>(k)];
      double c = 0;
      if (ac.kind == ActiveConstraint::kRow) {
        c = pt.g[ac.index] - (ac.upper ? pt.gu[ac.index] : pt.gl[ac.index]);
      } else {
        c = x[ac.index] - (ac.upper ? pt.xu[ac.index] : pt.xl[ac.index]);
      }
      s(1 + n + k) = c;
    }
    for (int r = 0; r < nq; ++r) s(1 + n + na + r) = pt.q[static_cast<std::size_t>(r)];
  };
  VectorXd s0;
  stack(base, s0);
  for (int k = 0; k < np; ++k) {
    const double hk = pp.parameter_step(k);
    auto at_offset = [&](double t, VectorXd& s) {
      std::vector<double> p = p0;
      p[static_cast<std::size_t>(k)] += t;
      if (!pp.parameter_allowed(k, p[static_cast<std::size_t>(k)])) return false;
      const Point pt = evaluate(pp, p, x, nq > 0);
      if (!pt.ok || static_cast<int>(pt.g.size()) != m) return false;
      stack(pt, s);
      return true;
    };
    VectorXd plus, minus, plus2, minus2, d;
    if (at_offset(hk, plus) && at_offset(-hk, minus)) {
      d = (plus - minus) / (2 * hk);
      // C1: differences on each side that leave p0 out (a problem at p0 need not be exactly the
      // one its parameterisation gives there: an ISA density next to the customary 1.225).
      if (c1 && at_offset(2 * hk, plus2) && at_offset(-2 * hk, minus2)) {
        side_plus.col(k) = (plus2 - plus) / hk;
        side_minus.col(k) = (minus - minus2) / hk;
      }
    } else if (at_offset(hk, plus) && at_offset(2 * hk, plus2)) {
      d = (-3 * s0 + 4 * plus - plus2) / (2 * hk);
    } else if (at_offset(-hk, minus) && at_offset(-2 * hk, minus2)) {
      d = (3 * s0 - 4 * minus + minus2) / (2 * hk);
    } else {
      continue;
    }
    out.parameter_ok[static_cast<std::size_t>(k)] = true;
    fp(k) = d(0);
    lxp.col(k) = d.segment(1, n);
    cp.col(k) = d.segment(1 + n, na);
    qp.col(k) = d.segment(1 + n + na, nq);
    out.f_p[static_cast<std::size_t>(k)] = d(0);
    for (int r = 0; r < na; ++r) out.c_p[static_cast<std::size_t>(r) * np + k] = d(1 + n + r);
  }

  v.why = join(why);
  if (!v.valid()) return out;

  // The KKT matrix and one factorisation for every parameter.
  MatrixXd rhs(size, np);
  rhs.topRows(n) = -lxp;
  rhs.bottomRows(na) = -cp;
  MatrixXd sol;
  if (!sparse) {
    MatrixXd k = MatrixXd::Zero(size, size);
    k.topLeftCorner(n, n) = h;
    k.topRightCorner(n, na) = a.transpose();
    k.bottomLeftCorner(na, n) = a;
    out.kkt_nonzeros = (k.array() != 0).count();
    Eigen::FullPivLU<MatrixXd> lu(k);
    if (!lu.isInvertible()) {
      v.why = "the KKT matrix is singular";
      v.second_order = false;
      return out;
    }
    sol = lu.solve(rhs);
  } else {
    std::vector<Triplet> t;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (h(i, j) != 0) t.emplace_back(i, j, h(i, j));
      }
    }
    for (int r = 0; r < na; ++r) {
      for (int j = 0; j < n; ++j) {
        if (a(r, j) != 0) {
          t.emplace_back(n + r, j, a(r, j));
          t.emplace_back(j, n + r, a(r, j));
        }
      }
    }
    SparseMatrix k(size, size);
    k.setFromTriplets(t.begin(), t.end());
    k.makeCompressed();
    out.kkt_nonzeros = k.nonZeros();
    Eigen::KLU<SparseMatrix> klu;
    klu.compute(k);
    if (klu.info() != Eigen::Success) {
      v.why = "KLU could not factorise the KKT matrix (singular)";
      v.second_order = false;
      return out;
    }
    sol = klu.solve(rhs);
    if (klu.info() != Eigen::Success) {
      v.why = "KLU could not solve with the KKT matrix";
      return out;
    }
  }
  if (!sol.allFinite()) {
    v.why = "the KKT solve gave non-finite values";
    v.second_order = false;
    return out;
  }
  const MatrixXd dx = sol.topRows(n);
  const MatrixXd dmu = sol.bottomRows(na);
  out.dx_dp.assign(static_cast<std::size_t>(n) * np, kNaN);
  out.dmu_dp.assign(static_cast<std::size_t>(na) * np, kNaN);
  out.df_dp.assign(static_cast<std::size_t>(np), kNaN);
  out.df_dp_chain.assign(static_cast<std::size_t>(np), kNaN);
  out.dq_dp.assign(static_cast<std::size_t>(nq) * np, kNaN);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> dq_dx(
      base.dq_dx.data(), nq, n);
  for (int k = 0; k < np; ++k) {
    if (!out.parameter_ok[static_cast<std::size_t>(k)]) continue;
    for (int j = 0; j < n; ++j) out.dx_dp[static_cast<std::size_t>(j) * np + k] = dx(j, k);
    for (int r = 0; r < na; ++r) out.dmu_dp[static_cast<std::size_t>(r) * np + k] = dmu(r, k);
    out.df_dp[static_cast<std::size_t>(k)] = fp(k) + mu.dot(cp.col(k));
    out.df_dp_chain[static_cast<std::size_t>(k)] = fp(k) + grad.dot(dx.col(k));
    if (nq > 0) {
      const VectorXd dq = qp.col(k) + dq_dx * dx.col(k);
      for (int r = 0; r < nq; ++r) out.dq_dp[static_cast<std::size_t>(r) * np + k] = dq(r);
    }
  }
  if (c1) one_sided_check(out, x, base.f, h_forward, h_backward, a, mu, side_plus, side_minus, dx, pp);
  return out;
}

}  // namespace heliodrone::sensitivity
