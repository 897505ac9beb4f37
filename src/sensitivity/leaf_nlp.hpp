#pragma once
// The optimal leaf's continuous problem as a parametric NLP (sensitivity/kkt.hpp): the
// branch-and-bound's node NLP (bnb/relaxation_nlp.hpp) at the leaf's exact properties, with the
// capacity continuous (a formulation's capacity step is a grid over the same problem; the
// stepped optimum is piecewise constant in capacity, so derivatives are those of the continuous
// optimum at the same catalogue choice), as a function of formulation key paths
// (model/parameters.hpp). At each parameter vector the built problem is re-parameterised
// (bnb::Problem::set_parameters, no catalogue access) and the leaf's properties read again, so
// every way a parameter enters (derated thrust, voltages, masses, limits, the 2:1 point, ISA
// density from altitude and temperature) is followed; the NLP keeps the scaling of p0.
//
// Outputs (their derivatives are reported): the objective in its units, capacity [mAh], all-up
// mass [g], hover power drawn from the battery [W].

#include <optional>
#include <string>
#include <vector>

#include "../bnb/problem.hpp"
#include "../bnb/relaxation_nlp.hpp"
#include "kkt.hpp"

namespace heliodrone::sensitivity {

// What the study needs of an optimal leaf's continuous problem, whichever models it flies:
// the thesis's closed form (LeafNlp, below) or the data / motor / lipo models
// (sensitivity/flight_leaf_nlp.hpp).
class StudyLeafNlp : public ParametricNlp {
 public:
  enum Output { kObjective = 0, kCapacity = 1, kAuw = 2, kHoverPower = 3 };
  static constexpr int kNumOutputs = 4;
  int num_outputs() const override { return kNumOutputs; }
  // The parameters: key paths of the problem's parameters, their central-difference steps.
  int num_parameters() const override { return static_cast<int>(paths_.size()); }
  std::vector<double> parameter_values() const override { return p0_; }
  double parameter_step(int k) const override { return steps_[static_cast<std::size_t>(k)]; }
  bool parameter_allowed(int k, double value) const override;
  const std::vector<std::string>& paths() const { return paths_; }
  // The NLP at p0 (its row order names the constraints).
  virtual const nlp::NlpProblem& problem() const = 0;
  // What its objective is divided by (minimised_objective's scale).
  virtual double objective_scale() const = 0;
  // The leaf's optimum as a start point (capacity in Ah, extra payload), or nullopt when the
  // leaf has no feasible capacity.
  virtual std::optional<std::vector<double>> exact_solution() const = 0;
  // How exact_solution() was found, for the report.
  virtual std::string solution_method() const = 0;

 protected:
  StudyLeafNlp(const bnb::Problem& problem, const bnb::Leaf& leaf, std::vector<std::string> paths,
               std::vector<double> steps);

  mutable bnb::Problem work_;  // re-parameterised per evaluation
  DesignParameters base_;
  bnb::Leaf leaf_;
  std::vector<std::string> paths_;
  std::vector<double> steps_, p0_;
};

class LeafNlp final : public StudyLeafNlp {
 public:
  // `paths` are key paths whose values the problem's parameters hold (get_parameter); `steps`
  // their central-difference steps. Throws HeliodroneError (kInvalidInput) when the leaf's items
  // cannot fly together or a path names no parameter.
  LeafNlp(const bnb::Problem& problem, const bnb::Leaf& leaf, std::vector<std::string> paths,
          std::vector<double> steps);

  std::unique_ptr<nlp::NlpProblem> at(std::span<const double> p) const override;
  bool outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
               std::span<double> dq_dx) const override;

  // The node NLP at p0 (its row order names the constraints: row_constraint).
  const bnb::RelaxationNlp& nlp() const { return *nlp0_; }
  const nlp::NlpProblem& problem() const override { return *nlp0_; }
  double objective_scale() const override { return scales_.objective; }
  // Its exact solution (bracketing, capacity continuous).
  std::optional<std::vector<double>> exact_solution() const override;
  std::string solution_method() const override { return "closed form (bracketing)"; }

 private:
  // The leaf's properties and continuous setup at p; false when p cannot be set.
  bool state_at(std::span<const double> p, DesignProperties<double>& props, bnb::SolveSetup& setup,
                PhysicsConstants& constants) const;

  std::unique_ptr<bnb::RelaxationNlp> nlp0_;
  bnb::RelaxationNlp::Scales scales_;
};

}  // namespace heliodrone::sensitivity
