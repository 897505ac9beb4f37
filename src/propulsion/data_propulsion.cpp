#include "propulsion/data_propulsion.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "physics/rotor.hpp"

namespace heliodrone {

Expected<DataPropulsion> DataPropulsion::from_combination(const Combination& combination, double battery_voltage_v,
                                                          const PhysicsConstants& constants,
                                                          std::optional<PropellerGeometry> geometry) {
  auto fail = [&](const std::string& message) {
    return Error{ErrorCode::kInvalidInput, fmt::format("combination {}: {}", combination.id, message), {}};
  };
  if (!(battery_voltage_v > 0)) return fail("battery voltage must be positive");
  if (!(combination.voltage_v > 0)) return fail("test voltage must be positive");

  // Points of positive thrust, in throttle order (idle rows carry no information on hover).
  std::vector<ThrustPoint> points;
  for (const auto& p : combination.points) {
    if (p.thrust_g > 0) points.push_back(p);
  }
  std::stable_sort(points.begin(), points.end(),
                   [](const ThrustPoint& a, const ThrustPoint& b) { return a.throttle_pct < b.throttle_pct; });

  for (std::size_t i = 1; i < points.size(); ++i) {
    if (!(points[i].thrust_g > points[i - 1].thrust_g)) {
      return fail(fmt::format("thrust must rise with throttle, but {} g at {} % follows {} g at {} %",
                              points[i].thrust_g, points[i].throttle_pct, points[i - 1].thrust_g,
                              points[i - 1].throttle_pct));
    }
  }
  const double n_per_g = constants.gravity_m_s2 / 1000.0;
  std::vector<double> thrust, power, current, rpm, torque;
  bool all_current = true, all_rpm = true, all_torque = true;
  for (const auto& p : points) {
    if (!(p.power_w > 0))
      return fail(fmt::format("power {} W at {} % throttle must be positive", p.power_w, p.throttle_pct));
    thrust.push_back(p.thrust_g * n_per_g);
    power.push_back(p.power_w);
    all_current = all_current && p.current_a && *p.current_a > 0;
    all_rpm = all_rpm && p.rpm && *p.rpm > 0;
    all_torque = all_torque && p.torque_nm && *p.torque_nm > 0;
  }
  for (const auto& p : points) {
    current.push_back(all_current ? *p.current_a : p.power_w / combination.voltage_v);
    if (all_rpm) rpm.push_back(*p.rpm);
    if (all_torque) torque.push_back(*p.torque_nm);
  }
  constexpr auto kLog = MonotoneCurve::Space::kLogLog;
  auto power_curve = MonotoneCurve::fit(thrust, power, kLog);
  if (!power_curve) return fail(power_curve.error().message);
  auto current_curve = MonotoneCurve::fit(thrust, current, kLog);
  if (!current_curve) return fail(current_curve.error().message);

  DataPropulsion d;
  d.id_ = combination.id;
  d.current_scale_ = combination.voltage_v / battery_voltage_v;
  d.test_voltage_v_ = combination.voltage_v;
  d.battery_voltage_v_ = battery_voltage_v;
  if (combination.max_thrust_g > 0) d.max_thrust_n_ = combination.max_thrust_g * n_per_g;
  d.power_ = std::move(*power_curve);
  d.current_ = std::move(*current_curve);
  if (all_rpm) {
    auto c = MonotoneCurve::fit(thrust, rpm, kLog);
    if (!c) return fail(c.error().message);
    d.rpm_ = std::move(*c);
  }
  if (all_torque) {
    auto c = MonotoneCurve::fit(thrust, torque, kLog);
    if (!c) return fail(c.error().message);
    d.torque_ = std::move(*c);
  }
  d.geometry_ = geometry;
  d.constants_ = constants;
  return d;
}

Expected<RotorOperatingPoint> DataPropulsion::at_thrust(double thrust_n) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  // A relative hair of slack so the last data point itself, after unit round trips, is inside.
  if (thrust_n > max_data_thrust_n() * (1 + 1e-12)) {
    const double g_per_n = 1000.0 / constants_.gravity_m_s2;
    return Error{ErrorCode::kInfeasible,
                 fmt::format("combination {}: {:.0f} g of thrust per rotor is beyond the manufacturer's data "
                             "(up to {:.0f} g)",
                             id_, thrust_n * g_per_n, max_data_thrust_n() * g_per_n),
                 {}};
  }
  RotorOperatingPoint p;
  p.thrust_n = thrust_n;
  p.electrical_power_w = power_(thrust_n);
  p.current_a = current_(thrust_n) * current_scale_;
  if (rpm_) {
    p.rpm = (*rpm_)(thrust_n);
  } else if (geometry_) {
    p.rpm = blade_element_hover(thrust_n, geometry_->diameter_m, geometry_->pitch_m, constants_).rpm;
  }
  if (torque_) {
    p.torque_nm = (*torque_)(thrust_n);
  } else if (geometry_) {
    p.torque_nm = hover_torque_nm(thrust_n, geometry_->diameter_m, geometry_->pitch_m, constants_);
  }
  return p;
}

void DataPropulsion::set_outside_model(const MotorPropellerModel& model) { outside_ = model; }

