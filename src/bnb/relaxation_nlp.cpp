#include "bnb/relaxation_nlp.hpp"

#include <algorithm>
#include <cmath>

namespace heliodrone::bnb {

RelaxationNlp::RelaxationNlp(const DesignProperties<double>& props, const SolveSetup& setup,
                             const PhysicsConstants& constants)
    : props_(props), setup_(setup), constants_(constants) {
  with_payload_ = setup.objective == DesignObjective::kMaxPayload;
  cap_lo_ah_ = setup.capacity_min_mAh / 1000.0;
  cap_hi_ah_ = std::isfinite(setup.capacity_max_mAh) ? setup.capacity_max_mAh / 1000.0 : 1e4;
  // Scales from the middle of the range, so rows and objective are O(1).
  const double mid = 500.0 * (cap_lo_ah_ + cap_hi_ah_);
  const auto s = state_at(props_, setup_, constants_, mid, 0.0);
  scales_.mass_kg = std::max(1e-3, s.auw_kg);
  scales_.current_a = std::max(1e-3, s.battery_current_a);
  scales_.cost_usd = std::max(1e-3, s.cost_usd);
  objective_scale_ = std::max(1e-6, std::abs(objective_value(setup.objective, props_, s)));
  // The rows append_constraint_rows gives, in its order: the take-off, wind and range
  // constraints have no row here (their state is the flight model's; a relaxation without them
  // still bounds). Counting them made every node NLP of such a problem fail on the row count.
  for (const auto& d : constraint_table()) {
    if (setup_.limits.on(d.id) && applies(d.id, props_) && d.id != Constraint::kCellVoltage &&
        !needs_flight_state(d.id)) {
      rows_.push_back(d.id);
    }
  }
}

RelaxationNlp::RelaxationNlp(const DesignProperties<double>& props, const SolveSetup& setup,
                             const PhysicsConstants& constants, const Scales& scales)
    : RelaxationNlp(props, setup, constants) {
  objective_scale_ = scales.objective;
  scales_ = scales.rows;
}

void RelaxationNlp::bounds(std::span<double> x_lower, std::span<double> x_upper, std::span<double> g_lower,
                           std::span<double> g_upper) const {
  x_lower[0] = cap_lo_ah_;
  x_upper[0] = cap_hi_ah_;
  if (with_payload_) {
    x_lower[1] = setup_.extra_payload_min_kg;
    x_upper[1] = setup_.extra_payload_max_kg;
  }
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    g_lower[i] = -nlp::kInfinity;
    g_upper[i] = 0.0;
  }
}

template <class S>
bool RelaxationNlp::eval(std::span<const double> x, S* f, std::vector<S>* g) const {
  const S cap_mAh = S::variable(x[0], 0) * 1000.0;
  const S payload = with_payload_ ? S::variable(x[1], 1) : S(0.0);
  if (!(cap_mAh.v > 0) || !std::isfinite(cap_mAh.v)) return false;
  DesignProperties<S> p;
  p.mass_fixed_kg = props_.mass_fixed_kg;
  p.rotors = props_.rotors;
  p.disk_area_m2 = props_.disk_area_m2;
  p.voltage_v = props_.voltage_v;
  p.max_thrust_per_rotor_n = props_.max_thrust_per_rotor_n;
  p.motor_max_current_a = props_.motor_max_current_a;
  p.esc_max_current_a = props_.esc_max_current_a;
  p.battery_intercept_kg = props_.battery_intercept_kg;
  p.battery_slope_kg_per_mAh = props_.battery_slope_kg_per_mAh;
  p.battery_max_discharge_c = props_.battery_max_discharge_c;
  p.device_payload_kg = props_.device_payload_kg;
  p.cost_fixed_usd = props_.cost_fixed_usd;
  p.battery_usd_per_mAh = props_.battery_usd_per_mAh;
  p.gust_drag_n = props_.gust_drag_n;
  const auto s = design_state<S>(p, cap_mAh, payload, constants_, setup_.limits.thrust_factor_2to1());
  if (!(s.auw_kg.v > 0)) return false;
  if (f) *f = minimised_objective(setup_.objective, p, s, objective_scale_);
  if (g) {
    g->clear();
    append_constraint_rows<S>(p, s, setup_.limits, scales_, *g, nullptr);
  }
  return true;
}

bool RelaxationNlp::objective(std::span<const double> x, double& f) const {
  D v;
  if (!eval<D>(x, &v, nullptr)) return false;
  f = v.v;
  return std::isfinite(f);
}

bool RelaxationNlp::objective_gradient(std::span<const double> x, std::span<double> gradient) const {
  D v;
  if (!eval<D>(x, &v, nullptr)) return false;
  for (int i = 0; i < num_variables(); ++i) gradient[static_cast<std::size_t>(i)] = v.d[static_cast<std::size_t>(i)];
  return true;
}

bool RelaxationNlp::constraints(std::span<const double> x, std::span<double> g) const {
  std::vector<D> rows;
  if (!eval<D>(x, nullptr, &rows) || rows.size() != rows_.size()) return false;
  for (std::size_t i = 0; i < rows.size(); ++i) g[i] = rows[i].v;
  return true;
}

bool RelaxationNlp::constraint_jacobian(std::span<const double> x, std::span<double> jacobian) const {
  std::vector<D> rows;
  if (!eval<D>(x, nullptr, &rows) || rows.size() != rows_.size()) return false;
  const auto n = static_cast<std::size_t>(num_variables());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < n; ++j) jacobian[i * n + j] = rows[i].d[j];
  }
  return true;
}

bool RelaxationNlp::lagrangian_hessian(std::span<const double> x, double sigma, std::span<const double> lambda,
                                       std::span<double> hessian_lower) const {
  D2 f;
  std::vector<D2> rows;
  if (!eval(x, &f, &rows) || rows.size() != rows_.size() || lambda.size() != rows.size()) return false;
  // Dual2<2>'s lower triangle (00, 10, 11) is the layout asked for; n = 1 takes its first entry.
  const auto size = static_cast<std::size_t>(num_variables() * (num_variables() + 1) / 2);
  for (std::size_t k = 0; k < size; ++k) {
    double value = sigma * f.h[k];
    for (std::size_t i = 0; i < rows.size(); ++i) value += lambda[i] * rows[i].h[k];
    hessian_lower[k] = value;
  }
  return true;
}

std::string RelaxationNlp::constraint_name(int i) const { return to_string(rows_[static_cast<std::size_t>(i)]); }

double RelaxationNlp::objective_in_units(std::span<const double> x) const {
  const double payload = with_payload_ ? x[1] : 0.0;
  return objective_value(setup_.objective, props_, state_at(props_, setup_, constants_, x[0] * 1000.0, payload));
}

std::vector<double> RelaxationNlp::default_start() const {
  std::vector<double> x{0.5 * (cap_lo_ah_ + cap_hi_ah_)};
  if (with_payload_) x.push_back(setup_.extra_payload_min_kg);
  return x;
}

std::vector<double> RelaxationNlp::start_at(const RelaxedSolution& exact) const {
  std::vector<double> x{exact.capacity_mAh / 1000.0};
  if (with_payload_) x.push_back(exact.extra_payload_kg);
  return x;
}

}  // namespace heliodrone::bnb
