// The KKT sensitivity machinery on problems with known answers: a fleet-like separable problem
// with one coupling budget (analytic derivatives; dense Eigen and SuiteSparse KLU agree), and
// degenerate points (LICQ, strict complementarity, second order) flagged instead of solved.
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "nlp/nlp.hpp"
#include "sensitivity/kkt.hpp"

namespace heliodrone::sensitivity {
namespace {

// min sum_i w_i (x_i - a_i)^2  s.t.  sum_i x_i <= B,  -10 <= x_i <= 10, with a_0 = p[1] and
// B = p[0]; the other a_i fixed. With the budget binding: x_i = a_i - nu / (2 w_i) and
// nu = 2 (sum a - B) / sum (1 / w).
class Budget final : public nlp::NlpProblem {
 public:
  Budget(std::vector<double> w, std::vector<double> a, double budget)
      : w_(std::move(w)), a_(std::move(a)), b_(budget) {}
  int num_variables() const override { return static_cast<int>(w_.size()); }
  int num_constraints() const override { return 1; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    for (std::size_t i = 0; i < w_.size(); ++i) xl[i] = -10, xu[i] = 10;
    gl[0] = -nlp::kInfinity;
    gu[0] = b_;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = 0;
    for (std::size_t i = 0; i < w_.size(); ++i) f += w_[i] * (x[i] - a_[i]) * (x[i] - a_[i]);
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    for (std::size_t i = 0; i < w_.size(); ++i) g[i] = 2 * w_[i] * (x[i] - a_[i]);
    return true;
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = 0;
    for (double v : x) g[0] += v;
    return true;
  }
  bool constraint_jacobian(std::span<const double>, std::span<double> j) const override {
    for (auto& v : j) v = 1;
    return true;
  }
  bool has_hessian() const override { return true; }
  bool lagrangian_hessian(std::span<const double>, double s, std::span<const double>,
                          std::span<double> h) const override {
    std::fill(h.begin(), h.end(), 0.0);
    for (std::size_t i = 0; i < w_.size(); ++i) h[i * (i + 1) / 2 + i] = 2 * s * w_[i];
    return true;
  }

 private:
  std::vector<double> w_, a_;
  double b_;
};

// A ParametricNlp from a factory.
class Family final : public ParametricNlp {
 public:
  using Make = std::function<std::unique_ptr<nlp::NlpProblem>(std::span<const double>)>;
  using Outputs =
      std::function<bool(std::span<const double>, std::span<const double>, std::span<double>, std::span<double>)>;
  Family(std::vector<double> p0, Make make, int outputs = 0, Outputs q = {})
      : p0_(std::move(p0)), make_(std::move(make)), nq_(outputs), q_(std::move(q)) {}
  int num_parameters() const override { return static_cast<int>(p0_.size()); }
  std::vector<double> parameter_values() const override { return p0_; }
  std::unique_ptr<nlp::NlpProblem> at(std::span<const double> p) const override { return make_(p); }
  double parameter_step(int) const override { return 1e-4; }
  bool parameter_allowed(int, double) const override { return true; }
  int num_outputs() const override { return nq_; }
  bool outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
               std::span<double> dq) const override {
    return q_(p, x, q, dq);
  }

