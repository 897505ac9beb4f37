#pragma once
// The design problem's continuous model: the hover model (physics/hover_model.hpp) plus what a
// design is judged on besides flight (its cost, the payload it carries). A design with its
// catalogue choice fixed has DesignProperties; a battery capacity and an extra payload (the
// max-payload objective's variable) give its DesignState. Every objective
// (model/objectives.hpp) and constraint (model/constraints.hpp) is a function of the two.

#include <cmath>

#include "../physics/constants.hpp"
#include "../physics/hover_model.hpp"

namespace heliodrone {

template <class T>
struct DesignProperties : HoverProperties<T> {
  T device_payload_kg = 0;  // devices and their water (mass_fixed_kg includes it)
  T cost_fixed_usd = 0;     // every part but the battery
  T battery_usd_per_mAh = 0;
  // Flight beyond hover (model/flight_model.hpp FlightBeyondHover; only the constraints that ask read them):
  T gust_drag_n = 0;                   // airframe drag at wind + gust speed (fixed for a problem)
  T esc_burst_current_a = kUnlimited;  // the ESC's burst rating, its continuous one when none is stated
  T battery_burst_discharge_c = 25;    // the pack's burst C-rating, its continuous one when none is stated
};

template <class T>
struct DesignState : HoverState<T> {
  T motor_current_2to1_a = 0;  // one motor at the thrust-ratio point (thrust factor x hover thrust)
  T payload_kg = 0;            // devices, water and extra payload
  T cost_usd = 0;
  // Flight beyond hover (0 unless the problem's take-off, wind or gust constraints ask for them):
  T takeoff_motor_current_a = 0;    // one motor in the steady take-off climb
  T takeoff_battery_current_a = 0;  // the pack in the same climb
  T battery_burst_current_a = 0;    // burst C-rating x capacity
  T wind_flight_time_s = 0;         // holding position in the steady wind
  T range_m = 0;                    // level flight on a full battery at the cruise speed (min_range_km)
  T gust_thrust_n = 0;              // all rotors: sqrt(W^2 + D(wind + gust)^2)
};

// The state at a capacity and extra payload. `thrust_factor_2to1` is the thrust over hover
// thrust of the "2:1 point" where the motor and ESC currents are also checked; momentum theory
// gives I(f T) = f^1.5 I(T).
template <class T>
DesignState<T> design_state(const DesignProperties<T>& p, const T& capacity_mAh, const T& extra_payload_kg,
                            const PhysicsConstants& c, double thrust_factor_2to1) {
  DesignState<T> s;
  static_cast<HoverState<T>&>(s) = hover_state<T>(p, capacity_mAh, extra_payload_kg, c);
  s.motor_current_2to1_a = std::pow(thrust_factor_2to1, 1.5) * s.motor_current_a;
  s.payload_kg = p.device_payload_kg + extra_payload_kg;
  s.cost_usd = p.cost_fixed_usd + p.battery_usd_per_mAh * capacity_mAh;
  using std::sqrt;
  const T weight = c.gravity_m_s2 * s.auw_kg;
  s.gust_thrust_n = sqrt(weight * weight + p.gust_drag_n * p.gust_drag_n);
  return s;
}

}  // namespace heliodrone
