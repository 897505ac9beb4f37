#pragma once
// The constraint table: every constraint of the design card, defined once. Each entry has its
// formulation key ([design.constraints].<key>, also its name in reports), sense, unit, default
// limit and switch, the limits allowed, and in the functions below (one case per constraint)
// how it is evaluated:
//   constraint_value  its value at a design, in the limit's units (reports, re-checks);
//   constraint_row    a row g <= 0 that is convex in capacity and extra payload (the NLPs:
//                     node relaxations, Bonmin);
//   reduce_constraint the bound it puts on the mass, capacity or payload at fixed properties
//                     (the exact leaf solve, bnb/relaxed_solve.hpp).
// The formulation reader, the problem, the node relaxation, the re-check, the reports and the
// Bonmin model all go through this table; adding a constraint is one entry, one case in each
// function, and its tests.

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "../core/dual.hpp"
#include "../core/error.hpp"
#include "../core/range.hpp"
#include "design_model.hpp"

namespace heliodrone {

enum class Constraint {
  kThrustToWeight,     // full-throttle thrust per rotor over its share of the weight >= limit
  kBatteryCurrent,     // C-rating x capacity over the drawn current >= limit
  kMotorCurrentHover,  // motor current at hover over the motor's rating <= limit
  kMotorCurrent2to1,   // the same at the thrust-ratio point
  kEscCurrentHover,    // motor current at hover over the ESC's continuous rating <= limit
  kEscCurrent2to1,     // the same at the thrust-ratio point
  kCellVoltage,        // the pack's cell count within the motor's and the ESC's range (on/off)
  kMaxAuw,             // all-up mass <= limit [g]
  kMinFlightTime,      // hover flight time >= limit [min]
  kMaxCost,            // parts cost <= limit [USD]
  kMinPayload,         // payload (devices, water, extra) >= limit [g]
  kMaxEmptyMass,       // all-up mass without the payload <= limit [g]
  kMinThrustMargin,    // full-throttle thrust over weight >= limit [ratio]; unlike thrust_to_weight it does
                       // not move the "2:1 point" of the current checks (a Pareto axis, not a design rule)
  // Flight beyond hover (take-off, gusts, wind; off unless a formulation asks; settings in
  // [design.flight], model/flight_model.hpp FlightBeyondHover):
  kTakeoffMotorCurrent,    // motor current in the take-off climb over the motor's rating <= limit
  kTakeoffEscCurrent,      // the same over the ESC's burst rating (continuous when none is stated) <= limit
  kTakeoffBatteryCurrent,  // burst C-rating x capacity over the pack current in the climb >= limit
  kGustThrustMargin,       // full-throttle thrust over the thrust to hold position in wind + gust >= limit
  kMinWindFlightTime,      // flight time holding position in the steady wind >= limit [min]
  kMinRange,               // level-flight distance on a full battery at the best cruise speed >= limit [km]
};
inline constexpr int kNumConstraints = 19;

// The constraints of flight beyond hover. With any of them on, a leaf is solved by the certified
// leaf solve (bnb/leaf_solve.hpp) on the flight model's state (model/flight_model.hpp), also
// under the thesis models (so Bonmin, whose model is the closed form, refuses the problem rather
// than drop them; sensitivity and Pareto take the certified leaf solve). needs_flight_state:
// the take-off, wind and range ones, whose values the thesis's design_state does not have; the
// node relaxations leave them out (a relaxation with fewer constraints still bounds every leaf
// below it). The gust margin is kept in the node relaxations, as the mass cap it is
// (reduce_constraint).
inline bool is_beyond_hover(Constraint c) {
  return c == Constraint::kTakeoffMotorCurrent || c == Constraint::kTakeoffEscCurrent ||
         c == Constraint::kTakeoffBatteryCurrent || c == Constraint::kMinWindFlightTime ||
         c == Constraint::kGustThrustMargin || c == Constraint::kMinRange;
}
inline bool needs_flight_state(Constraint c) { return is_beyond_hover(c) && c != Constraint::kGustThrustMargin; }

enum class Sense { kAtLeast, kAtMost };
const char* to_string(Sense s);  // ">=", "<="

struct ConstraintDef {
  Constraint id;
  const char* key;  // [design.constraints] key and report name
  Sense sense;
  const char* unit;  // of value and limit
  bool has_limit;    // false: a switch only (cell_voltage)
  bool default_on;
  double default_limit;  // NaN when there is none (the constraint is then off until a limit is given)
  Range limit_range;     // allowed limits
  const char* meaning;
};

std::span<const ConstraintDef> constraint_table();
const ConstraintDef& constraint_def(Constraint c);
std::optional<Constraint> constraint_by_key(std::string_view key);
inline const char* to_string(Constraint c) { return constraint_def(c).key; }
inline bool is_lower_limit(Constraint c) { return constraint_def(c).sense == Sense::kAtLeast; }

struct ConstraintSetting {
  bool enabled = false;
  double limit = std::numeric_limits<double>::quiet_NaN();  // in the constraint's unit
  SourcePos where;                                          // where the formulation set it (empty: the table's default)
};

// The switch and limit of every constraint. Starts from the table's defaults.
class ConstraintLimits {
 public:
  ConstraintLimits();
  bool on(Constraint c) const { return s_[index(c)].enabled; }
  double limit(Constraint c) const { return s_[index(c)].limit; }
  const ConstraintSetting& setting(Constraint c) const { return s_[index(c)]; }
  ConstraintSetting& setting(Constraint c) { return s_[index(c)]; }
  // Switches on with a limit; "" when valid, else why not (limit outside the table's range).
  std::string enable(Constraint c, double limit);
  void disable(Constraint c) { s_[index(c)].enabled = false; }
  // Thrust over hover thrust at the "2:1 point" where the motor and ESC currents are checked:
  // the thrust-ratio limit, also when the thrust-ratio check itself is off.
  double thrust_factor_2to1() const;
  // True when a constraint of flight beyond hover is on (is_beyond_hover).
  bool any_beyond_hover() const {
    for (int i = 0; i < kNumConstraints; ++i) {
      if (s_[static_cast<std::size_t>(i)].enabled && is_beyond_hover(static_cast<Constraint>(i))) return true;
    }
    return false;
  }
  bool operator==(const ConstraintLimits& o) const;

