#include "bnb/leaf_nlp.hpp"

#include <algorithm>
#include <cmath>

namespace heliodrone::bnb {

FlightLeafNlp::FlightLeafNlp(const FlightLeaf& leaf, const SolveSetup& setup, double cap_lo_mAh, double cap_hi_mAh,
                             const Scales& scales)
    : FlightLeafNlp(leaf, setup, cap_lo_mAh, cap_hi_mAh) {
  objective_scale_ = scales.objective;
  scales_ = scales.rows;
}

FlightLeafNlp::FlightLeafNlp(const FlightLeaf& leaf, const SolveSetup& setup, double cap_lo_mAh, double cap_hi_mAh)
    : leaf_(leaf), setup_(setup) {
  with_payload_ = setup.objective == DesignObjective::kMaxPayload;
  with_speed_ = leaf.cruise && leaf.cruise_speed_max_m_s > std::max(leaf.cruise_speed_min_m_s, leaf.headwind_m_s);
  cap_lo_ah_ = cap_lo_mAh / 1000.0;
  cap_hi_ah_ = cap_hi_mAh / 1000.0;
  // Scales from the middle of the range (rows and objective O(1)); a point the models cannot
  // evaluate leaves the unit scales.
  const auto s = flight_point<double>(leaf_, 500.0 * (cap_lo_ah_ + cap_hi_ah_), setup_.extra_payload_min_kg);
  if (s.ok) {
    scales_.mass_kg = std::max(1e-3, s.state.auw_kg);
    scales_.current_a = std::max(1e-3, s.state.battery_current_a);
    scales_.cost_usd = std::max(1e-3, s.state.cost_usd);
    objective_scale_ = std::max(1e-6, std::abs(objective_value(setup_.objective, s.props, s.state)));
  }
  DesignProperties<double> p = leaf_.props;
  p.max_thrust_per_rotor_n = s.ok ? s.props.max_thrust_per_rotor_n : kUnlimited;
  if (leaf_.fixed_max_thrust_n) p.max_thrust_per_rotor_n = *leaf_.fixed_max_thrust_n;
  for (const auto& d : constraint_table()) {
    if (setup_.limits.on(d.id) && applies(d.id, p) && d.id != Constraint::kCellVoltage) rows_.push_back(d.id);
  }
}

void FlightLeafNlp::bounds(std::span<double> x_lower, std::span<double> x_upper, std::span<double> g_lower,
                           std::span<double> g_upper) const {
  x_lower[0] = cap_lo_ah_;
  x_upper[0] = cap_hi_ah_;
  if (with_payload_) {
    x_lower[1] = setup_.extra_payload_min_kg;
    x_upper[1] = setup_.extra_payload_max_kg;
  }
  if (with_speed_) {
    const auto k = static_cast<std::size_t>(speed_index());
    x_lower[k] = std::max(leaf_.cruise_speed_min_m_s, leaf_.headwind_m_s);
    x_upper[k] = leaf_.cruise_speed_max_m_s;
  }
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    g_lower[i] = -nlp::kInfinity;
    g_upper[i] = 0.0;
  }
}

bool FlightLeafNlp::eval(std::span<const double> x, D* f, std::vector<D>* g) const {
  const D cap_mAh = D::variable(x[0], 0) * 1000.0;
  const D payload = with_payload_ ? D::variable(x[1], 1) : D(0.0);
  if (!(cap_mAh.v > 0) || !std::isfinite(cap_mAh.v)) return false;
  const D speed = with_speed_ ? D::variable(x[static_cast<std::size_t>(speed_index())], speed_index()) : D(0.0);
  const auto pt = flight_point<D>(leaf_, cap_mAh, payload, with_speed_ ? &speed : nullptr);
  if (!pt.ok) return false;
  if (f) *f = minimised_objective(setup_.objective, pt.props, pt.state, objective_scale_);
  if (g) {
    g->clear();
    for (Constraint c : rows_) g->push_back(constraint_row<D>(c, pt.props, pt.state, setup_.limits.limit(c), scales_));
  }
  return true;
}

bool FlightLeafNlp::objective(std::span<const double> x, double& f) const {
  D v;
  if (!eval(x, &v, nullptr)) return false;
  f = v.v;
  return std::isfinite(f);
}

bool FlightLeafNlp::objective_gradient(std::span<const double> x, std::span<double> gradient) const {
  D v;
  if (!eval(x, &v, nullptr)) return false;
  for (int i = 0; i < num_variables(); ++i) gradient[static_cast<std::size_t>(i)] = v.d[static_cast<std::size_t>(i)];
  return true;
}

bool FlightLeafNlp::constraints(std::span<const double> x, std::span<double> g) const {
  std::vector<D> rows;
  if (!eval(x, nullptr, &rows)) return false;
  for (std::size_t i = 0; i < rows.size(); ++i) g[i] = rows[i].v;
  return true;
}

bool FlightLeafNlp::constraint_jacobian(std::span<const double> x, std::span<double> jacobian) const {
  std::vector<D> rows;
  if (!eval(x, nullptr, &rows)) return false;
  const auto n = static_cast<std::size_t>(num_variables());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < n; ++j) jacobian[i * n + j] = rows[i].d[j];
  }
  return true;
}

std::string FlightLeafNlp::constraint_name(int i) const { return to_string(rows_[static_cast<std::size_t>(i)]); }

std::vector<double> FlightLeafNlp::default_start() const {
  std::vector<double> x{0.5 * (cap_lo_ah_ + cap_hi_ah_)};
  if (with_payload_) x.push_back(setup_.extra_payload_min_kg);
  if (with_speed_) {
    // The best-range speed at the middle capacity's mass.
    const auto& p = leaf_.props;
    const double mass = p.mass_fixed_kg + p.battery_intercept_kg + p.battery_slope_kg_per_mAh * 1000.0 * x[0] +
                        (with_payload_ ? x[1] : 0.0);
    const auto best = cruise_range(leaf_, mass);
    const double lo = std::max(leaf_.cruise_speed_min_m_s, leaf_.headwind_m_s);
    x.push_back(best.ok ? best.speed_m_s : 0.5 * (lo + leaf_.cruise_speed_max_m_s));
  }
  return x;
}

}  // namespace heliodrone::bnb