 private:
  std::vector<double> p0_;
  Make make_;
  int nq_;
  Outputs q_;
};

struct Fleet {
  std::vector<double> w, a;
  double budget = 0;
  double sum_inv_w = 0, nu = 0;
  std::vector<double> x;
  explicit Fleet(int n) {
    for (int i = 0; i < n; ++i) {
      w.push_back(1.0 + 0.5 * std::sin(0.7 * i) + 0.01 * i);
      a.push_back(2.0 + std::cos(1.3 * i));
    }
    double sum_a = 0;
    for (int i = 0; i < n; ++i) sum_a += a[i], sum_inv_w += 1 / w[i];
    budget = 0.8 * sum_a;  // binding
    nu = 2 * (sum_a - budget) / sum_inv_w;
    for (int i = 0; i < n; ++i) x.push_back(a[i] - nu / (2 * w[i]));
  }
  Family family() const {
    return Family(
        {budget, a[0]},
        [this](std::span<const double> p) {
          std::vector<double> aa = a;
          aa[0] = p[1];
          return std::make_unique<Budget>(w, aa, p[0]);
        },
        1,
        [](std::span<const double>, std::span<const double> x, std::span<double> q, std::span<double> dq) {
          q[0] = x[0];  // the first drone's capacity, say
          std::fill(dq.begin(), dq.end(), 0.0);
          dq[0] = 1;
          return true;
        });
  }
};

void expect_fleet_answers(const Fleet& fl, const KktSensitivity& s) {
  ASSERT_TRUE(s.validity.valid()) << s.validity.why;
  const int n = static_cast<int>(fl.w.size());
  ASSERT_EQ(s.active.size(), 1u);
  EXPECT_NEAR(s.active[0].multiplier, fl.nu, 1e-9);
  for (int i = 0; i < n; ++i) {
    const double dx_db = (1 / fl.w[i]) / fl.sum_inv_w;
    const double dx_da0 = (i == 0 ? 1.0 : 0.0) - (1 / fl.w[i]) * (1 / fl.w[0]) / fl.sum_inv_w;
    EXPECT_NEAR(s.dx_dp[static_cast<std::size_t>(i) * 2 + 0], dx_db, 1e-7) << i;
    EXPECT_NEAR(s.dx_dp[static_cast<std::size_t>(i) * 2 + 1], dx_da0, 1e-7) << i;
  }
  // Envelope: dF/dB = -nu, dF/da_0 = -2 w_0 (x_0 - a_0) (the partials of L).
  EXPECT_NEAR(s.df_dp[0], -fl.nu, 1e-7);
  EXPECT_NEAR(s.df_dp[1], -2 * fl.w[0] * (fl.x[0] - fl.a[0]), 1e-7);
  EXPECT_NEAR(s.df_dp_chain[0], s.df_dp[0], 1e-7);
  EXPECT_NEAR(s.df_dp_chain[1], s.df_dp[1], 1e-7);
  EXPECT_NEAR(s.dq_dp[0], (1 / fl.w[0]) / fl.sum_inv_w, 1e-7);
}

TEST(KktSensitivity, MatchesTheAnalyticDerivativesOfABudgetProblemDensely) {
  const Fleet fl(12);
  const Family fam = fl.family();
  const std::vector<double> lambda = {fl.nu}, zero(fl.w.size(), 0.0);
  KktOptions o;
  o.linear_solver = LinearSolver::kDense;
  const KktSensitivity s = kkt_sensitivity(fam, fl.x, lambda, zero, zero, o);
  EXPECT_EQ(s.solver_used, LinearSolver::kDense);
  expect_fleet_answers(fl, s);
}

TEST(KktSensitivity, ALargeProblemGoesToKluAndAgreesWithTheDenseSolve) {
  const Fleet fl(300);
  const Family fam = fl.family();
  const std::vector<double> lambda = {fl.nu}, zero(fl.w.size(), 0.0);
  const KktSensitivity automatic = kkt_sensitivity(fam, fl.x, lambda, zero, zero, KktOptions{});
  EXPECT_EQ(automatic.solver_used, LinearSolver::kKlu) << "KKT size " << automatic.kkt_size;
  EXPECT_EQ(automatic.kkt_size, 301);
  EXPECT_LT(automatic.kkt_nonzeros, 301 * 4);  // diagonal Hessian and one dense row: sparse
  expect_fleet_answers(fl, automatic);
  KktOptions dense;
  dense.linear_solver = LinearSolver::kDense;
  const KktSensitivity d = kkt_sensitivity(fam, fl.x, lambda, zero, zero, dense);
  ASSERT_TRUE(d.validity.valid());
  for (std::size_t k = 0; k < d.dx_dp.size(); ++k) EXPECT_NEAR(automatic.dx_dp[k], d.dx_dp[k], 1e-10) << k;
}

TEST(KktSensitivity, EstimatesMultipliersWhenTheSolverGaveNone) {
  const Fleet fl(5);
  const Family fam = fl.family();
  const KktSensitivity s = kkt_sensitivity(fam, fl.x, {}, {}, {}, KktOptions{});
  expect_fleet_answers(fl, s);
}

// One variable with rows given as (coefficient, bound) pairs c x <= bound and objective
// (x - target)^2 x curvature_sign.
class OneVariable final : public nlp::NlpProblem {
 public:
  OneVariable(double target, double curvature, std::vector<std::pair<double, double>> rows)
      : target_(target), curv_(curvature), rows_(std::move(rows)) {}
  int num_variables() const override { return 1; }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    xl[0] = -5, xu[0] = 5;
    for (std::size_t i = 0; i < rows_.size(); ++i) gl[i] = -nlp::kInfinity, gu[i] = rows_[i].second;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = curv_ * (x[0] - target_) * (x[0] - target_);
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    g[0] = 2 * curv_ * (x[0] - target_);
    return true;
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override {
    for (std::size_t i = 0; i < rows_.size(); ++i) g[i] = rows_[i].first * x[0];
    return true;
  }
  bool constraint_jacobian(std::span<const double>, std::span<double> j) const override {
    for (std::size_t i = 0; i < rows_.size(); ++i) j[i] = rows_[i].first;
    return true;
  }
  bool has_hessian() const override { return true; }
  bool lagrangian_hessian(std::span<const double>, double s, std::span<const double>,
                          std::span<double> h) const override {
    h[0] = 2 * s * curv_;
    return true;
  }