Expected<RotorPower> DataPropulsion::power_at(double thrust_n, const AirAndSupply& where) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  const double rho0 = constants_.air_density_kg_m3;
  const double rho = where.air_density_kg_m3;
  if (!(rho > 0)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("air density {} kg/m^3 must be positive", rho), {}};
  }
  const double bus_v = where.bus_voltage_v > 0 ? where.bus_voltage_v : battery_voltage_v_;
  const auto max = max_thrust_at({rho, bus_v});
  const double limit_n = max ? max->thrust_n : max_data_thrust_n() * rho / rho0;
  if (thrust_n > limit_n * (1 + 1e-12)) {
    const double g_per_n = 1000.0 / constants_.gravity_m_s2;
    return Error{ErrorCode::kInfeasible,
                 fmt::format("combination {}: {:.0f} g of thrust per rotor is beyond its full-throttle thrust "
                             "({:.0f} g at {:.1f} V, {:.3f} kg/m^3)",
                             id_, thrust_n * g_per_n, limit_n * g_per_n, bus_v, rho),
                 {}};
  }
  return power_curve_at(thrust_n, where);
}

Expected<RotorPower> DataPropulsion::power_curve_at(double thrust_n, const AirAndSupply& where) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  const double rho0 = constants_.air_density_kg_m3;
  const double rho = where.air_density_kg_m3;
  if (!(rho > 0)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("air density {} kg/m^3 must be positive", rho), {}};
  }
  const double bus_v = where.bus_voltage_v > 0 ? where.bus_voltage_v : battery_voltage_v_;
  // Bench-equivalent thrust x = T rho0 / rho; P = P0(x) rho / rho0, P' = P0'(x), P'' = P0''(x) rho0 / rho.
  const double s = rho0 / rho;
  const double x = thrust_n * s;
  double p0 = 0, dp0 = 0, d2p0 = 0;
  bool table = true;
  if (outside_ && (x < min_data_thrust_n() || x > max_data_thrust_n())) {
    const double end = x < min_data_thrust_n() ? min_data_thrust_n() : max_data_thrust_n();
    const AirAndSupply bench{rho0, test_voltage_v_};
    const double scale = power_(end) / motor_rotor_power(*outside_, end, bench).battery_power_w;
    const auto m = motor_rotor_power(*outside_, x, bench);
    p0 = scale * m.battery_power_w;
    dp0 = scale * m.dpower_w_per_n;
    d2p0 = scale * m.d2power_w_per_n2;
    table = false;
  } else if (x > max_data_thrust_n()) {
    // No motor model: the last segment's power law continued, P0 = P_end (x / x_end)^q.
    const double xe = max_data_thrust_n();
    const double pe = power_(xe);
    const double q = power_.derivative(xe) * xe / pe;
    p0 = pe * std::pow(x / xe, q);
    dp0 = p0 * q / x;
    d2p0 = p0 * q * (q - 1) / (x * x);
    table = x <= xe * (1 + 1e-12);
  } else {
    p0 = power_(x);
    dp0 = power_.derivative(x);
    d2p0 = power_.second_derivative(x);
    table = x >= min_data_thrust_n();
  }
  RotorPower p;
  p.thrust_n = thrust_n;
  p.battery_power_w = p0 / s;
  p.dpower_w_per_n = dp0;
  p.d2power_w_per_n2 = d2p0 * s;
  p.battery_current_a = p.battery_power_w / bus_v;
  if (outside_) {
    const auto m = motor_rotor_power(*outside_, thrust_n, {rho, bus_v});
    p.motor_current_a = m.motor_current_a * p.battery_power_w / m.battery_power_w;
    p.shaft_power_w = m.shaft_power_w * p.battery_power_w / m.battery_power_w;
  }
  if (rpm_ && x <= max_data_thrust_n()) {
    p.rpm = (*rpm_)(x);  // same rpm at the bench-equivalent thrust
  } else if (outside_) {
    p.rpm = motor_rotor_power(*outside_, thrust_n, {rho, bus_v}).rpm;
  }
  p.from_table = table;
  return p;
}

std::optional<MaxThrust> DataPropulsion::max_thrust_at(const AirAndSupply& where) const {
  const double rho0 = constants_.air_density_kg_m3;
  const double table_max = max_thrust_n_ ? *max_thrust_n_ : max_data_thrust_n();
  MaxThrust m;
  if (!outside_) {
    m.thrust_n = table_max * where.air_density_kg_m3 / rho0;
    m.dthrust_n_per_kg_m3 = table_max / rho0;
    return m;
  }
  // The table's maximum, moved as the motor model's moves from (test voltage, bench air).
  const double bus_v = where.bus_voltage_v > 0 ? where.bus_voltage_v : battery_voltage_v_;
  const MaxThrust at_test = motor_max_thrust(*outside_, {rho0, test_voltage_v_});
  const MaxThrust here = motor_max_thrust(*outside_, {where.air_density_kg_m3, bus_v});
  if (!(at_test.thrust_n > 0)) return std::nullopt;
  const double f = table_max / at_test.thrust_n;
  m.thrust_n = f * here.thrust_n;
  m.dthrust_n_per_v = f * here.dthrust_n_per_v;
  m.dthrust_n_per_kg_m3 = f * here.dthrust_n_per_kg_m3;
  return m;
}

}  // namespace heliodrone
