#pragma once
// What a design flies: the propulsion model and the battery model the optimiser evaluates a
// design with ([physics] propulsion, [design.batteries] model), and the evaluation itself:
// a leaf's DesignState at a battery capacity and extra payload under those models.
//
//   thesis propulsion  momentum theory with the figure of merit; battery-side power = shaft / 0.9
//                      (the 0.9 share lumps ESC and avionics); rule pairs take the Kv limit.
//   data               the combination's measured table (battery-side power: the ESC is in it),
//                      the fitted motor model outside the table's thrust range and for pairs
//                      without a table, full-throttle thrust moved with the bus voltage by it.
//   motor              the fitted motor model alone (Kv, R, I0, propeller-class Ct and Cp),
//                      ESC efficiency counted once inside it.
//   thesis battery     constant nominal cell voltage, usable share DoD: t = DoD C V / P.
//   lipo battery       OCV(SoC), voltage under load from the cells' internal resistance, stop at
//                      the usable DoD or the loaded cut-off (physics/battery_model.hpp).
//
// The state at capacity C and extra payload x (flight_point, templated on the scalar so the leaf
// NLP differentiates through the propulsion and battery functions with dual numbers):
//   m = mass_fixed + battery_intercept + slope C + x,  T = g m / n,
//   P = n P_r(T) + avionics + payload electronics      (battery terminals),
//   t = C h(P)  (h: the per-Ah time of the pack at constant power P; linear in C because the
//               pack's resistance does not depend on its capacity here),
//   V_end, I_end = P / V_end  (loaded voltage and current at the end of the flight: the worst
//               point for the currents and the full-throttle thrust),
//   motor current = s P_r(T) / V_end, at the 2:1 point s P_r(f T) / V_end (s: the thesis's 0.9
//               share under the thesis propulsion, which makes it the thesis's shaft / V; 1 for
//               data and motor, whose P_r is the ESC's input: the current makers' ratings state),
//   full-throttle thrust T_max(V_end, rho)  (a fixed figure under the thesis propulsion).
// Under the thesis propulsion and battery without extra power this is exactly design_state().
//
// Monotonicity (what optimistic_point uses, and what makes interval bounds and node relaxations
// safe): P rises with m; h falls with P; V_end does not rise with P; I_end rises with P; T_max
// rises with V_end. So over a box of capacities [C_lo, C_hi] and payloads [x_lo, x_hi], every
// field of the state is at its best end at the lightest mass (C_lo, x_lo) except the capacity's
// own effects (C-rating x C_hi, t = C_hi h(P(m_lo)), cost at C_lo, payload at x_hi), and every
// constraint value and objective of the tables is monotone in each field.
//
// Flight beyond hover (the take-off, wind and gust constraints of model/constraints.hpp, settings
// FlightBeyondHover; physics/forward_flight.hpp). Per rotor, from the model's battery-side hover
// power P_r(T) with a fixed profile share phi of it (hover_profile_share at the problem's figure
// of merit: 0.161 at 0.6) and momentum theory on the induced rest:
//   take-off climb at V_c (thrust T = W / n):  P_c = P_r(T) ((1 - phi) x + phi) + T V_c / eta,
//       x = sqrt(r^2/4 + 1) - r/2, r = V_c / v_h(T)    (climb_shaft_power_w on the induced part);
//       its motor current s P_c / V_end (the same end-of-flight voltage as the hover currents:
//       the climb's own extra sag R dI is not counted), pack current (n P_c + extra) / V_end;
//   holding position in a steady wind V (airframe drag D = 0.5 rho V^2 C_D S, thrust
//       T_w = sqrt(W^2 + D^2) / n):  P_w = P_r(T_w) ((1 - phi) y + phi) + D V / (n eta),
//       y = level_flight_induced_ratio(V / v_h(T_w)) (the small-tilt root: at least Glauert's with
//       the disk tilt, so never optimistic); profile growth (1 + 4.65 mu^2) is left out (under
//       1 % of the power at mu <= 0.1, i.e. a wind up to about 15 m/s on these rotors);
//       its flight time C h(n P_w + extra) by the same pack model as the hover's;
//   gust: all rotors' full-throttle thrust against sqrt(W^2 + D(V + G)^2);
//   range (min_range_km): level flight at airspeed V (the wind's P_w with V for the wind) into
//       a headwind w, (V - w) C h(P_w(V)) metres; V is the leaf's second continuous variable,
//       in [max(V_min, w), V_max] (V_max <= 15 m/s, where the omitted profile growth stays
//       under 1 %): the leaf NLP carries it, the exact checks take the best V (cruise_range).
// eta turns the climb and drag work into battery power: the thesis's shaft share (0.9) under the
// thesis propulsion, kAssumedDriveEfficiency (0.8) under data and motor. Monotone in the mass,
// so optimistic_point's lightest point bounds them too: v_h rises with T, so r and V / v_h fall
// and x, y rise; P_r, T and T_w rise; V_end does not; the range per Ah falls at every V, so
// its maximum over V does. Tested against flight_energy's full model
// (profile split from the rotor's rpm) in tests/model/flight_beyond_hover_test.cpp.

