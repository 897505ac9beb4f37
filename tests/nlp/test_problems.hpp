#pragma once
// Small NLPs with known optima for the backend tests.

#include <cmath>
#include <stdexcept>

#include "nlp/nlp.hpp"

namespace heliodrone::nlp::testing {

// Hock-Schittkowski 71: min x1 x4 (x1 + x2 + x3) + x3 s.t. x1 x2 x3 x4 >= 25, sum x^2 = 40,
// 1 <= x <= 5; f* = 17.0140173 at (1, 4.7429994, 3.8211503, 1.3794082).
class Hs71 : public NlpProblem {
 public:
  explicit Hs71(bool with_hessian = true, double sum_squares = 40)
      : hessian_(with_hessian), sum_squares_(sum_squares) {}
  int num_variables() const override { return 4; }
  int num_constraints() const override { return 2; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    for (int j = 0; j < 4; ++j) xl[j] = 1, xu[j] = 5;
    gl[0] = 25, gu[0] = kInfinity;
    gl[1] = gu[1] = sum_squares_;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    g[0] = x[3] * (2 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
    return true;
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    return true;
  }
  bool constraint_jacobian(std::span<const double> x, std::span<double> j) const override {
    j[0] = x[1] * x[2] * x[3], j[1] = x[0] * x[2] * x[3], j[2] = x[0] * x[1] * x[3], j[3] = x[0] * x[1] * x[2];
    for (int k = 0; k < 4; ++k) j[4 + k] = 2 * x[k];
    return true;
  }
  bool has_hessian() const override { return hessian_; }
  bool lagrangian_hessian(std::span<const double> x, double s, std::span<const double> l,
                          std::span<double> h) const override {
    // Lower triangle row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
    h[0] = s * 2 * x[3] + l[1] * 2;
    h[1] = s * x[3] + l[0] * x[2] * x[3];
    h[2] = l[1] * 2;
    h[3] = s * x[3] + l[0] * x[1] * x[3];
    h[4] = l[0] * x[0] * x[3];
    h[5] = l[1] * 2;
    h[6] = s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    h[7] = s * x[0] + l[0] * x[0] * x[2];
    h[8] = s * x[0] + l[0] * x[0] * x[1];
    h[9] = l[1] * 2;
    return true;
  }

 private:
  bool hessian_;
  double sum_squares_;
};

// Rosenbrock on -2 <= x <= 0.5, -1 <= y <= 2: f* = 0.25 at (0.5, 0.25), x's upper bound active
// with multiplier 1 (df/dx = -2 (1 - x) = -1 there).
class BoundedRosenbrock : public NlpProblem {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 0; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double>, std::span<double>) const override {
    xl[0] = -2, xu[0] = 0.5, xl[1] = -1, xu[1] = 2;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    g[0] = -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]);
    g[1] = 200 * (x[1] - x[0] * x[0]);
    return true;
  }
  bool constraints(std::span<const double>, std::span<double>) const override { return true; }
  bool constraint_jacobian(std::span<const double>, std::span<double>) const override { return true; }
  bool has_hessian() const override { return true; }
  bool lagrangian_hessian(std::span<const double> x, double s, std::span<const double>,
                          std::span<double> h) const override {
    h[0] = s * (2 - 400 * (x[1] - 3 * x[0] * x[0]));
    h[1] = s * (-400 * x[0]);
    h[2] = s * 200;
    return true;
  }
};

// x + y >= 3 with 0 <= x, y <= 1: no feasible point. Objective (x - 0.2)^2 + (y - 0.3)^2.
class InfeasibleBox : public NlpProblem {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    xl[0] = xl[1] = 0, xu[0] = xu[1] = 1, gl[0] = 3, gu[0] = kInfinity;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = (x[0] - 0.2) * (x[0] - 0.2) + (x[1] - 0.3) * (x[1] - 0.3);
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    g[0] = 2 * (x[0] - 0.2), g[1] = 2 * (x[1] - 0.3);
    return true;
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = x[0] + x[1];
    return true;
  }
  bool constraint_jacobian(std::span<const double>, std::span<double> j) const override {
    j[0] = j[1] = 1;
    return true;
  }
};

// min sqrt(1 + (x - 1)^2) on [-5, 5] (f* = 1 at x = 1; Newton steps from afar overshoot far past
// the optimum) whose callbacks cannot evaluate below domain_start (return false there), or throw
// there when `throws` (a contract violation the adapters must contain).
class PartialDomain : public NlpProblem {
 public:
  explicit PartialDomain(bool throws = false, double domain_start = 0.3) : throws_(throws), start_(domain_start) {}
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 0; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double>, std::span<double>) const override {
    xl[0] = -5, xu[0] = 5;
  }
  bool objective(std::span<const double> x, double& f) const override {
    if (!defined(x[0])) return false;
    f = std::sqrt(1 + (x[0] - 1) * (x[0] - 1));
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    if (!defined(x[0])) return false;
    g[0] = (x[0] - 1) / std::sqrt(1 + (x[0] - 1) * (x[0] - 1));
    return true;
  }
  bool constraints(std::span<const double>, std::span<double>) const override { return true; }
  bool constraint_jacobian(std::span<const double>, std::span<double>) const override { return true; }
  bool has_hessian() const override { return true; }
  bool lagrangian_hessian(std::span<const double> x, double s, std::span<const double>,
                          std::span<double> h) const override {
    if (!defined(x[0])) return false;
    h[0] = s / std::pow(1 + (x[0] - 1) * (x[0] - 1), 1.5);
    return true;
  }
  int refusals() const { return refusals_; }

 private:
  bool defined(double x) const {
    if (x >= start_) return true;
    ++refusals_;
    if (throws_) throw std::domain_error("below the domain");
    return false;
  }
  bool throws_;
  double start_;
  mutable int refusals_ = 0;
};

// Shaped like the hover model: maximise t(C) = C / (a + b C)^1.5 over [c_lo, c_hi] subject to
// a + b C <= mass_limit. Unconstrained maximiser C = 2 a / b; with the limit active,
// C = (mass_limit - a) / b. The objective is scaled by 1/100 (minimise -t/100).
class HoverLike : public NlpProblem {
 public:
  HoverLike(double a, double b, double c_lo, double c_hi, double mass_limit)
      : a_(a), b_(b), lo_(c_lo), hi_(c_hi), limit_(mass_limit) {}
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 1; }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    xl[0] = lo_, xu[0] = hi_, gl[0] = -kInfinity, gu[0] = limit_;
  }
  bool objective(std::span<const double> x, double& f) const override {
    f = -x[0] / std::pow(a_ + b_ * x[0], 1.5) / 100;
    return true;
  }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    const double m = a_ + b_ * x[0];
    g[0] = -(a_ - 0.5 * b_ * x[0]) / std::pow(m, 2.5) / 100;
    return true;
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = a_ + b_ * x[0];
    return true;
  }
  bool constraint_jacobian(std::span<const double>, std::span<double> j) const override {
    j[0] = b_;
    return true;
  }

 private:
  double a_, b_, lo_, hi_, limit_;
};

}  // namespace heliodrone::nlp::testing
