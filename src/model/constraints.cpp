#include "model/constraints.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace heliodrone {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMax = 1e308;

// The table. Ranges: ratios from 1 (a thrust or current margin below 1 cannot fly), shares of a
// rating above 0; masses, times and costs positive.
const std::array<ConstraintDef, kNumConstraints> kTable = {{
    {Constraint::kThrustToWeight, "thrust_to_weight", Sense::kAtLeast, "ratio", true, true, 2.0, Range::closed(1, 10),
     "full-throttle thrust of one motor+propeller over its share of the weight (the thesis's 2:1 rule); "
     "default from [limits] min_thrust_to_weight"},
    {Constraint::kBatteryCurrent, "battery_current", Sense::kAtLeast, "ratio", true, true, 1.5, Range::closed(1, 10),
     "the pack's maximum current (C-rating x capacity) over the current drawn at hover (the thesis's 1.5x rule); "
     "default from [limits] min_battery_current_margin"},
    {Constraint::kMotorCurrentHover, "motor_current_hover", Sense::kAtMost, "share of rating", true, true, 1.0,
     Range::left_open(0, 10), "motor current at hover over the motor's stated maximum current"},
    {Constraint::kMotorCurrent2to1, "motor_current_2to1", Sense::kAtMost, "share of rating", true, true, 1.0,
     Range::left_open(0, 10),
     "motor current at the thrust-ratio point (thrust_to_weight's limit x hover thrust) over the motor's rating"},
    {Constraint::kEscCurrentHover, "esc_current_hover", Sense::kAtMost, "share of rating", true, true, 1.0,
     Range::left_open(0, 10), "motor current at hover over the ESC's continuous rating"},
    {Constraint::kEscCurrent2to1, "esc_current_2to1", Sense::kAtMost, "share of rating", true, true, 1.0,
     Range::left_open(0, 10), "motor current at the thrust-ratio point over the ESC's continuous rating"},
    {Constraint::kCellVoltage, "cell_voltage", Sense::kAtMost, "cells", false, true, kNaN, Range::any(),
     "the pack's cell count within the range the motor (or its tested combination) and the ESC allow"},
    {Constraint::kMaxAuw, "max_auw_g", Sense::kAtMost, "g", true, false, kNaN, Range::left_open(0, kMax),
     "all-up mass (off unless a limit is given)"},
    {Constraint::kMinFlightTime, "min_flight_time_min", Sense::kAtLeast, "min", true, false, kNaN,
     Range::left_open(0, 1e5), "hover flight time; set by required_flight_time_min for the objectives that need it"},
    {Constraint::kMaxCost, "max_cost_usd", Sense::kAtMost, "USD", true, false, kNaN, Range::left_open(0, kMax),
     "parts cost by the price model ([prices]); off unless a limit is given"},
    {Constraint::kMinPayload, "min_payload_g", Sense::kAtLeast, "g", true, false, kNaN, Range::closed(0, kMax),
     "payload carried (devices, their water and any extra payload); off unless a limit is given"},
    {Constraint::kMaxEmptyMass, "max_empty_mass_g", Sense::kAtMost, "g", true, false, kNaN, Range::left_open(0, kMax),
     "all-up mass without the payload (devices, water, extra payload); off unless a limit is given"},
    {Constraint::kMinThrustMargin, "min_thrust_margin", Sense::kAtLeast, "ratio", true, false, kNaN,
     Range::left_open(0, 1000),
     "full-throttle thrust of all rotors over the weight, as thrust_to_weight but without moving the point where "
     "the motor and ESC currents are checked (the thrust-margin axis of `heliodrone pareto`); off unless a limit "
     "is given"},
    {Constraint::kTakeoffMotorCurrent, "takeoff_motor_current", Sense::kAtMost, "share of rating", true, false, kNaN,
     Range::left_open(0, 10),
     "motor current in the steady take-off climb at [design.flight] climb_rate_m_s (end-of-flight voltage) over "
     "the motor's stated maximum current; off unless a limit is given"},
    {Constraint::kTakeoffEscCurrent, "takeoff_esc_current", Sense::kAtMost, "share of rating", true, false, kNaN,
     Range::left_open(0, 10),
     "motor current in the take-off climb over the ESC's burst rating (burst_current_a; the continuous "
     "max_current_a for an ESC that states none, listed in the notes); off unless a limit is given"},
    {Constraint::kTakeoffBatteryCurrent, "takeoff_battery_current", Sense::kAtLeast, "ratio", true, false, kNaN,
     Range::closed(1, 10),
     "the pack's burst current (burst_discharge_c x capacity; the continuous C-rating for a battery line whose "
     "packs do not all state one, listed in the notes) over the current drawn in the take-off climb; off unless "
     "a limit is given"},
    {Constraint::kGustThrustMargin, "gust_thrust_margin", Sense::kAtLeast, "ratio", true, false, kNaN,
     Range::closed(1, 1000),
     "full-throttle thrust of all rotors over the thrust that holds position in the steady wind plus a gust "
     "(sqrt(W^2 + D^2), D the airframe drag at [design.flight] wind_m_s + gust_m_s); off unless a limit is given"},
    {Constraint::kMinWindFlightTime, "min_wind_flight_time_min", Sense::kAtLeast, "min", true, false, kNaN,
     Range::left_open(0, 1e5),
     "flight time holding position in the steady wind [design.flight] wind_m_s (forward-flight power at that "
     "airspeed); the flight-time objective stays the calm hover's; off unless a limit is given"},
    {Constraint::kMinRange, "min_range_km", Sense::kAtLeast, "km", true, false, kNaN, Range::left_open(0, 1e4),
     "distance over the ground in level flight on a full battery, at the cruise speed within [design.flight] "
     "cruise_speed_min_m_s..cruise_speed_max_m_s that goes farthest, into a headwind of [design.flight] wind_m_s "
     "(0 when not given); the drone chooses the speed (a continuous variable of the leaf); off unless a limit is "
     "given"},
}};

}  // namespace

