#include "formulation/field_section.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/units.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone {
namespace {

void read_heliopod(const TomlTable& t, HeliopodParams& p) {
  p.heliostats = static_cast<int>(t.integer_or("heliostats", p.heliostats, 1, 10000000));
  p.heliostats_per_pod = static_cast<int>(t.integer_or("heliostats_per_pod", p.heliostats_per_pod, 1, 6));
  p.pods_per_row = static_cast<int>(t.integer_or("pods_per_row", p.pods_per_row, 1, 1000000));
  p.mirror_area_m2 = t.number_or("mirror_area_m2", p.mirror_area_m2, Range::positive());
  p.near_pod_side_m = t.number_or("near_pod_side_m", p.near_pod_side_m, Range::left_open(0, 1000));
  p.far_pod_side_m = t.number_or("far_pod_side_m", p.far_pod_side_m, Range::left_open(0, 1000));
  p.far_from_m = t.number_or("far_from_m", p.far_from_m, Range::non_negative());
  p.pod_gap_m = t.number_or("pod_gap_m", p.pod_gap_m, Range::closed(0, 1000));
  p.first_row_distance_m = t.number_or("first_row_distance_m", p.first_row_distance_m, Range::left_open(0, 1e6));
  p.row_offset_x_m = t.number_or("row_offset_x_m", p.row_offset_x_m, Range::closed(-1e6, 1e6));
  try {
    validate(p);
  } catch (const HeliodroneError& e) {
    t.fail(e.error().where.field, e.error().message);
  }
}

void read_radial(const TomlTable& t, RadialStaggerParams& p) {
  p.heliostats = static_cast<int>(t.integer_or("heliostats", p.heliostats, 1, 10000000));
  p.heliostat_width_m = t.number_or("heliostat_width_m", p.heliostat_width_m, Range::positive());
  p.heliostat_height_m = t.number_or("heliostat_height_m", p.heliostat_height_m, Range::positive());
  p.mirror_area_m2 = t.number_or("mirror_area_m2", p.heliostat_width_m * p.heliostat_height_m, Range::positive());
  p.min_radius_m = t.number_or("min_radius_m", p.min_radius_m, Range::positive());
  p.azimuthal_spacing_factor =
      t.number_or("azimuthal_spacing_factor", p.azimuthal_spacing_factor, Range::closed(1, 100));
  p.radial_spacing_factor = t.number_or("radial_spacing_factor", p.radial_spacing_factor, Range::closed(1, 100));
  p.reset_limit = t.number_or("reset_limit", p.reset_limit, Range{1, 100, true, false});
  p.azimuth_min_deg = t.number_or("azimuth_min_deg", p.azimuth_min_deg, Range::closed(-360, 360));
  p.azimuth_max_deg = t.number_or("azimuth_max_deg", p.azimuth_max_deg, Range::closed(-360, 360));
  try {
    validate(p);
  } catch (const HeliodroneError& e) {
    t.fail(e.error().where.field, e.error().message);
  }
}

// [path] energy = "hover" | "legs" and, for legs, the drone of [path.legs] whose forward-flight
// and climb powers (propulsion/flight_energy.hpp leg_power_factors) scale the hover power. In a
// coupled formulation (`coupled`: [design] or [coupled] beside [path]) the drone may be left
// out: the coupled job derives the factors from each drone it designs and needs only the
// airframe and the air.
void read_leg_energy(const TomlTable& t, bool by_power, bool coupled, PathParams& p) {
  const bool legs = t.choice_or("energy", "hover", {"hover", "legs"}) == "legs";
  if (!legs) {
    if (t.contains("legs")) t.fail("legs", "only used with energy = \"legs\"");
    return;
  }
  const auto l = t.table("legs");
  const bool drone_given = l.contains("mass_kg") || l.contains("empty_mass_kg") || l.contains("rotors") ||
                           l.contains("propeller_diameter_in");
  if (!by_power && (drone_given || !coupled)) {
    t.fail("energy",
           "energy = \"legs\" needs the battery as hover_power_w with battery_wh (the parasitic power "
           "of a leg is absolute watts, not a share of a flight-time budget)");
  }
  if (coupled && !drone_given && by_power) {
    t.fail("hover_power_w",
           "with energy = \"legs\" in a coupled formulation, hover_power_w and battery_wh are the "
           "[path.legs] drone's (for the path job): give its mass_kg, rotors and "
           "propeller_diameter_in too, or neither (each designed drone flies its own legs)");
  }
  AirframeDrag drag;
  drag.frontal_area_m2 = l.number("frontal_area_m2", Range::left_open(0, 100));
  drag.drag_coefficient = l.number("drag_coefficient", Range::left_open(0, 5));
  const double height = l.number("cruise_height_m", Range::closed(0, 1000));
  const double rho = l.number_or("air_density_kg_m3", 1.225, Range::left_open(0, 10));
  const double eff = l.number_or("drive_efficiency", kAssumedDriveEfficiency, Range::left_open(0, 1));
  if (height > 0 && !(p.takeoff_s > 0)) t.fail("takeoff_s", "a climb to cruise_height_m needs takeoff_s > 0");
  p.energy.charge = EnergyCharge::kLegs;
  p.legs = PathParams::LegAirframe{drag.frontal_area_m2, drag.drag_coefficient, height, rho, eff};
  if (!drone_given) {
    p.legs_drone_given = false;  // the coupled job's drones fly their own legs
    return;
  }
  const double mass = l.number("mass_kg", Range::left_open(0, 1000));
  const double empty_mass = l.number_or("empty_mass_kg", mass, Range::left_open(0, 1000));
  const int rotors = static_cast<int>(l.integer("rotors", 1, 16));
  const double diameter_m = units::inch_to_m(l.number("propeller_diameter_in", Range::left_open(0, 200)));
  const double climb_rate = height > 0 ? height / p.takeoff_s : 0.0;
  auto factors = [&](double m, double hover_w, const char* which) {
    auto f = leg_power_factors(m, rotors, diameter_m, rho, hover_w, eff, drag, p.speed_m_s, climb_rate);
    if (!f) l.fail(which, f.error().message);
    return *f;
  };
  const auto loaded = factors(mass, p.energy.hover_power_loaded_w, "mass_kg");
  const auto empty = factors(empty_mass, p.energy.hover_power_empty_w, "empty_mass_kg");
  p.energy.climb_factor_loaded = loaded.climb;
  p.energy.cruise_factor_loaded = loaded.cruise;
  p.energy.climb_factor_empty = empty.climb;
  p.energy.cruise_factor_empty = empty.cruise;
}

void read_path(const TomlTable& t, bool coupled, PathParams& p) {
  p.scenario = scenario_from_string(t.choice_or("scenario", to_string(p.scenario), {"central", "cart"}));
  p.devices = static_cast<int>(t.integer_or("devices", p.devices, 1, 64));
  p.drones = static_cast<int>(t.integer_or("drones", p.drones, 1, 1000));
  p.water_per_device_l = t.number_or("water_per_device_l", p.water_per_device_l, Range::left_open(0, 100));
  p.water_l_per_m2 = t.number_or("water_l_per_m2", p.water_l_per_m2, Range::closed(0, 10));
  p.cleaning_time_s = t.number_or("cleaning_time_s", p.cleaning_time_s, Range::left_open(0, 1e6));
  p.reference_mirror_area_m2 = t.number_or("reference_mirror_area_m2", p.reference_mirror_area_m2, Range::positive());
  p.speed_m_s = t.number_or("speed_m_s", p.speed_m_s, Range::left_open(0, 100));
  p.takeoff_s = t.number_or("takeoff_s", p.takeoff_s, Range::closed(0, 3600));
  p.landing_s = t.number_or("landing_s", p.landing_s, Range::closed(0, 3600));
  p.pickup_s = t.number_or("pickup_s", p.pickup_s, Range::closed(0, 3600));
  p.place_s = t.number_or("place_s", p.place_s, Range::closed(0, 3600));
  p.refill_s = t.number_or("refill_s", p.refill_s, Range::closed(0, 36000));
  p.buffer_s = t.number_or("buffer_s", p.buffer_s, Range::closed(0, 36000));
  if (t.contains("station_x_m") || t.contains("station_y_m")) {
    p.station =
        Point2{t.number("station_x_m", Range::closed(-1e7, 1e7)), t.number("station_y_m", Range::closed(-1e7, 1e7))};
  }
  p.station_count = static_cast<int>(t.integer_or("stations", p.station_count, 1, 1000));
  p.chargers_per_station = static_cast<int>(t.integer_or("chargers_per_station", p.chargers_per_station, 1, 1000));
  if (const toml::node* node = t.raw("station_sites")) {
    // [[x, y], ...]: candidate sites for the stations beyond the central one.
    const toml::array* sites = node->as_array();
    if (!sites || sites->empty()) t.fail("station_sites", "expected a non-empty array of [x_m, y_m] pairs");
    for (const auto& site : *sites) {
      const toml::array* pair = site.as_array();
      auto num = [&](std::size_t i) -> std::optional<double> {
        if (!pair || pair->size() != 2) return std::nullopt;
        const auto* v = pair->get(i);
        if (auto d = v->value<double>()) return *d;
        return std::nullopt;
      };
      const auto x = num(0), y = num(1);
      if (!x || !y || std::abs(*x) > kMaxCoordinateM || std::abs(*y) > kMaxCoordinateM) {
        t.fail("station_sites",
               fmt::format("each site must be a pair [x_m, y_m] of numbers within +-{:g} m", kMaxCoordinateM));
      }
      p.station_sites.push_back({*x, *y});
    }
  }
  p.cart_offset_m = t.number_or("cart_offset_m", p.cart_offset_m, Range::closed(0, 1000));
  p.order =
      visit_order_from_string(t.choice_or("order", to_string(p.order), {"best", "row-by-row", "zig-zag", "optimised"}));
  p.cleaning_period_days = static_cast<int>(t.integer_or("cleaning_period_days", p.cleaning_period_days, 1, 366));
  p.working_hours_per_day = t.number_or("working_hours_per_day", p.working_hours_per_day, Range::left_open(0, 24));
  p.day_end = day_end_from_string(t.choice_or("day_end", to_string(p.day_end), {"drone-home", "devices-done"}));
  p.return_devices_at_end = t.boolean_or("return_devices_at_end", p.return_devices_at_end);
  p.charging = t.boolean_or("charging", p.charging);
  const double rate = t.number_or("charge_rate_c", p.energy.charge_rate_c, Range::left_open(0, 100));
  const bool by_time = t.contains("flight_time_min");
  const bool by_power = t.contains("hover_power_w") || t.contains("battery_wh");
  if (by_time && by_power) {
    t.fail("flight_time_min", "give either flight_time_min or hover_power_w with battery_wh, not both");
  }
  if (by_power) {
    const double loaded = t.number("hover_power_w", Range::positive());
    const double empty = t.number_or("hover_power_empty_w", loaded, Range::positive());
    p.energy = EnergyModel::from_power(loaded, empty, t.number("battery_wh", Range::positive()), rate);
  } else {
    p.energy = EnergyModel::from_flight_time(t.number_or("flight_time_min", 40, Range::left_open(0, 10000)), rate);
  }
  read_leg_energy(t, by_power, coupled, p);
}

}  // namespace

