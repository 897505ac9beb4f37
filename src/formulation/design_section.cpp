#include "formulation/design_section.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace heliodrone {

namespace {

std::vector<int> read_counts(const TomlTable& t, const char* key, std::vector<int> fallback, int lo, int hi) {
  std::vector<long long> def(fallback.begin(), fallback.end());
  auto v = t.integers_or(key, def, lo, hi);
  if (v.empty()) t.fail(key, "must not be empty");
  std::vector<int> out(v.begin(), v.end());
  std::sort(out.begin(), out.end());
  if (std::adjacent_find(out.begin(), out.end()) != out.end()) t.fail(key, "lists a value twice");
  return out;
}

void read_filter(const TomlTable& t, ItemFilter& f) {
  f.ids_where = t.pos("ids");
  f.makers_where = t.pos("makers");
  f.ids = t.strings_or("ids", {});
  f.makers = t.strings_or("makers", {});
  f.price_max_usd = t.optional_number("price_max_usd", Range::positive());
  f.mass_max_g = t.optional_number("mass_max_g", Range::positive());
}

// A constraint key: `false` switches it off, `true` keeps the default limit, a number sets it.
void read_switch(const TomlTable& t, const ConstraintDef& def, ConstraintLimits& limits) {
  if (!t.contains(def.key)) return;
  auto& s = limits.setting(def.id);
  s.where = t.pos(def.key);
  const toml::node* node = t.raw(def.key);
  if (auto b = node->as_boolean()) {
    s.enabled = b->get();
    if (s.enabled && def.has_limit && std::isnan(s.limit)) t.fail(def.key, "needs a limit: give a number, not true");
    return;
  }
  if (!def.has_limit) t.fail(def.key, "is a switch: give true or false");
  s.limit = t.number(def.key, def.limit_range);
  s.enabled = true;
}

// [design.flight]: the settings of the take-off, wind and gust constraints. Each is needed by a
// constraint that is on and refused otherwise (a setting no constraint reads would be ignored).
void read_flight_beyond_hover(const TomlTable& design, const ConstraintLimits& c, FlightBeyondHover& b) {
  const bool takeoff = c.on(Constraint::kTakeoffMotorCurrent) || c.on(Constraint::kTakeoffEscCurrent) ||
                       c.on(Constraint::kTakeoffBatteryCurrent);
  const bool gust = c.on(Constraint::kGustThrustMargin);
  const bool wind = c.on(Constraint::kMinWindFlightTime);
  const bool range = c.on(Constraint::kMinRange);
  const auto t = design.table_or_empty("flight");
  auto needed = [&](const char* key, bool used, const char* users, Range range, double& out) {
    if (used) {
      if (!t.contains(key)) {
        design.fail("constraints", fmt::format("{} needs [design.flight] {}", users, key));
      }
      out = t.number(key, range);
    } else if (t.contains(key)) {
      t.fail(key, fmt::format("only used with {} on in [design.constraints]", users));
    }
  };
  needed("climb_rate_m_s", takeoff, "takeoff_motor_current, takeoff_esc_current or takeoff_battery_current",
         Range::left_open(0, 20), b.climb_rate_m_s);
  needed("gust_m_s", gust, "gust_thrust_margin", Range::closed(0, 50), b.gust_m_s);
  if ((gust || range) && !wind) {
    // The gust on calm air, the range in still air, unless stated (the report shows the wind).
    b.wind_m_s = t.number_or("wind_m_s", 0.0, Range::closed(0, 50));
  } else {
    needed("wind_m_s", wind, "min_wind_flight_time_min", Range::closed(0, 50), b.wind_m_s);
  }
  const char* drag_users = "gust_thrust_margin, min_wind_flight_time_min or min_range_km";
  needed("frontal_area_m2", gust || wind || range, drag_users, Range::left_open(0, 100), b.frontal_area_m2);
  needed("drag_coefficient", gust || wind || range, drag_users, Range::left_open(0, 5), b.drag_coefficient);
  // The level-flight model leaves the profile power's growth with advance ratio out (under 1 %
  // of the power to about 15 m/s on these rotors: model/flight_model.hpp), so faster cruise is refused.
  needed("cruise_speed_max_m_s", range, "min_range_km", Range::left_open(0, 15), b.cruise_speed_max_m_s);
  if (range) {
    b.cruise_speed_min_m_s = t.number_or("cruise_speed_min_m_s", 0.0, Range::closed(0, 15));
    if (b.cruise_speed_min_m_s > b.cruise_speed_max_m_s) {
      t.fail("cruise_speed_min_m_s",
             fmt::format("{} is above cruise_speed_max_m_s = {}", b.cruise_speed_min_m_s, b.cruise_speed_max_m_s));
    }
  } else if (t.contains("cruise_speed_min_m_s")) {
    t.fail("cruise_speed_min_m_s", "only used with min_range_km on in [design.constraints]");
  }
}

BatteryLine read_line(const TomlTable& t, const std::string& name) {
  BatteryLine l;
  l.name = name;
  l.where = t.pos("slope_g_per_mAh");
  l.cells = static_cast<int>(t.integer("cells", 1, 32));
  l.intercept_g = t.number("intercept_g", Range::non_negative());
  l.slope_g_per_mAh = t.number("slope_g_per_mAh", Range::positive());
  l.max_discharge_c = t.number("max_discharge_c", Range::positive());
  l.price_usd_per_mAh = t.optional_number("price_usd_per_mAh", Range::non_negative());
  l.capacity_min_mAh = t.number_or("capacity_min_mAh", 0, Range::closed(0, 1e7));
  l.capacity_max_mAh = t.number_or("capacity_max_mAh", 0, Range::closed(0, 1e7));
  if (l.capacity_max_mAh > 0 && l.capacity_max_mAh < l.capacity_min_mAh) {
    t.fail("capacity_max_mAh",
           fmt::format("{} is below capacity_min_mAh = {}", l.capacity_max_mAh, l.capacity_min_mAh));
  }
  return l;
}

}  // namespace

