#include "model/parameters.hpp"

#include <cmath>

#include <fmt/format.h>

#include "physics/atmosphere.hpp"

namespace heliodrone {
namespace {

constexpr double kMax = 1e308;

// A scalar parameter: its key path, unit, range (the formulation reader's for the same key: a
// test holds the two together) and where it lives in DesignParameters.
struct Scalar {
  const char* path;
  const char* unit;
  Range range;
  const char* meaning;
  double& (*ref)(DesignParameters&);
};

#define HD_REF(expr) [](DesignParameters& p) -> double& { return expr; }

const Scalar kScalars[] = {
    {"design.payload.device_g", "g", Range::non_negative(), "one cleaning device", HD_REF(p.device_g)},
    {"design.payload.water_g", "g", Range::non_negative(), "water per device", HD_REF(p.water_g)},
    {"design.payload.max_extra_g", "g", Range::positive(), "max-payload: upper bound on the extra payload",
     HD_REF(p.max_extra_g)},
    {"design.masses.frame_g", "g", Range::non_negative(), "fixed frame, flight controller and cabling",
     HD_REF(p.masses.frame_g)},
    {"design.masses.hub_g", "g", Range::non_negative(), "from-diameter frame: hub", HD_REF(p.masses.hub_g)},
    {"design.masses.tube_g_per_m", "g/m", Range::non_negative(), "from-diameter frame: arm tube",
     HD_REF(p.masses.tube_g_per_m)},
    {"design.masses.tubes_per_arm", "", Range::closed(0, 10), "from-diameter frame: tubes per arm",
     HD_REF(p.masses.tubes_per_arm)},
    {"design.masses.tip_clearance", "share of D", Range::closed(0, 5), "from-diameter frame: tip gap",
     HD_REF(p.masses.tip_clearance)},
    {"design.masses.fixed_g", "g", Range::non_negative(), "anything else carried", HD_REF(p.masses.fixed_g)},
    {"design.batteries.capacity_min_mAh", "mAh", Range::left_open(0, 1e7), "smallest capacity",
     HD_REF(p.capacity_min_mAh)},
    {"design.batteries.capacity_max_mAh", "mAh", Range::left_open(0, 1e7), "largest capacity",
     HD_REF(p.capacity_max_mAh)},
    {"design.batteries.capacity_step_mAh", "mAh", Range::closed(0, 1e6), "capacity step (0: continuous)",
     HD_REF(p.capacity_step_mAh)},
    {"design.pairing.loaded_rpm_fraction", "", Range::left_open(0, 1), "rule pairing: loaded rpm over Kv x V",
     HD_REF(p.loaded_rpm_fraction)},
    {"physics.air_density_kg_m3", "kg/m^3", Range::left_open(0, 10), "air density",
     HD_REF(p.physics.air_density_kg_m3)},
    {"physics.gravity_m_s2", "m/s^2", Range::left_open(0, 30), "gravity", HD_REF(p.physics.gravity_m_s2)},
    {"physics.lift_curve_slope_per_rad", "1/rad", Range::left_open(0, 10), "blade lift-curve slope",
     HD_REF(p.physics.lift_curve_slope_per_rad)},
    {"physics.figure_of_merit", "", Range::left_open(0, 1), "rotor figure of merit", HD_REF(p.physics.figure_of_merit)},
    {"physics.solidity", "", Range::left_open(0, 1), "rotor solidity", HD_REF(p.physics.solidity)},
    {"physics.cell_voltage_nominal_v", "V", Range::left_open(0, 5), "nominal cell voltage",
     HD_REF(p.physics.cell_voltage_nominal_v)},
    {"physics.cell_voltage_max_v", "V", Range::left_open(0, 5), "full cell voltage",
     HD_REF(p.physics.cell_voltage_max_v)},
    {"physics.cell_voltage_min_v", "V", Range::left_open(0, 5), "empty cell voltage",
     HD_REF(p.physics.cell_voltage_min_v)},
    {"physics.motor_current_share", "", Range::left_open(0, 1), "share of battery current reaching the motors",
     HD_REF(p.physics.motor_current_share)},
    {"physics.depth_of_discharge", "", Range::left_open(0, 1), "usable share of capacity",
     HD_REF(p.physics.depth_of_discharge)},
    {"physics.recharge_rate_c", "C", Range::left_open(0, 20), "recharge rate", HD_REF(p.physics.recharge_rate_c)},
    // The flight models' settings that the built items do not depend on: refresh()
    // re-derives the packs, extra power and full-throttle thrusts from them. The propulsion kind,
    // physics.esc_efficiency and physics.bench_air_density_kg_m3 are not here: the motor model
    // is fitted with them (Problem::build_models), so they need a new build.
    {"design.avionics_w", "W", Range::closed(0, 1e5), "avionics power at the battery, all flight",
     HD_REF(p.flight.avionics_w)},
    {"design.payload.electronics_w", "W", Range::closed(0, 1e5), "what the payload draws from the battery",
     HD_REF(p.flight.payload_electronics_w)},
    {"design.batteries.cell_resistance_ohm", "ohm", Range::closed(0, 1), "lipo: internal resistance of one cell",
     HD_REF(p.flight.cell_resistance_ohm)},
    {"design.batteries.cutoff_cell_voltage_v", "V", Range{0, 4.17, false, true},
     "lipo: loaded cell voltage that ends a flight", HD_REF(p.flight.cutoff_cell_voltage_v)},
    {"physics.max_duty", "", Range::left_open(0, 1), "motor model: share of the pack voltage at full throttle",
     HD_REF(p.flight.max_duty)},
    {"prices.motor_usd_per_g", "USD/g", Range::non_negative(), "motor without a price, by mass",
     HD_REF(p.prices.motor_usd_per_g)},
    {"prices.motor_usd", "USD", Range::non_negative(), "motor of unknown mass", HD_REF(p.prices.motor_usd)},
    {"prices.propeller_usd_per_in", "USD/in", Range::non_negative(), "propeller without a price, by diameter",
     HD_REF(p.prices.propeller_usd_per_in)},
    {"prices.esc_usd", "USD", Range::non_negative(), "ESC without a price", HD_REF(p.prices.esc_usd)},
    {"prices.battery_usd_per_mAh", "USD/mAh", Range::non_negative(), "battery family without pack prices",
     HD_REF(p.prices.battery_usd_per_mAh)},
    {"prices.frame_usd", "USD", Range::non_negative(), "frame, flight controller, cabling", HD_REF(p.prices.frame_usd)},
    {"prices.device_usd", "USD", Range::non_negative(), "one cleaning device", HD_REF(p.prices.device_usd)},
};
#undef HD_REF

const Scalar* find_scalar(std::string_view path) {
  for (const auto& s : kScalars) {
    if (path == s.path) return &s;
  }
  return nullptr;
}

constexpr std::string_view kAltitude = "physics.altitude_m";
constexpr std::string_view kTemperature = "physics.temperature_c";
const Range kAltitudeRange{-500, 11000, false, true};
const Range kTemperatureRange = Range::closed(-60, 60);

constexpr std::string_view kConstraintPrefix = "design.constraints.";
constexpr std::string_view kRequiredTime = "design.required_flight_time_min";
constexpr std::string_view kMaxDischarge = "design.batteries.max_discharge_c";
constexpr std::string_view kLinePrefix = "design.batteries.lines.";

// A constraint named by its key path (the required flight time is min_flight_time_min's limit).
std::optional<Constraint> constraint_of(std::string_view path) {
  if (path == kRequiredTime) return Constraint::kMinFlightTime;
  if (path.substr(0, kConstraintPrefix.size()) != kConstraintPrefix) return std::nullopt;
  auto c = constraint_by_key(path.substr(kConstraintPrefix.size()));
  if (c && !constraint_def(*c).has_limit) return std::nullopt;
  return c;
}

struct LineField {
  const char* key;
  const char* unit;
  Range range;
};
const LineField kLineFields[] = {
    {"intercept_g", "g", Range::non_negative()},
    {"slope_g_per_mAh", "g/mAh", Range::positive()},
    {"max_discharge_c", "C", Range::positive()},
    {"price_usd_per_mAh", "USD/mAh", Range::non_negative()},
};

double* line_value(DesignParameters& p, std::string_view path, const LineField** field) {
  if (path.substr(0, kLinePrefix.size()) != kLinePrefix) return nullptr;
  const auto rest = path.substr(kLinePrefix.size());
  const auto dot = rest.rfind('.');
  if (dot == std::string_view::npos) return nullptr;
  const auto name = rest.substr(0, dot), key = rest.substr(dot + 1);
  for (auto& line : p.lines) {
    if (line.name != name) continue;
    for (const auto& f : kLineFields) {
      if (key != f.key) continue;
      if (field) *field = &f;
      if (key == "intercept_g") return &line.intercept_g;
      if (key == "slope_g_per_mAh") return &line.slope_g_per_mAh;
      if (key == "max_discharge_c") return &line.max_discharge_c;
      if (!line.price_usd_per_mAh) line.price_usd_per_mAh = 0.0;
      return &*line.price_usd_per_mAh;
    }
  }
  return nullptr;
}

}  // namespace

std::string validate_limits(const ConstraintLimits& limits, const FlightModel& flight) {
  for (const auto& d : constraint_table()) {
    const auto& s = limits.setting(d.id);
    if (s.enabled && d.has_limit && !d.limit_range.contains(s.limit)) {
      return fmt::format("design.constraints.{} = {} is out of range, must be in {}", d.key, s.limit,
                         d.limit_range.to_string());
    }
  }
  // A constraint beyond hover switched on by a parameter (a --set, a batch case) on a problem
  // whose formulation gave none of its [design.flight] settings would run on zeros: refused.
  const auto& b = flight.beyond;
  for (Constraint c :
       {Constraint::kTakeoffMotorCurrent, Constraint::kTakeoffEscCurrent, Constraint::kTakeoffBatteryCurrent}) {
    if (limits.on(c) && !(b.climb_rate_m_s > 0)) {
      return fmt::format("design.constraints.{} needs [design.flight] climb_rate_m_s in the formulation",
                         constraint_def(c).key);
    }
  }
  if (limits.on(Constraint::kMinRange) && !(b.cruise_speed_max_m_s > 0)) {
    return "design.constraints.min_range_km needs [design.flight] cruise_speed_max_m_s in the formulation";
  }
  for (Constraint c : {Constraint::kGustThrustMargin, Constraint::kMinWindFlightTime, Constraint::kMinRange}) {
    if (limits.on(c) && !(b.frontal_area_m2 > 0 && b.drag_coefficient > 0)) {
      return fmt::format(
          "design.constraints.{} needs [design.flight] frontal_area_m2 and drag_coefficient in the "
          "formulation",
          constraint_def(c).key);
    }
  }
  return "";
}

std::string validate(const DesignParameters& p) {
  auto& mp = const_cast<DesignParameters&>(p);
  for (const auto& s : kScalars) {
    const double v = s.ref(mp);
    if (!s.range.contains(v))
      return fmt::format("{} = {} is out of range, must be in {}", s.path, v, s.range.to_string());
  }
  if (p.capacity_max_mAh < p.capacity_min_mAh) {
    return fmt::format("design.batteries.capacity_max_mAh = {} is below capacity_min_mAh = {}", p.capacity_max_mAh,
                       p.capacity_min_mAh);
  }
  if (!(p.physics.cell_voltage_min_v <= p.physics.cell_voltage_nominal_v &&
        p.physics.cell_voltage_nominal_v <= p.physics.cell_voltage_max_v)) {
    return "physics.cell_voltage_nominal_v: cell voltages must satisfy min <= nominal <= max";
  }
  if (p.max_discharge_c && !(*p.max_discharge_c > 0 && std::isfinite(*p.max_discharge_c))) {
    return fmt::format("{} = {} must be a positive number", kMaxDischarge, *p.max_discharge_c);
  }
  if (auto why = validate_limits(p.limits, p.flight); !why.empty()) return why;
  for (const auto& line : p.lines) {
    if (!(line.slope_g_per_mAh > 0) || !(line.intercept_g >= 0) || !(line.max_discharge_c > 0)) {
      return fmt::format(
          "design.batteries.lines.{}: slope_g_per_mAh and max_discharge_c must be > 0 and intercept_g "
          ">= 0",
          line.name);
    }
  }
  return "";
}

std::vector<ParameterDef> parameter_table(const DesignParameters& p) {
  std::vector<ParameterDef> out;
  for (const auto& s : kScalars) out.push_back({s.path, s.unit, s.range, s.meaning});
  out.push_back({std::string(kMaxDischarge), "C", Range::positive(), "C-rating of every battery family"});
  out.push_back({std::string(kAltitude), "m", kAltitudeRange, "site altitude (sets the air density, ISA)"});
  out.push_back({std::string(kTemperature), "deg C", kTemperatureRange, "site temperature (sets the air density)"});
  out.push_back({std::string(kRequiredTime), "min", constraint_def(Constraint::kMinFlightTime).limit_range,
                 "required hover flight time (min_flight_time_min's limit)"});
  for (const auto& d : constraint_table()) {
    if (d.has_limit) out.push_back({std::string(kConstraintPrefix) + d.key, d.unit, d.limit_range, d.meaning});
  }
  for (const auto& line : p.lines) {
    for (const auto& f : kLineFields) {
      out.push_back({std::string(kLinePrefix) + line.name + "." + f.key, f.unit, f.range, "own battery line"});
    }
  }
  return out;
}

std::optional<double> get_parameter(const DesignParameters& p, std::string_view path) {
  auto& mp = const_cast<DesignParameters&>(p);
  if (const Scalar* s = find_scalar(path)) return s->ref(mp);
  if (auto c = constraint_of(path)) return p.limits.limit(*c);
  if (path == kMaxDischarge) return p.max_discharge_c;
  if (path == kAltitude) return std::isnan(p.physics.altitude_m) ? 0.0 : p.physics.altitude_m;
  if (path == kTemperature) {
    const double alt = std::isnan(p.physics.altitude_m) ? 0.0 : p.physics.altitude_m;
    return std::isnan(p.physics.temperature_c) ? isa_temperature_k(alt) - 273.15 : p.physics.temperature_c;
  }
  DesignParameters copy = p;  // line_value may create an absent price
  if (double* v = line_value(copy, path, nullptr)) return *v;
  return std::nullopt;
}

std::string set_parameter(DesignParameters& p, std::string_view path, double value) {
  if (!std::isfinite(value)) return fmt::format("{} = {} is not a finite number", path, value);
  if (const Scalar* s = find_scalar(path)) {
    if (!s->range.contains(value))
      return fmt::format("{} = {} is out of range, must be in {}", path, value, s->range.to_string());
    s->ref(p) = value;
    return "";
  }
  if (auto c = constraint_of(path)) {
    if (!p.limits.enable(*c, value).empty()) {
      return fmt::format("{} = {} is out of range, must be in {}", path, value,
                         constraint_def(*c).limit_range.to_string());
    }
    return "";
  }
  if (path == kMaxDischarge) {
    if (!(value > 0)) return fmt::format("{} = {} must be > 0", path, value);
    p.max_discharge_c = value;
    return "";
  }
  if (path == kAltitude || path == kTemperature) {
    const Range& r = path == kAltitude ? kAltitudeRange : kTemperatureRange;
    if (!r.contains(value)) return fmt::format("{} = {} is out of range, must be in {}", path, value, r.to_string());
    auto& c = p.physics;
    if (std::isnan(c.altitude_m)) c.altitude_m = 0;
    (path == kAltitude ? c.altitude_m : c.temperature_c) = value;
    c.air_density_kg_m3 = site_air_density_kg_m3(c.altitude_m, c.temperature_c);
    return "";
  }
  const LineField* field = nullptr;
  if (double* v = line_value(p, path, &field)) {
    if (!field->range.contains(value)) {
      return fmt::format("{} = {} is out of range, must be in {}", path, value, field->range.to_string());
    }
    *v = value;
    return "";
  }
  return fmt::format("'{}' is not a parameter a built problem can be re-solved with", path);
}

}  // namespace heliodrone
