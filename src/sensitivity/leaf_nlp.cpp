#include "sensitivity/leaf_nlp.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/dual.hpp"
#include "model/flight_model.hpp"
#include "model/objectives.hpp"

namespace heliodrone::sensitivity {
namespace {

using D = Dual<2>;

}  // namespace

LeafNlp::LeafNlp(const bnb::Problem& problem, const bnb::Leaf& leaf, std::vector<std::string> paths,
                 std::vector<double> steps)
    : StudyLeafNlp(problem, leaf, std::move(paths), std::move(steps)) {
  for (const auto& path : paths_) {
    const auto v = get_parameter(base_, path);
    if (!v || !std::isfinite(*v)) {
      throw_input_error(SourcePos{"", 0, 0, path}, fmt::format("'{}' has no value in this problem", path));
    }
    p0_.push_back(*v);
  }
  DesignProperties<double> props;
  if (!work_.leaf_properties(leaf_, props)) {
    throw_input_error(SourcePos{}, "the leaf's items cannot fly together (cell count)");
  }
  bnb::SolveSetup setup = work_.leaf_setup(leaf_);
  setup.capacity_step_mAh = 0;
  nlp0_ = std::make_unique<bnb::RelaxationNlp>(props, setup, work_.constants());
  scales_ = nlp0_->scales();
}

bool LeafNlp::state_at(std::span<const double> p, DesignProperties<double>& props, bnb::SolveSetup& setup,
                       PhysicsConstants& constants) const {
  DesignParameters params = base_;
  // Only the parameters that differ from p0: key paths may overlap (altitude and temperature
  // both set the density; required_flight_time_min is min_flight_time_min's limit), and setting
  // one at p0 would undo a perturbation of the other.
  for (std::size_t k = 0; k < paths_.size(); ++k) {
    if (p[k] != p0_[k] && !set_parameter(params, paths_[k], p[k]).empty()) return false;
  }
  if (!work_.set_parameters(params)) return false;
  if (!work_.leaf_properties(leaf_, props)) return false;
  setup = work_.leaf_setup(leaf_);
  setup.capacity_step_mAh = 0;
  constants = work_.constants();
  return true;
}

StudyLeafNlp::StudyLeafNlp(const bnb::Problem& problem, const bnb::Leaf& leaf, std::vector<std::string> paths,
                           std::vector<double> steps)
    : work_(problem), base_(problem.parameters()), leaf_(leaf), paths_(std::move(paths)), steps_(std::move(steps)) {}

bool StudyLeafNlp::parameter_allowed(int k, double value) const {
  DesignParameters params = base_;
  return set_parameter(params, paths_[static_cast<std::size_t>(k)], value).empty() && validate(params).empty();
}

std::unique_ptr<nlp::NlpProblem> LeafNlp::at(std::span<const double> p) const {
  DesignProperties<double> props;
  bnb::SolveSetup setup;
  PhysicsConstants constants;
  if (!state_at(p, props, setup, constants)) return nullptr;
  auto nlp = std::make_unique<bnb::RelaxationNlp>(props, setup, constants, scales_);
  if (nlp->num_constraints() != nlp0_->num_constraints()) return nullptr;  // a rating appeared or vanished
  return nlp;
}

bool LeafNlp::outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
                      std::span<double> dq_dx) const {
  DesignProperties<double> props;
  bnb::SolveSetup setup;
  PhysicsConstants constants;
  if (!state_at(p, props, setup, constants)) return false;
  const int n = nlp0_->num_variables();
  const D cap_mAh = D::variable(x[0], 0) * 1000.0;
  const D payload = n > 1 ? D::variable(x[1], 1) : D(0.0);
  const auto dp = detail::promote<D>(props);
  const auto s = design_state<D>(dp, cap_mAh, payload, constants, setup.limits.thrust_factor_2to1());
  const D values[kNumOutputs] = {objective_value(setup.objective, dp, s), cap_mAh, s.auw_kg * 1000.0,
                                 s.battery_current_a * dp.voltage_v};
  for (int r = 0; r < kNumOutputs; ++r) {
    q[static_cast<std::size_t>(r)] = values[r].v;
    for (int j = 0; j < n; ++j) dq_dx[static_cast<std::size_t>(r * n + j)] = values[r].d[static_cast<std::size_t>(j)];
  }
  return std::isfinite(q[0]);
}

std::optional<std::vector<double>> LeafNlp::exact_solution() const {
  DesignProperties<double> props;
  bnb::SolveSetup setup;
  PhysicsConstants constants;
  if (!state_at(p0_, props, setup, constants)) return std::nullopt;
  const bnb::RelaxedSolution r = bnb::relaxed_solve(props, setup, constants);
  if (!r.feasible) return std::nullopt;
  return nlp0_->start_at(r);
}

}  // namespace heliodrone::sensitivity
