#include "formulation/drone_section.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/units.hpp"

namespace heliodrone {
namespace {

// Largest mass the reader accepts for a part or the airframe: 1 t is far beyond any multirotor
// this model describes, so anything larger is a typo (kg for g, an extra zero run).
constexpr double kMaxMassG = 1e6;

PartMass read_part(const TomlTable& t, const std::string& key) {
  PartMass part;
  const std::string grams_key = key + "_g";
  const bool has_id = t.contains(key);
  const bool has_g = t.contains(grams_key);
  if (has_id && has_g) t.fail(grams_key, fmt::format("give {} (a catalogue id) or {}, not both", key, grams_key));
  if (has_id) {
    part.catalog_id = t.string(key);
    if (part.catalog_id.empty()) t.fail(key, "catalogue id must not be empty");
    part.where = t.pos(key);
  } else {
    part.mass_g = t.optional_number(grams_key, Range::closed(0, kMaxMassG));
    t.mark_known(key);
    part.where = t.pos(has_g ? grams_key : key);
  }
  return part;
}

FrameMassModel read_frame(const TomlTable& t) {
  FrameMassModel f;
  const std::string model = t.choice_or("model", "fixed", {"fixed", "from-diameter"});
  if (model == "fixed") {
    f.kind = FrameMassModel::Kind::kFixed;
    f.fixed_kg = units::g_to_kg(t.number("mass_g", Range::closed(0, kMaxMassG)));
    for (const char* k : {"hub_g", "tube_g_per_m", "tubes_per_arm", "tip_clearance"}) {
      if (t.contains(k)) t.fail(k, "only with model = \"from-diameter\"");
    }
  } else {
    f.kind = FrameMassModel::Kind::kFromPropellerDiameter;
    if (t.contains("mass_g"))
      t.fail("mass_g", "only with model = \"fixed\" (from-diameter grows the frame from hub_g and the arms)");
    f.hub_kg = units::g_to_kg(t.number("hub_g", Range::closed(0, kMaxMassG)));
    // Thesis: a 7 x 9 mm carbon tube weighs 0.045 kg per metre.
    f.tube_kg_per_m = units::g_to_kg(t.number_or("tube_g_per_m", 45.0, Range::left_open(0, 1e4)));
    f.tubes_per_arm = static_cast<double>(t.integer_or("tubes_per_arm", 1, 1, 8));
    f.tip_clearance = t.number_or("tip_clearance", 0.1, Range::closed(0, 2));
  }
  return f;
}

void read_drone(const TomlTable& t, DroneSpec& d, std::optional<PropulsionKind> physics_propulsion) {
  d.rotors = static_cast<int>(t.integer_or("rotors", d.rotors, 3, 16));

  const bool has_fixed = t.contains("mass_without_battery_g");
  const bool has_build = t.contains("parts") || t.contains("frame");
  if (has_fixed && has_build) {
    t.fail("mass_without_battery_g",
           "give mass_without_battery_g or a build-up ([drone.parts] and [drone.frame]), not both");
  }
  if (has_build) {
    MassBuildUp b;
    if (auto parts = t.optional_table("parts")) {
      b.motor = read_part(*parts, "motor");
      b.propeller = read_part(*parts, "propeller");
      b.esc = read_part(*parts, "esc");
      b.avionics_g = parts->number_or("avionics_g", 0.0, Range::closed(0, kMaxMassG));
    } else {
      t.fail("frame", "a build-up needs [drone.parts] (motor, propeller, esc) beside [drone.frame]");
    }
    if (auto frame = t.optional_table("frame")) {
      b.frame = read_frame(*frame);
    } else {
      t.fail("parts",
             "a build-up needs [drone.frame] (model = \"fixed\" with mass_g, or \"from-diameter\" with hub_g)");
    }
    // motor and propeller may come from a sweep's catalogue combinations instead; checked when resolved.
    if (b.esc.catalog_id.empty() && !b.esc.mass_g)
      t.table("parts").fail("esc", "missing: give esc (a catalogue id) or esc_g");
    d.build_up = b;
    d.mass_without_battery_g.reset();
  } else {
    d.mass_without_battery_g =
        t.number_or("mass_without_battery_g", *d.mass_without_battery_g, Range::left_open(0, kMaxMassG));
  }

  const bool has_payload = t.contains("payload_g");
  if (has_payload && (t.contains("device_g") || t.contains("water_g"))) {
    t.fail("payload_g", "give payload_g or device_g and water_g, not both");
  }
  if (has_payload) {
    // One lumped figure: held as the device, with no water.
    d.payload.device_g = t.number("payload_g", Range::closed(0, kMaxMassG));
    d.payload.water_g = 0;
  } else {
    d.payload.device_g = t.number_or("device_g", d.payload.device_g, Range::closed(0, kMaxMassG));
    d.payload.water_g = t.number_or("water_g", d.payload.water_g, Range::closed(0, kMaxMassG));
  }

  d.propulsion_where = t.pos("propulsion");
  if (physics_propulsion && !t.contains("propulsion")) return;  // [physics] propulsion supersedes it
  const std::string prop = t.choice_or("propulsion", to_string(d.propulsion), {"momentum", "data"});
  const PropulsionKind kind = prop == "data" ? PropulsionKind::kData : PropulsionKind::kMomentum;
  if (physics_propulsion && kind != *physics_propulsion) {
    t.fail("propulsion",
           fmt::format("\"{}\" differs from [physics] propulsion = \"{}\", which supersedes it: give one", prop,
                       physics_propulsion == PropulsionKind::kMomentum ? "thesis"
                       : physics_propulsion == PropulsionKind::kData   ? "data"
                                                                       : "motor"));
  }
  d.propulsion = kind;
}

void read_battery(const TomlTable& t, BatterySpec& b) {
  const bool has_line = t.contains("intercept_g") || t.contains("slope_g_per_mAh");
  b.where = t.pos("family");
  const std::string family = t.choice_or("family", has_line ? "line" : "thesis-12s", {"thesis-12s", "catalog", "line"});
  b.cells = static_cast<int>(t.integer_or("cells", 12, 1, 24));
  if (family == "thesis-12s") {
    b.family = BatterySpec::Family::kThesis12s;
    if (b.cells != 12) t.fail("cells", fmt::format("{} cells, but the thesis-12s line is for 12 cells", b.cells));
  } else if (family == "catalog") {
    b.family = BatterySpec::Family::kCatalog;
  } else {
    b.family = BatterySpec::Family::kLine;
    b.intercept_g = t.number("intercept_g", Range::closed(0, kMaxMassG));
    b.slope_g_per_mAh = t.number("slope_g_per_mAh", Range::left_open(0, 10));
  }
  if (family != "line" && has_line) {
    t.fail(t.contains("intercept_g") ? "intercept_g" : "slope_g_per_mAh",
           fmt::format("an explicit mass line needs family = \"line\", not \"{}\"", family));
  }
  b.max_discharge_c = t.optional_number("max_discharge_c", Range::left_open(0, 500));
  b.depth_of_discharge = t.optional_number("depth_of_discharge", Range::left_open(0, 1));
}

Expected<double> part_mass_g(const PartMass& part, const char* what, const Catalog* catalog,
                             std::optional<double> (*lookup)(const Catalog&, const std::string&)) {
  if (part.mass_g) return *part.mass_g;
  if (part.catalog_id.empty()) {
    return Error{ErrorCode::kInvalidInput, fmt::format("missing {} mass: give {} or {}_g", what, what, what),
                 part.where};
  }
  if (!catalog) {
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("{} '{}' names a catalogue part, but no catalogue was loaded", what, part.catalog_id),
                 part.where};
  }
  auto m = lookup(*catalog, part.catalog_id);
  if (!m) {
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("{} '{}' is not in the catalogue or has no mass_g", what, part.catalog_id), part.where};
  }
  return *m;
}

}  // namespace