const char* to_string(Sense s) { return s == Sense::kAtLeast ? ">=" : "<="; }

std::span<const ConstraintDef> constraint_table() { return kTable; }

const ConstraintDef& constraint_def(Constraint c) { return kTable[static_cast<std::size_t>(c)]; }

std::optional<Constraint> constraint_by_key(std::string_view key) {
  for (const auto& d : kTable) {
    if (key == d.key) return d.id;
  }
  return std::nullopt;
}

ConstraintLimits::ConstraintLimits() {
  for (const auto& d : kTable) {
    auto& s = s_[index(d.id)];
    s.enabled = d.default_on;
    s.limit = d.default_limit;
  }
}

std::string ConstraintLimits::enable(Constraint c, double limit) {
  const auto& d = constraint_def(c);
  if (d.has_limit && !d.limit_range.contains(limit)) {
    return fmt::format("{} = {} is out of range, must be in {}", d.key, limit, d.limit_range.to_string());
  }
  auto& s = s_[index(c)];
  s.enabled = true;
  if (d.has_limit) s.limit = limit;
  return "";
}

double ConstraintLimits::thrust_factor_2to1() const {
  const double l = limit(Constraint::kThrustToWeight);
  return l > 0 ? l : 2.0;
}

bool ConstraintLimits::operator==(const ConstraintLimits& o) const {
  for (std::size_t i = 0; i < s_.size(); ++i) {
    const auto& a = s_[i];
    const auto& b = o.s_[i];
    if (a.enabled != b.enabled) return false;
    if (!(a.limit == b.limit || (std::isnan(a.limit) && std::isnan(b.limit)))) return false;
  }
  return true;
}

void finish_reduction(ReducedLimits& r) {
  // x^(2/3) by one cube root per bound (this runs for every node probe: a pow per constraint
  // was a fifth of a front's time).
  auto pow_2_3 = [](double x) {
    const double c = std::cbrt(x);
    return c * c;
  };
  if (std::isfinite(r.mass15_upper)) r.mass_upper_kg = std::min(r.mass_upper_kg, pow_2_3(r.mass15_upper));
  if (std::isfinite(r.gamma15)) r.gamma = std::min(r.gamma, pow_2_3(r.gamma15));
}

