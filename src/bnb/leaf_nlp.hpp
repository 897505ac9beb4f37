#pragma once
// A leaf's continuous problem under the data, motor and lipo models as an NLP: variables
// capacity [Ah] (and, for max-payload, extra payload [kg]; with min_range_km, the cruise airspeed
// [m/s]) within given bounds; rows are the
// constraint table's (model/constraints.hpp constraint_row) at the state of
// model/flight_model.hpp flight_point, so every constraint and objective of the tables is the
// same as under the thesis model. First derivatives are exact: forward-mode dual numbers through
// the mass build-up, the propulsion model's power curve (its exact dP/dT), the battery's
// per-Ah time and end voltage (their exact d/dP) and the full-throttle thrust (exact dT/dV).
// No Hessian: the solver's quasi-Newton update serves (the curves are only C1 at table nodes).
// Unlike the node relaxation (bnb/relaxation_nlp.hpp) this NLP is not convex in general: its
// local optimum is certified by bnb/leaf_solve.hpp, which uses it as the local phase.

#include <vector>

#include "../core/dual.hpp"
#include "../model/constraints.hpp"
#include "../model/flight_model.hpp"
#include "../nlp/nlp.hpp"
#include "relaxed_solve.hpp"

namespace heliodrone::bnb {

class FlightLeafNlp final : public nlp::NlpProblem {
 public:
  // Capacity in [cap_lo_mAh, cap_hi_mAh]; the payload bounds are the setup's (max-payload).
  FlightLeafNlp(const FlightLeaf& leaf, const SolveSetup& setup, double cap_lo_mAh, double cap_hi_mAh);
  // The positive constants that make the objective and the rows O(1) (from the middle of the
  // capacity range). A sensitivity study builds the problem at perturbed parameters with the
  // unperturbed problem's scales, so parameter derivatives are not mixed with scale changes.
  struct Scales {
    double objective = 1;
    ConstraintScales rows;
  };
  FlightLeafNlp(const FlightLeaf& leaf, const SolveSetup& setup, double cap_lo_mAh, double cap_hi_mAh,
                const Scales& scales);
  Scales scales() const { return {objective_scale_, scales_}; }
  // The constraint behind row i.
  Constraint row_constraint(int i) const { return rows_[static_cast<std::size_t>(i)]; }

  // Variables: capacity [Ah], then extra payload [kg] (max-payload), then cruise airspeed [m/s]
  // (min_range_km on: the range row flies at it, so the NLP chooses the speed with the capacity).
  int num_variables() const override { return 1 + (with_payload_ ? 1 : 0) + (with_speed_ ? 1 : 0); }
  int payload_index() const { return with_payload_ ? 1 : -1; }
  int speed_index() const { return with_speed_ ? (with_payload_ ? 2 : 1) : -1; }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void bounds(std::span<double> x_lower, std::span<double> x_upper, std::span<double> g_lower,
              std::span<double> g_upper) const override;
  bool objective(std::span<const double> x, double& f) const override;
  bool objective_gradient(std::span<const double> x, std::span<double> gradient) const override;
  bool constraints(std::span<const double> x, std::span<double> g) const override;
  bool constraint_jacobian(std::span<const double> x, std::span<double> jacobian) const override;
  std::string constraint_name(int i) const override;
  std::string variable_name(int i) const override {
    return i == 0 ? "capacity" : i == speed_index() ? "cruise speed" : "extra payload";
  }

  // A start point: the middle of the capacity range (and the lower payload bound).
  std::vector<double> default_start() const;

 private:
  using D = Dual<3>;
  bool eval(std::span<const double> x, D* f, std::vector<D>* g) const;

  const FlightLeaf& leaf_;
  SolveSetup setup_;
  bool with_payload_ = false, with_speed_ = false;
  double cap_lo_ah_ = 0, cap_hi_ah_ = 0;
  double objective_scale_ = 1;
  ConstraintScales scales_;
  std::vector<Constraint> rows_;
};

}  // namespace heliodrone::bnb