bool DroneSpec::needs_catalog() const {
  if (battery.family == BatterySpec::Family::kCatalog) return true;
  if (propulsion != PropulsionKind::kMomentum) return true;
  if (build_up) {
    for (const auto* p : {&build_up->motor, &build_up->propeller, &build_up->esc}) {
      if (!p->catalog_id.empty()) return true;
    }
  }
  return false;
}

DroneSpec read_drone_sections(const TomlTable& root, const std::string& base_dir,
                              std::optional<PropulsionKind> physics_propulsion) {
  (void)base_dir;
  DroneSpec d;
  if (physics_propulsion) d.propulsion = *physics_propulsion;
  if (auto t = root.optional_table("drone")) read_drone(*t, d, physics_propulsion);
  if (auto t = root.optional_table("battery")) {
    read_battery(*t, d.battery);
  } else {
    d.battery.where = root.pos("battery");
  }
  return d;
}

Expected<BatteryFamily> resolve_battery_family(const BatterySpec& spec, const Catalog* catalog) {
  BatteryFamily f;
  switch (spec.family) {
    case BatterySpec::Family::kThesis12s:
      f = thesis_12s_family();
      break;
    case BatterySpec::Family::kLine:
      f.name = fmt::format("line-{}s", spec.cells);
      f.cells = spec.cells;
      f.intercept_g = spec.intercept_g;
      f.slope_g_per_mAh = spec.slope_g_per_mAh;
      f.source = fmt::format("formulation {}", spec.where.to_string());
      break;
    case BatterySpec::Family::kCatalog: {
      if (!catalog) {
        return Error{ErrorCode::kInvalidInput, "family = \"catalog\" needs a catalogue, but none was loaded",
                     spec.where};
      }
      const auto families = catalog->battery_families();
      auto it =
          std::find_if(families.begin(), families.end(), [&](const BatteryFamily& b) { return b.cells == spec.cells; });
      if (it == families.end()) {
        return Error{ErrorCode::kInvalidInput,
                     fmt::format("the catalogue has no {}S packs to fit a mass line to (needs two of different "
                                 "capacity)",
                                 spec.cells),
                     spec.where};
      }
      f = *it;
      break;
    }
  }
  if (spec.max_discharge_c) f.max_discharge_c = *spec.max_discharge_c;
  return f;
}