#include <optional>
#include <string>

#include "../core/dual.hpp"
#include "../physics/battery_model.hpp"
#include "../physics/forward_flight.hpp"
#include "../physics/propulsion.hpp"
#include "../propulsion/propulsion_factory.hpp"
#include "design_model.hpp"

namespace heliodrone {

enum class BatteryKind { kThesis, kLipo };
const char* to_string(BatteryKind kind);  // "thesis", "lipo"

// The [physics] propulsion names: "thesis", "data", "motor" ("momentum" is read as "thesis").
const char* propulsion_model_name(PropulsionKind kind);

// Settings of flight beyond hover ([design.flight]); read only by the constraints that use them.
struct FlightBeyondHover {
  double climb_rate_m_s = 0;   // take-off climb (take-off constraints)
  double wind_m_s = 0;         // steady wind the drone holds position in
  double gust_m_s = 0;         // on top of the wind (gust margin)
  double frontal_area_m2 = 0;  // airframe drag: 0.5 rho V^2 C_D S
  double drag_coefficient = 0;
  double cruise_speed_min_m_s = 0;  // the airspeeds the range constraint's cruise may take
  double cruise_speed_max_m_s = 0;
  double drag_n(double density_kg_m3, double speed_m_s) const {
    return 0.5 * density_kg_m3 * speed_m_s * speed_m_s * drag_coefficient * frontal_area_m2;
  }
  bool operator==(const FlightBeyondHover&) const = default;
};

// The models a design problem is evaluated with and their settings. The struct's defaults are
// the thesis's (the library's behaviour before the data, motor and lipo models were added); a
// formulation that does not say takes the data propulsion with the lipo battery
// (formulation/reference.cpp).
struct FlightModel {
  PropulsionKind propulsion = PropulsionKind::kMomentum;  // structure: the items' models
  BatteryKind battery = BatteryKind::kThesis;
  double avionics_w = 0;               // at the battery terminals, all flight
  double payload_electronics_w = 0;    // what the payload draws from the drone's battery
  double cell_resistance_ohm = 0.003;  // lipo
  double cutoff_cell_voltage_v = 3.3;  // lipo, loaded
  double esc_efficiency = 0.95;        // motor model (and its fit): structure
  double max_duty = 1.0;               // motor model: share of the bus voltage at full throttle
  FlightBeyondHover beyond;

