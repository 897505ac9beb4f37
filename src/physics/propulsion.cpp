#include "physics/propulsion.hpp"

#include <cmath>

#include <fmt/format.h>

#include "physics/atmosphere.hpp"
#include "physics/rotor.hpp"

namespace heliodrone {

MomentumPropulsion::MomentumPropulsion(double diameter_m, double pitch_m, double voltage_v, PhysicsConstants constants,
                                       std::optional<double> max_thrust_n)
    : diameter_m_(diameter_m),
      pitch_m_(pitch_m),
      voltage_v_(voltage_v),
      constants_(constants),
      max_thrust_n_(max_thrust_n) {}

Expected<RotorOperatingPoint> MomentumPropulsion::at_thrust(double thrust_n) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  RotorOperatingPoint p;
  p.thrust_n = thrust_n;
  p.electrical_power_w = hover_shaft_power_w(thrust_n, disk_area_m2(diameter_m_), constants_);
  p.current_a = p.electrical_power_w / voltage_v_;
  const auto bet = blade_element_hover(thrust_n, diameter_m_, pitch_m_, constants_);
  p.rpm = bet.rpm;
  p.torque_nm = bet.torque_nm;
  return p;
}

Expected<RotorPower> MomentumPropulsion::power_at(double thrust_n, const AirAndSupply& where) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  PhysicsConstants c = constants_;
  c.air_density_kg_m3 = where.air_density_kg_m3;
  const double v = where.bus_voltage_v > 0 ? where.bus_voltage_v : voltage_v_;
  RotorPower p;
  p.thrust_n = thrust_n;
  // P = k T^1.5: P' = 1.5 P / T, P'' = 0.75 P / T^2.
  p.battery_power_w = hover_shaft_power_w(thrust_n, disk_area_m2(diameter_m_), c) / c.motor_current_share;
  p.dpower_w_per_n = 1.5 * p.battery_power_w / thrust_n;
  p.d2power_w_per_n2 = 0.75 * p.battery_power_w / (thrust_n * thrust_n);
  p.battery_current_a = p.battery_power_w / v;
  p.motor_current_a = p.battery_power_w * c.motor_current_share / v;
  p.shaft_power_w = p.battery_power_w * c.motor_current_share;
  p.rpm = blade_element_hover(thrust_n, diameter_m_, pitch_m_, c).rpm;
  return p;
}

std::optional<MaxThrust> MomentumPropulsion::max_thrust_at(const AirAndSupply& where) const {
  if (!max_thrust_n_) return std::nullopt;
  MaxThrust m;
  m.thrust_n = derated_max_thrust_n(*max_thrust_n_, where.air_density_kg_m3, constants_.air_density_kg_m3);
  m.dthrust_n_per_kg_m3 = *max_thrust_n_ / constants_.air_density_kg_m3;
  return m;
}

}  // namespace heliodrone
