#include "propulsion/flight_energy.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "physics/rotor.hpp"

namespace heliodrone {
namespace {

Expected<double> hover_shaft(const RotorPower& p) {
  return p.shaft_power_w > 0 ? p.shaft_power_w : kAssumedDriveEfficiency * p.battery_power_w;
}

// Hover tip speed from the model's rpm, else from momentum: a rotor at Ct ~ 0.0104 (C_T of
// the thesis's blade-element solution) - only the profile share of power depends on it.
double tip_speed(const RotorPower& p, double thrust_n, double diameter_m, double rho) {
  if (p.rpm > 0) return p.rpm * std::numbers::pi / 30.0 * diameter_m / 2;
  return std::sqrt(thrust_n / (kHoverThrustCoefficient * rho * disk_area_m2(diameter_m)));
}

Error bad(const std::string& message) { return Error{ErrorCode::kInvalidInput, message, {}}; }

Expected<LegEnergy> at_shaft_power(const PropulsionModel& propulsion, const FlightDrone& drone,
                                   const FlightConditions& c, double hover_thrust, const RotorPower& hover,
                                   double shaft_w, double thrust_w_aero) {
  const auto hs = hover_shaft(hover);
  if (!hs) return hs.error();
  const double t_eq = equivalent_hover_thrust_n(hover_thrust, *hs, shaft_w);
  auto p = propulsion.power_at(t_eq, c.where);
  if (!p) return p.error();
  LegEnergy e;
  e.thrust_per_rotor_n = thrust_w_aero;
  e.equivalent_hover_thrust_n = t_eq;
  e.battery_power_w = drone.rotors * p->battery_power_w + c.avionics_w + c.payload_electronics_w;
  return e;
}

}  // namespace

Expected<LegEnergy> level_flight_power(const PropulsionModel& propulsion, const FlightDrone& drone,
                                       const FlightConditions& c, double airspeed_m_s) {
  if (!(drone.mass_kg > 0) || drone.rotors < 1 || !(drone.diameter_m > 0)) {
    return bad("a drone needs a positive mass, rotor count and propeller diameter");
  }
  if (!(airspeed_m_s >= 0)) return bad(fmt::format("airspeed {} m/s must be >= 0", airspeed_m_s));
  const double rho = c.where.air_density_kg_m3;
  const double weight = drone.mass_kg * c.gravity_m_s2;
  const double t_h = weight / drone.rotors;
  auto hover = propulsion.power_at(t_h, c.where);
  if (!hover) return hover.error();
  auto hs = hover_shaft(*hover);
  if (!hs) return hs.error();
  const double area = disk_area_m2(drone.diameter_m);
  const auto f = forward_flight_power(weight, drone.rotors, area, rho, *hs,
                                      tip_speed(*hover, t_h, drone.diameter_m, rho), airspeed_m_s, c.drag, c.profile);
  auto e = at_shaft_power(propulsion, drone, c, t_h, *hover, f.shaft_power_w, f.thrust_per_rotor_n);
  if (!e) return e.error();
  e->airspeed_m_s = airspeed_m_s;
  return e;
}

Expected<LegEnergy> level_leg_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                     const FlightConditions& c, const LevelLeg& leg) {
  if (!(leg.ground_speed_m_s > 0) || !(leg.distance_m >= 0)) {
    return bad("a leg needs a positive ground speed and a non-negative distance");
  }
  const double along = leg.ground_speed_m_s - leg.tailwind_m_s;
  const double airspeed = std::sqrt(along * along + leg.crosswind_m_s * leg.crosswind_m_s);
  auto e = level_flight_power(propulsion, drone, c, airspeed);
  if (!e) return e.error();
  e->duration_s = leg.distance_m / leg.ground_speed_m_s;
  e->energy_j = e->battery_power_w * e->duration_s;
  return e;
}

Expected<LegEnergy> hover_energy(const PropulsionModel& propulsion, const FlightDrone& drone, const FlightConditions& c,
                                 double duration_s, double wind_m_s) {
  auto e = level_flight_power(propulsion, drone, c, std::abs(wind_m_s));
  if (!e) return e.error();
  e->duration_s = duration_s;
  e->energy_j = e->battery_power_w * duration_s;
  return e;
}

Expected<LegEnergy> climb_energy(const PropulsionModel& propulsion, const FlightDrone& drone, const FlightConditions& c,
                                 double height_m, double climb_rate_m_s) {
  if (!(climb_rate_m_s > 0) || !(height_m >= 0)) return bad("a climb needs a positive rate and a non-negative height");
  const double rho = c.where.air_density_kg_m3;
  const double t_h = drone.mass_kg * c.gravity_m_s2 / drone.rotors;
  auto hover = propulsion.power_at(t_h, c.where);
  if (!hover) return hover.error();
  auto hs = hover_shaft(*hover);
  if (!hs) return hs.error();
  const double area = disk_area_m2(drone.diameter_m);
  const double p0 = hover_profile_power_w(tip_speed(*hover, t_h, drone.diameter_m, rho), area, rho, c.profile);
  const double shaft = climb_shaft_power_w(t_h, area, rho, *hs, p0, climb_rate_m_s);
  auto e = at_shaft_power(propulsion, drone, c, t_h, *hover, shaft, t_h);
  if (!e) return e.error();
  e->duration_s = height_m / climb_rate_m_s;
  e->energy_j = e->battery_power_w * e->duration_s;
  return e;
}