Expected<double> airframe_mass_kg(const DroneSpec& drone, const Catalog* catalog, double diameter_m,
                                  const PartOverrides& overrides) {
  if (!drone.build_up) return units::g_to_kg(drone.mass_without_battery_g.value_or(0.0));
  const MassBuildUp& b = *drone.build_up;
  double motor_g = 0;
  if (overrides.motor_g) {
    motor_g = *overrides.motor_g;
  } else {
    auto m = part_mass_g(b.motor, "motor", catalog, [](const Catalog& c, const std::string& id) {
      const Motor* m = c.find_motor(id);
      return m ? std::optional<double>(m->mass_g) : std::nullopt;
    });
    if (!m) return m.error();
    motor_g = *m;
  }
  auto esc = part_mass_g(b.esc, "esc", catalog, [](const Catalog& c, const std::string& id) {
    const Esc* e = c.find_esc(id);
    return e ? std::optional<double>(e->mass_g) : std::nullopt;
  });
  if (!esc) return esc.error();
  double prop_g = 0;
  if (overrides.propeller_g) {
    prop_g = *overrides.propeller_g;
  } else {
    auto p = part_mass_g(b.propeller, "propeller", catalog, [](const Catalog& c, const std::string& id) {
      const Propeller* p = c.find_propeller(id);
      return p ? p->mass_g : std::nullopt;
    });
    if (!p) return p.error();
    prop_g = *p;
  }
  const double per_rotor_g = motor_g + prop_g + *esc;
  return units::g_to_kg(drone.rotors * per_rotor_g + b.avionics_g) + frame_mass_kg(b.frame, drone.rotors, diameter_m);
}

}  // namespace heliodrone