DesignSpec read_design_section(const TomlTable& table, const ConstraintLimits& limits, PropulsionKind propulsion) {
  DesignSpec d;
  d.flight.propulsion = propulsion;
  d.constraints = limits;
  d.where = table.pos("objective");
  d.objective_where = table.pos("objective");
  std::vector<std::string> names;
  for (const auto& o : objective_table()) names.push_back(o.name);
  d.objective = *objective_by_name(table.choice_or("objective", "max-flight-time", names));
  d.rotors = read_counts(table, "rotors", d.rotors, 3, 16);

  if (d.objective == DesignObjective::kMaxScreeningScore) {
    if (table.contains("screening_capacities_mAh")) {
      d.screening_capacities_mAh = table.numbers("screening_capacities_mAh", Range::left_open(0, 1e7));
    } else if (auto s = table.optional_table("screening")) {
      const double from = s->number("from_mAh", Range::left_open(0, 1e7));
      const double to = s->number("to_mAh", Range::left_open(0, 1e7));
      const long long count = s->integer("count", 1, 100000);
      if (to < from) s->fail("to_mAh", fmt::format("{} is below from_mAh = {}", to, from));
      for (long long i = 0; i < count; ++i) {
        d.screening_capacities_mAh.push_back(
            count == 1 ? from : from + (to - from) * static_cast<double>(i) / static_cast<double>(count - 1));
      }
    } else {
      table.fail("objective", "max-screening-score needs screening_capacities_mAh or a [design.screening] table");
    }
    if (d.screening_capacities_mAh.empty()) table.fail("screening_capacities_mAh", "must not be empty");
  } else {
    if (table.contains("screening_capacities_mAh") || table.contains("screening")) {
      table.fail(table.contains("screening") ? "screening" : "screening_capacities_mAh",
                 "only used by objective = \"max-screening-score\"");
    }
  }

  // The frame has no default: a drone of motors, battery and payload alone is not a drone.
  auto masses = table.optional_table("masses");
  if (!masses) {
    table.fail("masses",
               "missing [design.masses]: give frame_g (frame, flight controller and cabling; the thesis's "
               "reference build has 1971 g) or frame = \"from-diameter\" with hub_g");
  }
  {
    const auto& t = masses;
    const std::string frame = t->choice_or("frame", "fixed", {"fixed", "from-diameter"});
    d.masses.frame_from_diameter = frame == "from-diameter";
    if (d.masses.frame_from_diameter) {
      d.masses.hub_g = t->number("hub_g", Range::non_negative());
      d.masses.tube_g_per_m = t->number_or("tube_g_per_m", 45, Range::non_negative());
      d.masses.tubes_per_arm = t->number_or("tubes_per_arm", 1, Range::closed(0, 10));
      d.masses.tip_clearance = t->number_or("tip_clearance", 0.1, Range::closed(0, 5));
      if (t->contains("frame_g")) t->fail("frame_g", "frame = \"from-diameter\" grows the frame from hub_g and tubes");
    } else {
      for (const char* k : {"hub_g", "tube_g_per_m", "tubes_per_arm", "tip_clearance"}) {
        if (t->contains(k)) t->fail(k, "only used with frame = \"from-diameter\"");
      }
      d.masses.frame_g = t->number("frame_g", Range::non_negative());
    }
    d.masses.fixed_g = t->number_or("fixed_g", 0, Range::non_negative());
  }

  {
    const auto t = table.table_or_empty("payload");
    d.payload.device_g = t.number_or("device_g", d.payload.device_g, Range::non_negative());
    d.payload.water_g = t.number_or("water_g", d.payload.water_g, Range::non_negative());
    d.payload.devices = read_counts(t, "devices", d.payload.devices, 0, 64);
    d.payload.max_extra_g = t.number_or("max_extra_g", d.payload.max_extra_g, Range::positive());
    d.flight.payload_electronics_w = t.number_or("electronics_w", 0.0, Range::closed(0, 1e5));
  }

  if (auto t = table.optional_table("motors")) {
    read_filter(*t, d.motors);
    d.motors.kv_min = t->optional_number("kv_min", Range::positive());
    d.motors.kv_max = t->optional_number("kv_max", Range::positive());
  }
  if (auto t = table.optional_table("propellers")) {
    read_filter(*t, d.propellers);
    d.propellers.diameter_min_in = t->optional_number("diameter_min_in", Range::positive());
    d.propellers.diameter_max_in = t->optional_number("diameter_max_in", Range::positive());
  }
  if (auto t = table.optional_table("escs")) {
    d.escs.virtual_esc = t->boolean_or("virtual", false);
    if (d.escs.virtual_esc) {
      d.escs.virtual_mass_g = t->number("mass_g", Range::non_negative());
      d.escs.virtual_price_usd = t->number_or("price_usd", 0, Range::non_negative());
      for (const char* k : {"ids", "makers", "price_max_usd", "mass_max_g", "current_min_a"}) {
        if (t->contains(k)) t->fail(k, "a virtual ESC takes no catalogue filter");
      }
    } else {
      read_filter(*t, d.escs);
      d.escs.current_min_a = t->optional_number("current_min_a", Range::positive());
    }
  }
  {
    const auto batteries = table.table_or_empty("batteries");
    const auto* t = &batteries;
    auto& b = d.batteries;
    if (auto lines = t->optional_table("lines")) {
      for (const auto& name : lines->keys()) {
        if (name == "catalog" || name == "thesis-12s") {
          lines->fail(name, "is a built-in family's name; choose another");
        }
        b.lines.push_back(read_line(lines->table(name), name));
      }
    }
    b.families_where = t->pos("families");
    b.families = t->strings_or("families", b.families);
    if (b.families.empty()) t->fail("families", "must not be empty");
    for (const auto& f : b.families) {
      const bool own = std::any_of(b.lines.begin(), b.lines.end(), [&](const BatteryLine& l) { return l.name == f; });
      if (f != "catalog" && f != "thesis-12s" && !own) {
        std::string list = "catalog, thesis-12s";
        for (const auto& l : b.lines) list += ", " + l.name;
        t->fail("families",
                fmt::format("'{}' is not one of: {} (own lines go in [design.batteries.lines.NAME])", f, list));
      }
    }
    if (t->contains("cells")) {
      b.cells = read_counts(*t, "cells", {1}, 1, 32);
    } else {
      t->mark_known("cells");  // all cell counts
    }
    b.max_discharge_c = t->optional_number("max_discharge_c", Range::positive());
    b.capacity_min_mAh = t->number_or("capacity_min_mAh", b.capacity_min_mAh, Range::left_open(0, 1e7));
    b.capacity_max_mAh = t->number_or("capacity_max_mAh", b.capacity_max_mAh, Range::left_open(0, 1e7));
    if (b.capacity_max_mAh < b.capacity_min_mAh) {
      t->fail("capacity_max_mAh",
              fmt::format("{} is below capacity_min_mAh = {}", b.capacity_max_mAh, b.capacity_min_mAh));
    }
    b.capacity_step_mAh = t->number_or("capacity_step_mAh", 0, Range::closed(0, 1e6));
    b.allow_extrapolation = t->boolean_or("allow_extrapolation", false);
    // The battery model: the thesis's (nominal voltage, usable share) or a LiPo pack.
    auto& fm = d.flight;
    fm.battery =
        t->choice_or("model", "lipo", {"thesis", "lipo"}) == "thesis" ? BatteryKind::kThesis : BatteryKind::kLipo;
    if (fm.battery == BatteryKind::kLipo) {
      fm.cell_resistance_ohm = t->number_or("cell_resistance_ohm", fm.cell_resistance_ohm, Range::closed(0, 1));
      fm.cutoff_cell_voltage_v =
          t->number_or("cutoff_cell_voltage_v", fm.cutoff_cell_voltage_v, Range{0, 4.17, false, true});
    } else {
      for (const char* k : {"cell_resistance_ohm", "cutoff_cell_voltage_v"}) {
        if (t->contains(k)) t->fail(k, "only used with model = \"lipo\"");
      }
    }
  }
  d.flight.avionics_w = table.number_or("avionics_w", propulsion == PropulsionKind::kMomentum ? 0.0 : kDefaultAvionicsW,
                                        Range::closed(0, 1e5));
  {
    const auto t = table.table_or_empty("pairing");
    d.pairing.mode = t.choice_or("mode", "combinations", {"combinations", "rule"}) == "rule"
                         ? PairingMode::kRule
                         : PairingMode::kCombinations;
    if (d.pairing.mode == PairingMode::kRule) {
      d.pairing.diameter_tolerance_in = t.number_or("diameter_tolerance_in", 2.0, Range::closed(0, 100));
      d.pairing.loaded_rpm_fraction = t.number_or("loaded_rpm_fraction", 0.8, Range::left_open(0, 1));
    } else {
      for (const char* k : {"diameter_tolerance_in", "loaded_rpm_fraction"}) {
        if (t.contains(k)) t.fail(k, "only used with mode = \"rule\"");
      }
    }
  }

  // One rule for every constraint: `false` in its key switches it off, a number sets its limit.
  // The flight time has two keys, required_flight_time_min and constraints.min_flight_time_min
  // (the same constraint): either may be given, or both when they agree; a number in one and
  // false or another number in the other is refused.
  auto& c = d.constraints;
  const auto constraints = table.optional_table("constraints");
  if (constraints) {
    for (const auto& def : constraint_table()) read_switch(*constraints, def, c);
  }
  bool flight_time_off =
      constraints && constraints->contains("min_flight_time_min") && !c.on(Constraint::kMinFlightTime);
  if (table.contains("required_flight_time_min")) {
    auto& s = c.setting(Constraint::kMinFlightTime);
    const bool other = constraints && constraints->contains("min_flight_time_min");
    const toml::node* node = table.raw("required_flight_time_min");
    bool on = true;
    double limit = 0;
    if (auto b = node->as_boolean()) {
      if (b->get()) table.fail("required_flight_time_min", "give a number of minutes, or false to switch it off");
      on = false;
    } else {
      limit = table.number("required_flight_time_min", constraint_def(Constraint::kMinFlightTime).limit_range);
    }
    if (other && (on != s.enabled || (on && limit != s.limit))) {
      table.fail("required_flight_time_min",
                 fmt::format("{} contradicts constraints.min_flight_time_min = {} (one constraint, two keys): give "
                             "one, e.g. --set design.required_flight_time_min=false to switch it off",
                             on ? fmt::format("{:g}", limit) : std::string("false"),
                             s.enabled ? fmt::format("{:g}", s.limit) : std::string("false")));
    }
    s.where = table.pos("required_flight_time_min");
    s.enabled = on;
    if (on) s.limit = limit;
    flight_time_off = !on;
  }
  read_flight_beyond_hover(table, c, d.flight.beyond);
  const auto& od = objective_def(d.objective);
  // An objective that needs a flight time takes it switched off only when asked in so many words.
  if (od.needs_flight_time && !c.on(Constraint::kMinFlightTime) && !flight_time_off) {
    table.fail("objective", fmt::format("{} needs required_flight_time_min", od.name));
  }
  if (d.objective == DesignObjective::kMaxScreeningScore && c.on(Constraint::kMinFlightTime)) {
    table.fail("required_flight_time_min", "max-screening-score flies fixed capacities; drop the required time");
  }
  return d;
}

DesignParameters design_parameters(const DesignSpec& spec, const PhysicsConstants& physics, const PriceRules& prices) {
  DesignParameters p;
  p.objective = spec.objective;
  p.physics = physics;
  p.limits = spec.constraints;
  p.prices = prices;
  p.device_g = spec.payload.device_g;
  p.water_g = spec.payload.water_g;
  p.max_extra_g = spec.payload.max_extra_g;
  p.masses = spec.masses;
  p.capacity_min_mAh = spec.batteries.capacity_min_mAh;
  p.capacity_max_mAh = spec.batteries.capacity_max_mAh;
  p.capacity_step_mAh = spec.batteries.capacity_step_mAh;
  p.max_discharge_c = spec.batteries.max_discharge_c;
  p.allow_extrapolation = spec.batteries.allow_extrapolation;
  p.lines = spec.batteries.lines;
  p.loaded_rpm_fraction = spec.pairing.loaded_rpm_fraction;
  p.screening_capacities_mAh = spec.screening_capacities_mAh;
  p.flight = spec.flight;
  return p;
}

}  // namespace heliodrone