const char* to_string(FieldSource s) {
  switch (s) {
    case FieldSource::kHeliopod:
      return "heliopod";
    case FieldSource::kRadialStagger:
      return "radial-stagger";
    case FieldSource::kFile:
      return "file";
  }
  return "heliopod";
}

FieldSpec read_field_sections(const TomlTable& root, const std::string& base_dir) {
  FieldSpec spec;
  if (auto t = root.optional_table("field")) {
    spec.name = t->string_or("name", "");
    std::string kind = t->choice_or("kind", "heliopod", {"heliopod", "radial-stagger", "file"});
    if (kind == "heliopod") {
      spec.source = FieldSource::kHeliopod;
      read_heliopod(*t, spec.heliopod);
    } else if (kind == "radial-stagger") {
      spec.source = FieldSource::kRadialStagger;
      read_radial(*t, spec.radial);
    } else {
      spec.source = FieldSource::kFile;
      namespace fs = std::filesystem;
      spec.layout_file = (fs::path(base_dir) / t->string("file")).lexically_normal().string();
      spec.import.format =
          layout_format_from_string(t->choice_or("format", "auto", {"auto", "csv", "solarpilot", "sam"}));
      spec.import.mirror_area_m2 = t->number_or("mirror_area_m2", spec.import.mirror_area_m2, Range::positive());
      if (t->contains("tower_x_m") || t->contains("tower_y_m")) {
        spec.tower = Point2{t->number("tower_x_m"), t->number("tower_y_m")};
      }
      if (auto areas = t->optional_table("type_areas_m2")) {
        // { MM = 42.34, LUGO = 107.39 }: the mirror area of each heliostat model in the type column.
        const toml::node* node = t->raw("type_areas_m2");
        for (const auto& [key, value] : *node->as_table()) {
          (void)value;
          spec.type_areas_m2[std::string(key.str())] = areas->number(key.str(), Range::left_open(0, kMaxMirrorAreaM2));
        }
        if (spec.type_areas_m2.empty()) t->fail("type_areas_m2", "expected at least one type = area_m2");
      }
    }
  }
  if (auto t = root.optional_table("path")) {
    read_path(*t, root.contains("design") || root.contains("coupled"), spec.path);
  }
  return spec;
}

Field build_field(const FieldSpec& spec) {
  auto named = [&](Field f) {
    if (!spec.name.empty()) f.name = spec.name;
    return f;
  };
  switch (spec.source) {
    case FieldSource::kHeliopod:
      return named(generate_heliopod_field(spec.heliopod));
    case FieldSource::kRadialStagger:
      return named(generate_radial_stagger_field(spec.radial));
    case FieldSource::kFile: {
      Field f = read_layout_file(spec.layout_file, spec.import);
      if (spec.tower) f.tower = *spec.tower;
      if (!spec.type_areas_m2.empty()) {
        for (auto& h : f.heliostats) {
          auto it = spec.type_areas_m2.find(h.type);
          if (it == spec.type_areas_m2.end()) {
            throw_input_error(
                SourcePos{spec.layout_file, 0, 0, "type"},
                fmt::format("heliostat {} has type '{}', which [field] type_areas_m2 does not list", h.id, h.type));
          }
          h.area_m2 = it->second;
        }
      }
      if (!spec.name.empty()) f.name = spec.name;
      return f;
    }
  }
  return {};
}

}  // namespace heliodrone