Expected<LegEnergy> descent_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                   const FlightConditions& c, double height_m, double descent_rate_m_s) {
  if (!(descent_rate_m_s > 0) || !(height_m >= 0))
    return bad("a descent needs a positive rate and a non-negative height");
  auto e = level_flight_power(propulsion, drone, c, 0.0);
  if (!e) return e.error();
  e->duration_s = height_m / descent_rate_m_s;
  e->energy_j = e->battery_power_w * e->duration_s;
  return e;
}

Expected<TakeoffCheck> takeoff_check(const PropulsionModel& propulsion, const FlightDrone& drone,
                                     const FlightConditions& c, double height_m, double climb_rate_m_s,
                                     double accel_m_s2, const TakeoffRatings& ratings) {
  if (!(accel_m_s2 > 0)) return bad("take-off acceleration must be positive");
  TakeoffCheck t;
  auto climb = climb_energy(propulsion, drone, c, height_m, climb_rate_m_s);
  if (!climb) return climb.error();
  t.climb = *climb;
  // Accelerating to the climb rate: thrust m (g + a) / n for Vc / a seconds (plus the climb's
  // own induced change, neglected: the phase is short).
  t.accel_thrust_per_rotor_n = drone.mass_kg * (c.gravity_m_s2 + accel_m_s2) / drone.rotors;
  if (auto max = propulsion.max_thrust_at(c.where)) t.thrust_ok = t.accel_thrust_per_rotor_n <= max->thrust_n;
  if (!t.thrust_ok) {
    t.motor_ok = t.esc_ok = t.battery_ok = false;
    return t;
  }
  auto peak = propulsion.power_at(t.accel_thrust_per_rotor_n, c.where);
  if (!peak) return peak.error();
  const double accel_s = climb_rate_m_s / accel_m_s2;
  t.peak_battery_power_w =
      std::max(drone.rotors * peak->battery_power_w + c.avionics_w + c.payload_electronics_w, climb->battery_power_w);
  t.peak_battery_current_a = t.peak_battery_power_w / c.where.bus_voltage_v;
  t.peak_motor_current_a = peak->motor_current_a;
  t.energy_j = t.climb.energy_j + (t.peak_battery_power_w - climb->battery_power_w) * accel_s;
  if (ratings.motor_peak_current_a && t.peak_motor_current_a > 0) {
    t.motor_ok = t.peak_motor_current_a <= *ratings.motor_peak_current_a;
  }
  if (ratings.esc_peak_current_a) {
    // The ESC carries the motor current (or, without a motor model, the battery current per rotor).
    const double i = t.peak_motor_current_a > 0 ? t.peak_motor_current_a : t.peak_battery_current_a / drone.rotors;
    t.esc_ok = i <= *ratings.esc_peak_current_a;
  }
  if (ratings.battery_max_current_a) t.battery_ok = t.peak_battery_current_a <= *ratings.battery_max_current_a;
  return t;
}

Expected<LegPowerFactors> leg_power_factors(double mass_kg, int rotors, double diameter_m, double density_kg_m3,
                                            double hover_battery_w, double drive_efficiency, const AirframeDrag& drag,
                                            double speed_m_s, double climb_rate_m_s, const RotorProfile& profile,
                                            double gravity_m_s2) {
  if (!(mass_kg > 0) || rotors < 1 || !(diameter_m > 0) || !(density_kg_m3 > 0) || !(hover_battery_w > 0) ||
      !(drive_efficiency > 0 && drive_efficiency <= 1) || !(speed_m_s >= 0) || !(climb_rate_m_s >= 0)) {
    return bad(
        "leg powers need a positive mass, rotor count, diameter, density, hover power and drive efficiency "
        "in (0, 1], and a non-negative speed and climb rate");
  }
  const double weight = mass_kg * gravity_m_s2;
  const double t = weight / rotors;
  const double area = disk_area_m2(diameter_m);
  const double shaft = drive_efficiency * hover_battery_w / rotors;
  const double tip = std::sqrt(t / (kHoverThrustCoefficient * density_kg_m3 * area));
  const double p0 = hover_profile_power_w(tip, area, density_kg_m3, profile);
  if (!(p0 < shaft)) {
    return bad(
        fmt::format("a hover power of {:g} W is below the rotors' own profile power ({:g} W): check the "
                    "drone's mass, rotors and propeller",
                    hover_battery_w, p0 * rotors / drive_efficiency));
  }
  LegPowerFactors f;
  f.cruise =
      forward_flight_power(weight, rotors, area, density_kg_m3, shaft, tip, speed_m_s, drag, profile).shaft_power_w /
      shaft;
  f.climb = climb_shaft_power_w(t, area, density_kg_m3, shaft, p0, climb_rate_m_s) / shaft;
  return f;
}

Expected<GustMargin> gust_margin(const PropulsionModel& propulsion, const FlightDrone& drone, const FlightConditions& c,
                                 double wind_m_s, double gust_m_s) {
  auto max = propulsion.max_thrust_at(c.where);
  if (!max) return bad("the propulsion model does not know its full-throttle thrust, so no gust margin");
  GustMargin g;
  const double weight = drone.mass_kg * c.gravity_m_s2;
  const double d = airframe_drag_n(c.drag, c.where.air_density_kg_m3, std::abs(wind_m_s) + std::abs(gust_m_s));
  g.required_thrust_n = std::sqrt(weight * weight + d * d);
  g.available_thrust_n = drone.rotors * max->thrust_n;
  g.ratio = g.available_thrust_n / g.required_thrust_n;
  return g;
}

}  // namespace heliodrone
