#include "propulsion/motor_propulsion.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace heliodrone {

RotorPower motor_rotor_power(const MotorPropellerModel& m, double thrust_n, const AirAndSupply& where) {
  // In n (rev/s): I = a2 n^2 + a1 n + a0, V = b1 n + R I, P_m = V I (a quartic in n), and
  // n = sqrt(T / (Ct rho D^4)), so n' = n / (2 T), n'' = -n / (4 T^2).
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double rho = where.air_density_kg_m3;
  const double d = m.propeller.diameter_m;
  const double d4 = d * d * d * d;
  const double kt = m.motor.kt_nm_per_a();
  const double r = m.motor.resistance_ohm;
  const double a2 = m.propeller.cp * rho * d4 * d / two_pi / kt;
  const double a1 = m.motor.no_load_current_a_per_rad_s * two_pi;
  const double a0 = m.motor.no_load_current_a;
  const double b1 = two_pi * kt;
  const double n = std::sqrt(thrust_n / (m.propeller.ct * rho * d4));
  const double i = (a2 * n + a1) * n + a0;
  const double di = 2 * a2 * n + a1;
  const double d2i = 2 * a2;
  const double v = b1 * n + r * i;
  const double pm = v * i;
  const double dpm = b1 * i + b1 * n * di + 2 * r * i * di;
  const double d2pm = 2 * b1 * di + b1 * n * d2i + 2 * r * (di * di + i * d2i);
  const double dn = n / (2 * thrust_n);
  const double d2n = -n / (4 * thrust_n * thrust_n);
  const double k = m.power_factor / m.esc_efficiency;
  RotorPower p;
  p.thrust_n = thrust_n;
  p.battery_power_w = k * pm;
  p.dpower_w_per_n = k * dpm * dn;
  p.d2power_w_per_n2 = k * (d2pm * dn * dn + dpm * d2n);
  p.battery_current_a = where.bus_voltage_v > 0 ? p.battery_power_w / where.bus_voltage_v : 0.0;
  p.motor_current_a = i * m.power_factor;
  // Shaft power Cp rho n^3 D^5, with the calibration carried by the propeller side.
  p.shaft_power_w = m.power_factor * m.propeller.cp * rho * n * n * n * d4 * d;
  p.rpm = 60 * n;
  p.from_table = false;
  return p;
}

MaxThrust motor_max_thrust(const MotorPropellerModel& m, const AirAndSupply& where) {
  // Thrust at duty x V; derivatives by the chain rule through the quadratic's root
  // F(w, V, rho) = A rho w^2 + B w + C0 - u V = 0 (A = R cp D^5 / ((2 pi)^3 Kt)).
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double rho = where.air_density_kg_m3;
  const double u_v = m.max_duty * where.bus_voltage_v;
  const double w = full_throttle_omega_rad_s(u_v, rho, m.propeller, m.motor);
  MaxThrust t;
  if (!(w > 0)) return t;
  const double d = m.propeller.diameter_m;
  const double d4 = d * d * d * d;
  const double kt = m.motor.kt_nm_per_a();
  const double a = m.motor.resistance_ohm * m.propeller.cp * d4 * d / (two_pi * two_pi * two_pi) / kt;
  const double b = kt + m.motor.resistance_ohm * m.motor.no_load_current_a_per_rad_s;
  const double dfdw = 2 * a * rho * w + b;
  const double dw_dv = m.max_duty / dfdw;
  const double dw_drho = -a * w * w / dfdw;
  const double n = w / two_pi;
  t.thrust_n = m.propeller.ct * rho * n * n * d4;
  // T = Ct rho D^4 w^2 / (2 pi)^2.
  const double c = m.propeller.ct * d4 / (two_pi * two_pi);
  t.dthrust_n_per_v = c * rho * 2 * w * dw_dv;
  t.dthrust_n_per_kg_m3 = c * (w * w + rho * 2 * w * dw_drho);
  return t;
}

MotorPropulsion::MotorPropulsion(MotorPropellerModel model, double pack_voltage_v, double air_density_kg_m3)
    : model_(std::move(model)), pack_voltage_v_(pack_voltage_v), air_density_kg_m3_(air_density_kg_m3) {}

std::optional<double> MotorPropulsion::max_thrust_n() const {
  return motor_max_thrust(model_, {air_density_kg_m3_, pack_voltage_v_}).thrust_n;
}

Expected<RotorOperatingPoint> MotorPropulsion::at_thrust(double thrust_n) const {
  auto p = power_at(thrust_n, {air_density_kg_m3_, pack_voltage_v_});
  if (!p) return p.error();
  const double max_n = *max_thrust_n();
  if (thrust_n > max_n * (1 + 1e-12)) {
    return Error{
        ErrorCode::kInfeasible,
        fmt::format("motor {} with propeller {}: {:.0f} g of thrust per rotor is beyond its full-throttle "
                    "thrust at {:.1f} V ({:.0f} g, motor model)",
                    model_.motor_id, model_.propeller_id, thrust_n * 1000 / 9.81, pack_voltage_v_, max_n * 1000 / 9.81),
        {}};
  }
  RotorOperatingPoint op;
  op.thrust_n = thrust_n;
  op.electrical_power_w = p->battery_power_w;
  op.current_a = p->battery_current_a;
  op.rpm = p->rpm;
  const auto s = motor_point_at_thrust(thrust_n, air_density_kg_m3_, model_.propeller, model_.motor);
  op.torque_nm = s.torque_nm;
  return op;
}

Expected<RotorPower> MotorPropulsion::power_at(double thrust_n, const AirAndSupply& where) const {
  if (!(thrust_n > 0) || !std::isfinite(thrust_n)) {
    return Error{ErrorCode::kInvalidInput, fmt::format("thrust {} N must be positive", thrust_n), {}};
  }
  if (!(where.air_density_kg_m3 > 0)) {
    return Error{
        ErrorCode::kInvalidInput, fmt::format("air density {} kg/m^3 must be positive", where.air_density_kg_m3), {}};
  }
  return motor_rotor_power(model_, thrust_n, where);
}

std::optional<MaxThrust> MotorPropulsion::max_thrust_at(const AirAndSupply& where) const {
  return motor_max_thrust(model_, where);
}

}  // namespace heliodrone
