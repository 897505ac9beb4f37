#pragma once
// The continuous NLP left at a node once every catalogue property sits at its optimistic end:
// variables capacity [Ah] (and, for max-payload, extra payload [kg]); constraints are the
// constraint table's rows in convex form (model/constraints.hpp constraint_row), so a local
// solver's optimum is the global one (the flight-time objective is unimodal in capacity).
// Exact first derivatives by forward-mode dual numbers, exact Hessian of the Lagrangian by
// second-order ones (bnb/dual2.hpp): Ipopt then needs no quasi-Newton update, whose low-rank
// correction costs several extra MUMPS solves per iteration.

#include <vector>

#include "../core/dual2.hpp"
#include "../model/constraints.hpp"
#include "../model/design_model.hpp"
#include "../nlp/nlp.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone::bnb {

class RelaxationNlp final : public nlp::NlpProblem {
 public:
  RelaxationNlp(const DesignProperties<double>& props, const SolveSetup& setup, const PhysicsConstants& constants);
  // The positive constants that make the objective and the rows O(1) (from the middle of the
  // capacity range). A sensitivity study builds the problem at perturbed parameters with the
  // unperturbed problem's scales, so parameter derivatives are not mixed with scale changes.
  struct Scales {
    double objective = 1;
    ConstraintScales rows;
  };
  RelaxationNlp(const DesignProperties<double>& props, const SolveSetup& setup, const PhysicsConstants& constants,
                const Scales& scales);
  Scales scales() const { return {objective_scale_, scales_}; }
  // The constraint behind row i.
  Constraint row_constraint(int i) const { return rows_[static_cast<std::size_t>(i)]; }

  int num_variables() const override { return with_payload_ ? 2 : 1; }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void bounds(std::span<double> x_lower, std::span<double> x_upper, std::span<double> g_lower,
              std::span<double> g_upper) const override;
  bool objective(std::span<const double> x, double& f) const override;
  bool objective_gradient(std::span<const double> x, std::span<double> gradient) const override;
  bool constraints(std::span<const double> x, std::span<double> g) const override;
  bool constraint_jacobian(std::span<const double> x, std::span<double> jacobian) const override;
  bool has_hessian() const override { return true; }
  bool lagrangian_hessian(std::span<const double> x, double sigma, std::span<const double> lambda,
                          std::span<double> hessian_lower) const override;
  std::string constraint_name(int i) const override;
  std::string variable_name(int i) const override { return i == 0 ? "capacity" : "extra payload"; }

  // The objective in its own units (min, kg, USD) at a solution x.
  double objective_in_units(std::span<const double> x) const;
  // A start point: the middle of the capacity range (and no extra payload).
  std::vector<double> default_start() const;
  // The exact solution of relaxed_solve() as a start point (capacity in Ah, extra payload).
  std::vector<double> start_at(const RelaxedSolution& exact) const;
  double capacity_lower_ah() const { return cap_lo_ah_; }
  double capacity_upper_ah() const { return cap_hi_ah_; }

 private:
  using D = Dual<2>;
  using D2 = Dual2<2>;
  // S: Dual<2> (gradients) or Dual2<2> (Hessians); variable 1 is the extra payload.
  template <class S>
  bool eval(std::span<const double> x, S* f, std::vector<S>* g) const;

  DesignProperties<double> props_;
  SolveSetup setup_;
  PhysicsConstants constants_;
  bool with_payload_ = false;
  double cap_lo_ah_ = 0, cap_hi_ah_ = 0;
  double objective_scale_ = 1;
  ConstraintScales scales_;
  std::vector<Constraint> rows_;  // the enabled, applicable constraints, one row each
};

}  // namespace heliodrone::bnb
