#pragma once
// The hover sizing model (docs/model.md section 1, momentum theory) as a function of a small vector
// of continuous properties plus battery capacity and any extra mass:
//
//   HoverProperties<T> p;   // fixed mass, rotors, disk area, voltage, ratings, battery line
//   HoverState<T> s = hover_state(p, capacity_mAh, extra_mass_kg, constants);
//
// T is double or a dual number (bnb/dual.hpp, bnb/dual2.hpp) for exact derivatives. A design
// whose catalogue choice is fixed sets the properties from its items; a branch-and-bound node
// sets each at its optimistic end over the node's items.
//
// Monotonicity (what makes such a node bound safe): flight time falls with mass and battery
// slope and intercept, and rises with disk area, voltage and rotor count at fixed mass; each
// limit (thrust, ratings, C-rating) loosens as it grows.

#include <cmath>
#include <limits>

#include "constants.hpp"
#include "rotor.hpp"

namespace heliodrone {

inline constexpr double kUnlimited = std::numeric_limits<double>::infinity();

template <class T>
struct HoverProperties {
  T mass_fixed_kg = 0;                    // everything but battery and extra mass [kg]
  T rotors = 4;                           // rotors sharing the thrust
  T disk_area_m2 = 0;                     // one rotor
  T voltage_v = 0;                        // nominal pack voltage
  T max_thrust_per_rotor_n = kUnlimited;  // full throttle; unlimited when unknown
  T motor_max_current_a = kUnlimited;     // unlimited when the catalogue does not state it
  T esc_max_current_a = kUnlimited;
  T battery_intercept_kg = 0;  // battery mass = intercept + slope x capacity
  T battery_slope_kg_per_mAh = 0;
  T battery_max_discharge_c = 25;  // continuous C-rating
};

template <class T>
struct HoverState {
  T auw_kg = 0;
  T thrust_per_rotor_n = 0;
  T shaft_power_w = 0;          // one rotor
  T motor_current_a = 0;        // one motor at hover
  T battery_current_a = 0;      // all motors plus the avionics share
  T battery_max_current_a = 0;  // C-rating x capacity
  T flight_time_s = 0;          // at the depth of discharge
};

template <class T>
HoverState<T> hover_state(const HoverProperties<T>& p, const T& capacity_mAh, const T& extra_mass_kg,
                          const PhysicsConstants& c) {
  HoverState<T> s;
  s.auw_kg = p.mass_fixed_kg + extra_mass_kg + p.battery_intercept_kg + p.battery_slope_kg_per_mAh * capacity_mAh;
  s.thrust_per_rotor_n = c.gravity_m_s2 * s.auw_kg / p.rotors;
  s.shaft_power_w = hover_shaft_power_w(s.thrust_per_rotor_n, p.disk_area_m2, c);
  s.motor_current_a = s.shaft_power_w / p.voltage_v;
  s.battery_current_a = p.rotors * s.motor_current_a / c.motor_current_share;
  s.battery_max_current_a = p.battery_max_discharge_c * capacity_mAh * 1e-3;
  s.flight_time_s = c.depth_of_discharge * capacity_mAh * 3.6 / s.battery_current_a;
  return s;
}

}  // namespace heliodrone