void reduce_constraint(Constraint c, const DesignProperties<double>& p, double limit, const ReductionInputs& in,
                       ReducedLimits& r) {
  auto mass_cap = [&](double bound) { r.mass_upper_kg = std::min(r.mass_upper_kg, bound); };
  auto current_cap = [&](double rating, double factor) {
    // factor x km m^1.5 <= limit x rating
    if (std::isfinite(rating)) r.mass15_upper = std::min(r.mass15_upper, limit * rating / (factor * in.km));
  };
  const double f15 = in.thrust_factor_2to1 * std::sqrt(in.thrust_factor_2to1);
  switch (c) {
    case Constraint::kThrustToWeight:
      if (std::isfinite(p.max_thrust_per_rotor_n))
        mass_cap(p.rotors * p.max_thrust_per_rotor_n / (in.gravity_m_s2 * limit));
      break;
    case Constraint::kBatteryCurrent:
      // C_rate C / 1000 >= L kc m^1.5
      r.gamma15 = std::min(r.gamma15, p.battery_max_discharge_c / (1000.0 * limit * in.kc));
      break;
    case Constraint::kMotorCurrentHover:
      current_cap(p.motor_max_current_a, 1.0);
      break;
    case Constraint::kMotorCurrent2to1:
      current_cap(p.motor_max_current_a, f15);
      break;
    case Constraint::kEscCurrentHover:
      current_cap(p.esc_max_current_a, 1.0);
      break;
    case Constraint::kEscCurrent2to1:
      current_cap(p.esc_max_current_a, f15);
      break;
    case Constraint::kCellVoltage:
      break;  // a compatibility of the items, checked when they are chosen
    case Constraint::kMaxAuw:
      mass_cap(limit / 1000.0);
      break;
    case Constraint::kMinFlightTime:
      // DoD 3.6 C / (kc m^1.5) >= 60 L
      r.gamma15 = std::min(r.gamma15, in.depth_of_discharge * 3.6 / (60.0 * limit * in.kc));
      break;
    case Constraint::kMaxCost:
      if (p.cost_fixed_usd > limit) {
        r.infeasible = true;
      } else if (p.battery_usd_per_mAh > 0) {
        r.capacity_upper_mAh = std::min(r.capacity_upper_mAh, (limit - p.cost_fixed_usd) / p.battery_usd_per_mAh);
      }
      break;
    case Constraint::kMinPayload:
      r.payload_lower_kg = std::max(r.payload_lower_kg, limit / 1000.0 - p.device_payload_kg);
      break;
    case Constraint::kMaxEmptyMass: {
      // Mass without payload = mass_fixed - device payload + intercept + slope C: a capacity cap.
      // At a node (bnb/box.hpp) mass_fixed holds the fewest devices' payload and device_payload_kg
      // the most devices', so the difference under-estimates every leaf's mass without payload:
      // the cap only loosens, and the node's bound stays safe.
      const double base_kg = p.mass_fixed_kg - p.device_payload_kg + p.battery_intercept_kg;
      const double room_kg = limit / 1000.0 - base_kg;
      if (room_kg < 0) {
        r.infeasible = true;
      } else if (p.battery_slope_kg_per_mAh > 0) {
        r.capacity_upper_mAh = std::min(r.capacity_upper_mAh, room_kg / p.battery_slope_kg_per_mAh);
      }
      break;
    }
    case Constraint::kMinThrustMargin:
      // The same mass cap as thrust_to_weight's; the 2:1 point stays where thrust_to_weight puts it.
      if (std::isfinite(p.max_thrust_per_rotor_n)) {
        mass_cap(p.rotors * p.max_thrust_per_rotor_n / (in.gravity_m_s2 * limit));
      }
      break;
    case Constraint::kGustThrustMargin:
      // n T_max >= L sqrt((g m)^2 + D^2)  <=>  g m <= sqrt((n T_max / L)^2 - D^2).
      if (std::isfinite(p.max_thrust_per_rotor_n)) {
        const double room = p.rotors * p.max_thrust_per_rotor_n / limit;
        if (room < p.gust_drag_n) {
          r.infeasible = true;
        } else {
          mass_cap(std::sqrt(room * room - p.gust_drag_n * p.gust_drag_n) / in.gravity_m_s2);
        }
      }
      break;
    case Constraint::kTakeoffMotorCurrent:
    case Constraint::kTakeoffEscCurrent:
    case Constraint::kTakeoffBatteryCurrent:
    case Constraint::kMinWindFlightTime:
    case Constraint::kMinRange:
      break;  // left out of the closed form (needs_flight_state)
  }
}

bool meets(Constraint c, double value, const ConstraintLimits& limits) {
  if (!limits.on(c) || std::isnan(value)) return true;
  return constraint_def(c).sense == Sense::kAtLeast ? value >= limits.limit(c) : value <= limits.limit(c);
}

CellVoltageCheck cell_voltage_check(int cells, int lo, int hi) {
  CellVoltageCheck c;
  c.cells = cells;
  c.lo = lo;
  c.hi = hi;
  c.outside = cells < lo ? lo - cells : (hi > 0 && cells > hi ? cells - hi : 0);
  c.at_bound = cells == lo || (hi > 0 && cells == hi);
  return c;
}

}  // namespace heliodrone