 private:
  static std::size_t index(Constraint c) { return static_cast<std::size_t>(c); }
  std::array<ConstraintSetting, kNumConstraints> s_;
};

// Scales that make the NLP rows O(1) (positive constants, fixed for one solve).
struct ConstraintScales {
  double mass_kg = 10;
  double current_a = 100;
  double cost_usd = 1000;
};

// Whether a continuous constraint can bind for these properties: a rating or a thrust the
// catalogue does not state never binds; cell_voltage is a compatibility of the catalogue
// choice, not a continuous constraint (its value comes from cell_voltage_check).
template <class T>
bool applies(Constraint c, const DesignProperties<T>& p) {
  auto finite = [](const T& v) { return std::isfinite(value_of(v)); };
  switch (c) {
    case Constraint::kThrustToWeight:
    case Constraint::kMinThrustMargin:
      return finite(p.max_thrust_per_rotor_n);
    case Constraint::kMotorCurrentHover:
    case Constraint::kMotorCurrent2to1:
      return finite(p.motor_max_current_a);
    case Constraint::kEscCurrentHover:
    case Constraint::kEscCurrent2to1:
      return finite(p.esc_max_current_a);
    case Constraint::kTakeoffMotorCurrent:
      return finite(p.motor_max_current_a);
    case Constraint::kTakeoffEscCurrent:
      return finite(p.esc_burst_current_a);
    case Constraint::kGustThrustMargin:
      return finite(p.max_thrust_per_rotor_n);
    case Constraint::kCellVoltage:
      return false;
    default:
      return true;
  }
}

// The constraint's value at a state, in its unit.
template <class T>
T constraint_value(Constraint c, const DesignProperties<T>& p, const DesignState<T>& s) {
  switch (c) {
    case Constraint::kThrustToWeight:
      return p.max_thrust_per_rotor_n / s.thrust_per_rotor_n;
    case Constraint::kBatteryCurrent:
      return s.battery_max_current_a / s.battery_current_a;
    case Constraint::kMotorCurrentHover:
      return s.motor_current_a / p.motor_max_current_a;
    case Constraint::kMotorCurrent2to1:
      return s.motor_current_2to1_a / p.motor_max_current_a;
    case Constraint::kEscCurrentHover:
      return s.motor_current_a / p.esc_max_current_a;
    case Constraint::kEscCurrent2to1:
      return s.motor_current_2to1_a / p.esc_max_current_a;
    case Constraint::kCellVoltage:
      return T(std::numeric_limits<double>::quiet_NaN());
    case Constraint::kMaxAuw:
      return s.auw_kg * 1000.0;
    case Constraint::kMinFlightTime:
      return s.flight_time_s / 60.0;
    case Constraint::kMaxCost:
      return s.cost_usd;
    case Constraint::kMinPayload:
      return s.payload_kg * 1000.0;
    case Constraint::kMaxEmptyMass:
      return (s.auw_kg - s.payload_kg) * 1000.0;
    case Constraint::kMinThrustMargin:
      return p.max_thrust_per_rotor_n / s.thrust_per_rotor_n;
    case Constraint::kTakeoffMotorCurrent:
      return s.takeoff_motor_current_a / p.motor_max_current_a;
    case Constraint::kTakeoffEscCurrent:
      return s.takeoff_motor_current_a / p.esc_burst_current_a;
    case Constraint::kTakeoffBatteryCurrent:
      return s.battery_burst_current_a / s.takeoff_battery_current_a;
    case Constraint::kGustThrustMargin:
      return p.rotors * p.max_thrust_per_rotor_n / s.gust_thrust_n;
    case Constraint::kMinWindFlightTime:
      return s.wind_flight_time_s / 60.0;
    case Constraint::kMinRange:
      return s.range_m / 1000.0;
  }
  return T(0.0);
}

// g <= 0, convex in capacity and extra payload: the thrust, current, mass and cost rows are
// affine or convex in the mass (affine in both variables); the C-rating and flight-time rows are
// multiplied out (L I - C rate x capacity, with I convex) so they stay convex.
template <class T>
T constraint_row(Constraint c, const DesignProperties<T>& p, const DesignState<T>& s, double limit,
                 const ConstraintScales& scale) {
  switch (c) {
    case Constraint::kThrustToWeight:
      // In newtons per rotor, scaled by the weight of scale.mass_kg shared by the rotors.
      return (limit * s.thrust_per_rotor_n - p.max_thrust_per_rotor_n) * p.rotors / (9.81 * scale.mass_kg);
    case Constraint::kBatteryCurrent:
      return (limit * s.battery_current_a - s.battery_max_current_a) / scale.current_a;
    case Constraint::kMotorCurrentHover:
      return (s.motor_current_a - limit * p.motor_max_current_a) / scale.current_a;
    case Constraint::kMotorCurrent2to1:
      return (s.motor_current_2to1_a - limit * p.motor_max_current_a) / scale.current_a;
    case Constraint::kEscCurrentHover:
      return (s.motor_current_a - limit * p.esc_max_current_a) / scale.current_a;
    case Constraint::kEscCurrent2to1:
      return (s.motor_current_2to1_a - limit * p.esc_max_current_a) / scale.current_a;
    case Constraint::kCellVoltage:
      return T(0.0);
    case Constraint::kMaxAuw:
      return (s.auw_kg - limit / 1000.0) / scale.mass_kg;
    case Constraint::kMinFlightTime:
      // t >= L  <=>  60 L I - t I <= 0, and t I is linear in capacity.
      return (60.0 * limit * s.battery_current_a - s.flight_time_s * s.battery_current_a) / (scale.current_a * 60.0);
    case Constraint::kMaxCost:
      return (s.cost_usd - limit) / scale.cost_usd;
    case Constraint::kMinPayload:
      return (limit / 1000.0 - s.payload_kg) / scale.mass_kg;
    // Affine in capacity: the mass without payload does not depend on the extra payload.
    case Constraint::kMaxEmptyMass:
      return (s.auw_kg - s.payload_kg - limit / 1000.0) / scale.mass_kg;
    case Constraint::kMinThrustMargin:
      return (limit * s.thrust_per_rotor_n - p.max_thrust_per_rotor_n) * p.rotors / (9.81 * scale.mass_kg);
    case Constraint::kTakeoffMotorCurrent:
      return (s.takeoff_motor_current_a - limit * p.motor_max_current_a) / scale.current_a;
    case Constraint::kTakeoffEscCurrent:
      return (s.takeoff_motor_current_a - limit * p.esc_burst_current_a) / scale.current_a;
    case Constraint::kTakeoffBatteryCurrent:
      return (limit * s.takeoff_battery_current_a - s.battery_burst_current_a) / scale.current_a;
    case Constraint::kGustThrustMargin:
      // sqrt(W^2 + D^2) is convex in the mass.
      return (limit * s.gust_thrust_n - p.rotors * p.max_thrust_per_rotor_n) / (9.81 * scale.mass_kg);
    case Constraint::kMinWindFlightTime:
      return (60.0 * limit * s.battery_current_a - s.wind_flight_time_s * s.battery_current_a) /
             (scale.current_a * 60.0);
    case Constraint::kMinRange:
      // Only in the leaf NLP (needs_flight_state), which needs no convexity: relative shortfall.
      return (limit - s.range_m / 1000.0) / limit;
  }
  return T(0.0);
}

// The rows of every enabled constraint that applies, in table order (`kinds` gets each row's
// constraint). The NLPs (node relaxations, Bonmin) build their constraint vectors with this;
// their state is the thesis's design_state, which has no take-off or wind fields, so those
// constraints are left out (needs_flight_state; Bonmin refuses problems that have them on).
template <class T>
void append_constraint_rows(const DesignProperties<T>& p, const DesignState<T>& s, const ConstraintLimits& limits,
                            const ConstraintScales& scale, std::vector<T>& rows, std::vector<Constraint>* kinds) {
  for (const auto& d : constraint_table()) {
    if (!limits.on(d.id) || d.id == Constraint::kCellVoltage || !applies(d.id, p)) continue;
    if (needs_flight_state(d.id)) continue;
    rows.push_back(constraint_row<T>(d.id, p, s, limits.limit(d.id), scale));
    if (kinds) kinds->push_back(d.id);
  }
}

// What the constraints reduce to at fixed properties, with m = a + b C the mass, and the motor
// and battery currents km m^1.5 and kc m^1.5 (momentum theory):
//   m <= mass_upper               thrust ratio and margin, motor and ESC currents, all-up mass
//   m <= gamma C^(2/3)            C-rating and flight time (kc m^1.5 <= k C)
//   C <= capacity_upper           cost, mass without payload
//   payload >= payload_lower_kg   payload
struct ReducedLimits {
  double mass_upper_kg = kUnlimited;
  double gamma = kUnlimited;
  // The current and flight-time bounds as bounds on m^1.5 (m^1.5 <= mass15_upper, m^1.5 <=
  // gamma15 C), taken to the 2/3 power once for all of them by finish_reduction.
  double mass15_upper = kUnlimited;
  double gamma15 = kUnlimited;
  double capacity_upper_mAh = kUnlimited;
  double payload_lower_kg = -kUnlimited;
  bool infeasible = false;  // a constraint no capacity can meet (cost of the other parts alone)
};

struct ReductionInputs {
  double km = 0;  // motor current per kg^1.5 [A]
  double kc = 0;  // battery current per kg^1.5 [A]
  double thrust_factor_2to1 = 2;
  double depth_of_discharge = 1;
  double gravity_m_s2 = 9.81;
};
// The take-off and wind constraints reduce to nothing here (left out of the node relaxations:
// see needs_flight_state); the gust margin to the mass cap g m <= sqrt((n T_max / L)^2 - D^2).

void reduce_constraint(Constraint c, const DesignProperties<double>& p, double limit, const ReductionInputs& in,
                       ReducedLimits& r);
// After the last reduce_constraint: mass_upper_kg and gamma take the m^1.5 bounds in.
void finish_reduction(ReducedLimits& r);

// The cell_voltage check of a catalogue choice: the pack's cell count against the range the
// motor (or its tested combination) and the ESC allow (0: not stated). Reported as the cells
// outside the range (0 when inside).
// True when the constraint is off or `value` meets its limit (a NaN value, unknown, passes).
bool meets(Constraint c, double value, const ConstraintLimits& limits);

struct CellVoltageCheck {
  int cells = 0, lo = 0, hi = 0;  // hi 0: no upper bound stated
  double outside = 0;
  bool at_bound = false;
};
CellVoltageCheck cell_voltage_check(int cells, int lo, int hi);

}  // namespace heliodrone