  // True when a leaf's continuous problem is the thesis's closed form (bracketing is exact).
  bool closed_form() const {
    return propulsion == PropulsionKind::kMomentum && battery == BatteryKind::kThesis &&
           avionics_w + payload_electronics_w == 0;
  }
  double extra_power_w() const { return avionics_w + payload_electronics_w; }
  bool operator==(const FlightModel&) const = default;
};

// One leaf (a catalogue choice) ready to be flown at any capacity and extra payload.
struct FlightLeaf {
  // Masses, rotors, ratings, battery line, prices; voltage_v is the nominal pack voltage;
  // max_thrust_per_rotor_n is replaced by the state's (see fixed_max_thrust_n).
  DesignProperties<double> props;
  const PropulsionModel* propulsion = nullptr;  // one rotor; power_curve_at is used
  double air_density_kg_m3 = 1.225;
  double gravity_m_s2 = 9.81;
  BatteryKind battery = BatteryKind::kThesis;
  // lipo: the pack per Ah of capacity (cells, strings in parallel, OCV, R, DoD, cut-off);
  // capacity_ah is 1. thesis: unused but for its cells.
  BatteryModel pack_per_ah;
  double depth_of_discharge = 1;  // thesis battery
  double extra_power_w = 0;
  double motor_current_share = 1;  // s above
  double thrust_factor_2to1 = 2;
  // Full-throttle thrust: a fixed figure (the thesis propulsion: the catalogue's, derated with
  // density; the pairing rule's), or the model's at the end-of-flight voltage when absent.
  // kUnlimited when unknown.
  std::optional<double> fixed_max_thrust_n;
  // Flight beyond hover (file comment); off unless a constraint needs them.
  bool takeoff = false;
  double climb_rate_m_s = 0;
  bool wind = false;
  double wind_m_s = 0, wind_drag_n = 0;
  double profile_share = 0;       // phi
  double drive_efficiency = 0.9;  // eta
  // Range (min_range_km): level flight at the best airspeed in [cruise_speed_min, _max] into a
  // headwind, airframe drag 0.5 rho V^2 f (f = C_D S). The speed search stops as soon as a speed
  // flies `range_needed_m` (the constraint's limit), so a feasible point is found without the
  // search for the best speed (cruise_range below).
  bool cruise = false;
  double cruise_speed_min_m_s = 0, cruise_speed_max_m_s = 0, headwind_m_s = 0;
  double flat_plate_area_m2 = 0;
  double range_needed_m = 0;
};

template <class S>
struct FlightPoint {
  bool ok = false;            // false: the pack cannot deliver the power, or the model has no answer
  std::string why;            // when !ok
  DesignProperties<S> props;  // the leaf's, with the state's full-throttle thrust
  DesignState<S> state;
  S power_w = 0;                // at the battery terminals
  S end_voltage_v = 0;          // loaded, at the end of the flight
  S wind_time_s_per_ah = 0;     // holding position in the wind (FlightLeaf::wind)
  double cruise_speed_m_s = 0;  // the airspeed state.range_m is flown at (FlightLeaf::cruise)
};

namespace detail {
inline double lift(double, double f, double) { return f; }
template <int N>
Dual<N> lift(const Dual<N>& x, double f, double df) {
  return chain(x, f, df);
}
template <class S>
DesignProperties<S> promote(const DesignProperties<double>& p) {
  DesignProperties<S> q;
  q.mass_fixed_kg = p.mass_fixed_kg;
  q.rotors = p.rotors;
  q.disk_area_m2 = p.disk_area_m2;
  q.voltage_v = p.voltage_v;
  q.max_thrust_per_rotor_n = p.max_thrust_per_rotor_n;
  q.motor_max_current_a = p.motor_max_current_a;
  q.esc_max_current_a = p.esc_max_current_a;
  q.battery_intercept_kg = p.battery_intercept_kg;
  q.battery_slope_kg_per_mAh = p.battery_slope_kg_per_mAh;
  q.battery_max_discharge_c = p.battery_max_discharge_c;
  q.device_payload_kg = p.device_payload_kg;
  q.cost_fixed_usd = p.cost_fixed_usd;
  q.battery_usd_per_mAh = p.battery_usd_per_mAh;
  q.gust_drag_n = p.gust_drag_n;
  q.esc_burst_current_a = p.esc_burst_current_a;
  q.battery_burst_discharge_c = p.battery_burst_discharge_c;
  return q;
}

// Battery at terminal power P: per-Ah time h(P) [s/Ah], loaded end voltage, with derivatives.
struct PackAt {
  bool ok = false;
  std::string why;
  double time_s_per_ah = 0, dtime = 0;
  double end_voltage_v = 0, dend_voltage = 0;
};
PackAt pack_at(const FlightLeaf& leaf, double power_w);

// Battery power of level flight at `airspeed_m_s` with airframe drag `drag_n` at weight
// `weight_n` (the file comment's P_w, the wind constraint's and the cruise's). False when the
// propulsion model has no answer at the thrust (`why` says why).
template <class S>
bool level_power(const FlightLeaf& leaf, const S& weight_n, const S& airspeed_m_s, const S& drag_n, S& power_w,
                 std::string& why) {
  using std::sqrt;
  const auto& p = leaf.props;
  const double n = p.rotors, rho = leaf.air_density_kg_m3, phi = leaf.profile_share, eta = leaf.drive_efficiency;
  const S t_w = sqrt(weight_n * weight_n + drag_n * drag_n) / n;
  auto at = leaf.propulsion->power_curve_at(value_of(t_w), AirAndSupply{rho, 0.0});
  if (!at) {
    why = at.error().message;
    return false;
  }
  const S rotor_w = lift(t_w, at->battery_power_w, at->dpower_w_per_n);
  const S y = level_flight_induced_ratio(airspeed_m_s / sqrt(t_w / (2.0 * rho * p.disk_area_m2)));
  power_w = n * rotor_w * ((1.0 - phi) * y + phi) + drag_n * airspeed_m_s / eta + leaf.extra_power_w;
  return true;
}

// Ground distance per Ah of capacity at airspeed V: (V - headwind) h(P_w(V)), 0 when the pack
// cannot deliver the power (no distance at that speed) or the headwind holds the drone.
template <class S>
bool cruise_per_ah(const FlightLeaf& leaf, const S& weight_n, const S& airspeed_m_s, S& per_ah_m, std::string& why) {
  const S drag = 0.5 * leaf.air_density_kg_m3 * leaf.flat_plate_area_m2 * airspeed_m_s * airspeed_m_s;
  S power;
  if (!level_power(leaf, weight_n, airspeed_m_s, drag, power, why)) return false;
  const S ground = airspeed_m_s - leaf.headwind_m_s;
  const auto pack = pack_at(leaf, value_of(power));
  per_ah_m = value_of(ground) > 0 && pack.ok ? ground * lift(power, pack.time_s_per_ah, pack.dtime) : S(0.0);
  return true;
}
}  // namespace detail

// The cruise of the range constraint at all-up mass `mass_kg`: the airspeed in the leaf's
// cruise range that flies farthest per Ah. Found on a grid of kCruiseGrid + 1 speeds, then by
// golden-section search in the bracket of every local maximum of the grid (to 1e-9 of the
// speed range; the range is flat there, so its value is exact to round-off). This is the
// global maximum when the range per Ah is unimodal between neighbouring grid speeds (at most
// 1/16 of the cruise range apart), as level flight's power curve makes it (induced power
// falling with speed, parasitic power rising as V^3); tests/bnb/cruise_range_test.cpp checks it
// against 3 000 speeds on the shipped catalogue's leaves under all three propulsion models, with
// and without a headwind (an assumption, not a bound: a speed between grid points that beat
// the bracket's golden-section best would be missed). The maximum falls as the mass
// rises (the power does at every speed), which is what the optimistic bounds use.
// `stop_at_per_ah_m`: a grid speed that flies at least this far ends the search (a feasibility
// question: flight_point's exact check needs one speed that flies the limit, not the best).
inline constexpr int kCruiseGrid = 16;
struct CruiseRange {
  bool ok = false;
  std::string why;
  double speed_m_s = 0, per_ah_m = 0;
  int evaluations = 0;
};
CruiseRange cruise_range(const FlightLeaf& leaf, double mass_kg, double stop_at_per_ah_m = kUnlimited);
// The same, stopping at the first speed that flies the constraint's limit on `capacity_mAh`.
inline CruiseRange cruise_to_limit(const FlightLeaf& leaf, double mass_kg, double capacity_mAh) {
  const double cap_ah = capacity_mAh * 1e-3;
  return cruise_range(leaf, mass_kg, cap_ah > 0 ? leaf.range_needed_m / cap_ah : kUnlimited);
}

// The state at `capacity_mAh` and `extra_payload_kg` (see the file comment). With the range
// constraint on, the cruise is at `cruise_speed_m_s` when given (the leaf NLP's variable), else
// at the first speed cruise_range finds that flies the constraint's limit (the best it found
// when none does); `cruise_search` false leaves the range out (optimistic_point's own).
template <class S>
FlightPoint<S> flight_point(const FlightLeaf& leaf, const S& capacity_mAh, const S& extra_payload_kg,
                            const S* cruise_speed_m_s = nullptr, bool cruise_search = true) {
  using detail::lift;
  FlightPoint<S> out;
  out.props = detail::promote<S>(leaf.props);
  const auto& p = leaf.props;
  const double n = p.rotors;
  const S m = p.mass_fixed_kg + p.battery_intercept_kg + p.battery_slope_kg_per_mAh * capacity_mAh + extra_payload_kg;
  const S thrust = leaf.gravity_m_s2 * m / n;
  const AirAndSupply air{leaf.air_density_kg_m3, 0.0};
  auto hover = leaf.propulsion->power_curve_at(value_of(thrust), air);
  if (!hover) {
    out.why = hover.error().message;
    return out;
  }
  const S rotor_w = lift(thrust, hover->battery_power_w, hover->dpower_w_per_n);
  const S power = n * rotor_w + leaf.extra_power_w;
  const auto pack = detail::pack_at(leaf, value_of(power));
  if (!pack.ok) {
    out.why = pack.why;
    return out;
  }
  const S time_per_ah = lift(power, pack.time_s_per_ah, pack.dtime);
  const S end_v = lift(power, pack.end_voltage_v, pack.dend_voltage);
  const S thrust_2to1 = leaf.thrust_factor_2to1 * thrust;
  auto at_2to1 = leaf.propulsion->power_curve_at(value_of(thrust_2to1), air);
  if (!at_2to1) {
    out.why = at_2to1.error().message;
    return out;
  }
  const S rotor_2to1_w = lift(thrust_2to1, at_2to1->battery_power_w, at_2to1->dpower_w_per_n);
  if (leaf.fixed_max_thrust_n) {
    out.props.max_thrust_per_rotor_n = *leaf.fixed_max_thrust_n;
  } else if (auto mt = leaf.propulsion->max_thrust_at({leaf.air_density_kg_m3, value_of(end_v)})) {
    out.props.max_thrust_per_rotor_n = lift(end_v, mt->thrust_n, mt->dthrust_n_per_v);
  } else {
    out.props.max_thrust_per_rotor_n = kUnlimited;
  }
  auto& s = out.state;
  s.auw_kg = m;
  s.thrust_per_rotor_n = thrust;
  s.shaft_power_w = leaf.motor_current_share * rotor_w;
  s.motor_current_a = leaf.motor_current_share * rotor_w / end_v;
  s.battery_current_a = power / end_v;
  s.battery_max_current_a = p.battery_max_discharge_c * capacity_mAh * 1e-3;
  s.flight_time_s = time_per_ah * capacity_mAh * 1e-3;
  s.motor_current_2to1_a = leaf.motor_current_share * rotor_2to1_w / end_v;
  s.payload_kg = p.device_payload_kg + extra_payload_kg;
  s.cost_usd = p.cost_fixed_usd + p.battery_usd_per_mAh * capacity_mAh;
  // Flight beyond hover (file comment).
  using std::sqrt;
  const double rho = leaf.air_density_kg_m3, phi = leaf.profile_share, eta = leaf.drive_efficiency;
  const S weight = leaf.gravity_m_s2 * m;
  s.gust_thrust_n = sqrt(weight * weight + p.gust_drag_n * p.gust_drag_n);
  s.battery_burst_current_a = p.battery_burst_discharge_c * capacity_mAh * 1e-3;
  if (leaf.takeoff) {
    const double vc = leaf.climb_rate_m_s;
    const S r = vc / sqrt(thrust / (2.0 * rho * p.disk_area_m2));
    const S x = sqrt(r * r / 4.0 + 1.0) - r / 2.0;
    const S climb_w = rotor_w * ((1.0 - phi) * x + phi) + thrust * vc / eta;
    s.takeoff_motor_current_a = leaf.motor_current_share * climb_w / end_v;
    s.takeoff_battery_current_a = (n * climb_w + leaf.extra_power_w) / end_v;
  }
  if (leaf.wind) {
    S wind_w;
    if (!detail::level_power(leaf, weight, S(leaf.wind_m_s), S(leaf.wind_drag_n), wind_w, out.why)) return out;
    const auto wind_pack = detail::pack_at(leaf, value_of(wind_w));
    if (!wind_pack.ok) {
      out.why = wind_pack.why;
      return out;
    }
    out.wind_time_s_per_ah = lift(wind_w, wind_pack.time_s_per_ah, wind_pack.dtime);
    s.wind_flight_time_s = out.wind_time_s_per_ah * capacity_mAh * 1e-3;
  }
  if (leaf.cruise && (cruise_speed_m_s || cruise_search)) {
    // At a searched speed the derivative is the envelope's: d/dm at the speed held (exact at an
    // interior best speed, where d/dV = 0; the NLP's own speed variable is exact everywhere).
    S speed;
    if (cruise_speed_m_s) {
      speed = *cruise_speed_m_s;
    } else {
      const auto c = cruise_to_limit(leaf, value_of(m), value_of(capacity_mAh));
      if (!c.ok) {
        out.why = c.why;
        return out;
      }
      speed = c.speed_m_s;
    }
    S per_ah;
    if (!detail::cruise_per_ah(leaf, weight, speed, per_ah, out.why)) return out;
    out.cruise_speed_m_s = value_of(speed);
    s.range_m = per_ah * capacity_mAh * 1e-3;
  }
  out.power_w = power;
  out.end_voltage_v = end_v;
  out.ok = true;
  return out;
}

// The optimistic state over capacities [cap_lo, cap_hi] and extra payloads [x_lo, x_hi]: every
// constraint value and objective at it is at least as good as at any point of the box (file
// comment). Not ok when even the lightest point's power cannot be delivered.
FlightPoint<double> optimistic_point(const FlightLeaf& leaf, double cap_lo_mAh, double cap_hi_mAh, double x_lo_kg,
                                     double x_hi_kg);

}  // namespace heliodrone
