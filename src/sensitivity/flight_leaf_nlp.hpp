#pragma once
// The optimal leaf's continuous problem under the data, motor and lipo models as a
// parametric NLP (sensitivity/kkt.hpp): the problem bnb/leaf_solve.hpp certifies, i.e. the leaf
// NLP of bnb/leaf_nlp.hpp (rows of the constraint table at model/flight_model.hpp's
// flight_point), with the capacity continuous, as a function of formulation key paths.
//
// Derivatives in x are exact: flight_point is flown with dual numbers through the mass build-up,
// the propulsion model's power curve, the pack's per-Ah time and end voltage and the
// full-throttle thrust. The Hessian the KKT system needs is central differences of those exact
// gradients (the models give first derivatives only), and derivatives in p are central
// differences at re-parameterised problems, as for the thesis leaf (sensitivity/leaf_nlp.hpp):
// at each parameter vector the built problem is re-set (bnb::Problem::set_parameters, no
// catalogue access) and the leaf re-derived, so densities, voltages, packs, extra power and
// limits follow; the NLP keeps the scaling of p0.
//
// Smoothness: a measured table is a monotone cubic (PCHIP) interpolant, C1 only, so the power
// curve's second derivative jumps at each table node; the lipo pack's time is only C0 where the
// stop changes from the depth of discharge to the loaded cut-off. twice_differentiable() is
// false, so kkt_sensitivity compares one-sided second differences and flags a parameter whose
// derivatives differ on the two sides (parameter_note) instead of averaging across the node.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../bnb/leaf_nlp.hpp"
#include "../bnb/problem.hpp"
#include "leaf_nlp.hpp"

namespace heliodrone::sensitivity {

class FlightLeafParametricNlp final : public StudyLeafNlp {
 public:
  // As LeafNlp's: `paths` are key paths the problem's parameters hold, `steps` their
  // central-difference steps. Throws HeliodroneError (kInvalidInput) when the leaf's items cannot
  // fly together or a path names no parameter.
  FlightLeafParametricNlp(const bnb::Problem& problem, const bnb::Leaf& leaf, std::vector<std::string> paths,
                          std::vector<double> steps);
  ~FlightLeafParametricNlp() override;

  std::unique_ptr<nlp::NlpProblem> at(std::span<const double> p) const override;
  bool twice_differentiable() const override { return false; }
  bool outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
               std::span<double> dq_dx) const override;

  const nlp::NlpProblem& problem() const override;
  double objective_scale() const override { return scales_.objective; }
  // The certified leaf solve (bnb/leaf_solve.hpp, capacity continuous, relative gap 1e-7),
  // polished by NLopt's SLSQP from its point (kept only when no worse and feasible).
  std::optional<std::vector<double>> exact_solution() const override;
  std::string solution_method() const override { return method_; }

 private:
  class Owned;  // an NLP with the leaf (and the propulsion model) it flies
  std::unique_ptr<Owned> make(std::span<const double> p, const bnb::FlightLeafNlp::Scales* scales) const;

  std::unique_ptr<Owned> nlp0_;
  bnb::FlightLeafNlp::Scales scales_;
  mutable std::string method_;
};

}  // namespace heliodrone::sensitivity