 private:
  double target_, curv_;
  std::vector<std::pair<double, double>> rows_;
};

Family one_variable(double target, double curvature, std::vector<std::pair<double, double>> rows) {
  return Family({target},
                [=](std::span<const double> p) { return std::make_unique<OneVariable>(p[0], curvature, rows); });
}

TEST(KktSensitivity, FlagsDependentActiveConstraints) {
  // x <= 1 and 2 x <= 2 both bind at x = 1: two active rows on one variable.
  const Family fam = one_variable(2.0, 1.0, {{1.0, 1.0}, {2.0, 2.0}});
  const std::vector<double> x = {1.0}, lambda = {1.0, 0.5}, z = {0.0};
  for (auto solver : {LinearSolver::kDense, LinearSolver::kKlu}) {
    KktOptions o;
    o.linear_solver = solver;
    const KktSensitivity s = kkt_sensitivity(fam, x, lambda, z, z, o);
    EXPECT_TRUE(s.validity.stationary);
    EXPECT_FALSE(s.validity.licq);
    EXPECT_FALSE(s.validity.valid());
    EXPECT_NE(s.validity.why.find("LICQ"), std::string::npos) << s.validity.why;
    EXPECT_TRUE(s.dx_dp.empty()) << "numbers printed at a degenerate point";
  }
}

TEST(KktSensitivity, FlagsAWeaklyActiveConstraint) {
  // min (x - 1)^2 s.t. x <= 1: the row binds with a zero multiplier.
  const Family fam = one_variable(1.0, 1.0, {{1.0, 1.0}});
  const std::vector<double> x = {1.0}, lambda = {0.0}, z = {0.0};
  const KktSensitivity s = kkt_sensitivity(fam, x, lambda, z, z, KktOptions{});
  EXPECT_TRUE(s.validity.licq);
  EXPECT_FALSE(s.validity.strict_complementarity);
  EXPECT_FALSE(s.validity.valid());
  EXPECT_TRUE(s.df_dp.empty());
  // Moving the target off the limit makes it a regular point with the known derivative.
  const Family inside = one_variable(0.5, 1.0, {{1.0, 1.0}});
  const std::vector<double> x2 = {0.5};
  const KktSensitivity r = kkt_sensitivity(inside, x2, lambda, z, z, KktOptions{});
  ASSERT_TRUE(r.validity.valid()) << r.validity.why;
  EXPECT_TRUE(r.active.empty());
  EXPECT_NEAR(r.dx_dp[0], 1.0, 1e-8);  // x* = target
}

TEST(KktSensitivity, FlagsAStationaryPointThatIsNotAMinimum) {
  // -(x - 0)^2 has a stationary point at 0 with nothing active: a maximum.
  const Family fam = one_variable(0.0, -1.0, {});
  const std::vector<double> x = {0.0}, z = {0.0};
  for (auto solver : {LinearSolver::kDense, LinearSolver::kKlu}) {
    KktOptions o;
    o.linear_solver = solver;
    const KktSensitivity s = kkt_sensitivity(fam, x, {}, z, z, o);
    EXPECT_TRUE(s.validity.stationary);
    EXPECT_TRUE(s.validity.licq);
    EXPECT_FALSE(s.validity.second_order) << to_string(solver);
    EXPECT_FALSE(s.validity.valid());
  }
}

TEST(KktSensitivity, FlagsAPointThatIsNotStationary) {
  const Family fam = one_variable(2.0, 1.0, {});
  const std::vector<double> x = {0.0}, z = {0.0};
  const KktSensitivity s = kkt_sensitivity(fam, x, {}, z, z, KktOptions{});
  EXPECT_FALSE(s.validity.stationary);
  EXPECT_FALSE(s.validity.valid());
}

// min (x - p)^2 + [x > 0] x^2: C1, its second derivative jumps at x = 0 (as a measured table's
// interpolant at a node). For p > 0 the optimum is x = p / 2 (dx/dp = 1/2); for p < 0, x = p
// (dx/dp = 1); at p = 0 the optimum sits on the node and has no two-sided derivative.
class Kinked final : public nlp::NlpProblem {
 public:
  explicit Kinked(double p) : p_(p) {}
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 0; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double>, std::span<double>) const override {
    xl[0] = -5, xu[0] = 5;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = (x[0] - p_) * (x[0] - p_) + (x[0] > 0 ? x[0] * x[0] : 0.0);
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    g[0] = 2 * (x[0] - p_) + (x[0] > 0 ? 2 * x[0] : 0.0);
    return true;
  }
  bool constraints(std::span<const double>, std::span<double>) const override { return true; }
  bool constraint_jacobian(std::span<const double>, std::span<double>) const override { return true; }

 private:
  double p_;
};

class KinkedFamily final : public ParametricNlp {
 public:
  explicit KinkedFamily(double p0) : p0_(p0) {}
  int num_parameters() const override { return 1; }
  std::vector<double> parameter_values() const override { return {p0_}; }
  std::unique_ptr<nlp::NlpProblem> at(std::span<const double> p) const override {
    return std::make_unique<Kinked>(p[0]);
  }
  double parameter_step(int) const override { return 1e-4; }
  bool parameter_allowed(int, double) const override { return true; }
  bool twice_differentiable() const override { return false; }

 private:
  double p0_;
};

TEST(KktSensitivity, AC1ProblemAtANodeOfItsSecondDerivativeIsFlaggedAndElsewhereSolved) {
  const std::vector<double> z = {0.0};
  // Away from the node, on either side: the known derivatives, no note.
  for (const auto& [p, slope] : {std::pair<double, double>{1.0, 0.5}, {-1.0, 1.0}}) {
    const KinkedFamily fam(p);
    const std::vector<double> x = {p > 0 ? p / 2 : p};
    const KktSensitivity s = kkt_sensitivity(fam, x, {}, z, z, KktOptions{});
    ASSERT_TRUE(s.validity.valid()) << s.validity.why;
    EXPECT_EQ(s.parameter_note[0], "") << p;
    EXPECT_NEAR(s.dx_dp[0], slope, 1e-6) << p;
  }
  // On the node: left and right derivatives 1 and 1/2; flagged, not reported as the 2/3 of the
  // averaged Hessian.
  const KinkedFamily fam(0.0);
  const std::vector<double> x = {0.0};
  const KktSensitivity s = kkt_sensitivity(fam, x, {}, z, z, KktOptions{});
  EXPECT_TRUE(s.validity.stationary);
  EXPECT_NE(s.parameter_note[0].find("one-sided derivatives differ"), std::string::npos) << s.parameter_note[0];
}

}  // namespace
}  // namespace heliodrone::sensitivity
