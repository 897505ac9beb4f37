#include "formulation/formulation.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formulation/reference.hpp"
#include "physics/atmosphere.hpp"

namespace heliodrone {
namespace {

void read_physics(const TomlTable& t, PhysicsConstants& c) {
  const bool site = t.contains("altitude_m") || t.contains("temperature_c");
  if (site && t.contains("air_density_kg_m3")) {
    t.fail("air_density_kg_m3", "give air_density_kg_m3, or the site's altitude_m and temperature_c, not both");
  }
  if (site) {
    c.altitude_m = t.number_or("altitude_m", 0, Range{-500, kIsaTroposphereTopM, false, true});
    if (auto temp = t.optional_number("temperature_c", Range::closed(-60, 60))) c.temperature_c = *temp;
    c.air_density_kg_m3 = site_air_density_kg_m3(c.altitude_m, c.temperature_c);
    t.mark_known("air_density_kg_m3");
  } else {
    c.air_density_kg_m3 = t.number_or("air_density_kg_m3", c.air_density_kg_m3, Range::left_open(0, 10));
  }
  c.gravity_m_s2 = t.number_or("gravity_m_s2", c.gravity_m_s2, Range::left_open(0, 30));
  c.lift_curve_slope_per_rad =
      t.number_or("lift_curve_slope_per_rad", c.lift_curve_slope_per_rad, Range::left_open(0, 10));
  c.figure_of_merit = t.number_or("figure_of_merit", c.figure_of_merit, Range::left_open(0, 1));
  c.solidity = t.number_or("solidity", c.solidity, Range::left_open(0, 1));
  std::string tq = t.choice_or("torque_coefficient", to_string(c.torque_model), {"thesis-table", "thesis-text"});
  c.torque_model = tq == "thesis-text" ? TorqueCoefficientModel::kThesisText : TorqueCoefficientModel::kThesisTable;
  c.cell_voltage_nominal_v = t.number_or("cell_voltage_nominal_v", c.cell_voltage_nominal_v, Range::left_open(0, 5));
  c.cell_voltage_max_v = t.number_or("cell_voltage_max_v", c.cell_voltage_max_v, Range::left_open(0, 5));
  c.cell_voltage_min_v = t.number_or("cell_voltage_min_v", c.cell_voltage_min_v, Range::left_open(0, 5));
  if (!(c.cell_voltage_min_v <= c.cell_voltage_nominal_v && c.cell_voltage_nominal_v <= c.cell_voltage_max_v)) {
    t.fail("cell_voltage_nominal_v", "cell voltages must satisfy min <= nominal <= max");
  }
  c.motor_current_share = t.number_or("motor_current_share", c.motor_current_share, Range::left_open(0, 1));
  c.recharge_rate_c = t.number_or("recharge_rate_c", c.recharge_rate_c, Range::left_open(0, 20));
  c.bench_air_density_kg_m3 =
      t.number_or("bench_air_density_kg_m3", c.bench_air_density_kg_m3, Range::left_open(0, 10));
}

// [physics] propulsion: read when given, and its default recorded when the formulation has a
// design problem (the optimiser flies it); a sweep alone keeps [drone] propulsion.
void read_propulsion(const TomlTable& t, bool has_design, Formulation& f) {
  f.propulsion_given = t.contains("propulsion");
  if (!f.propulsion_given && !has_design) return;
  const std::string v = t.choice_or("propulsion", "data", {"thesis", "momentum", "data", "motor"});
  f.propulsion = v == "data"    ? PropulsionKind::kData
                 : v == "motor" ? PropulsionKind::kMotor
                                : PropulsionKind::kMomentum;
  // The motor model's settings (the data model uses it outside its tables).
  f.esc_efficiency = t.number_or("esc_efficiency", f.esc_efficiency, Range::left_open(0, 1));
  f.max_duty = t.number_or("max_duty", f.max_duty, Range::left_open(0, 1));
}

// [limits] sets the defaults of the thrust-ratio and battery-current constraints.
void read_limits(const TomlTable& t, ConstraintLimits& l) {
  l.setting(Constraint::kThrustToWeight).limit =
      t.number_or("min_thrust_to_weight", l.limit(Constraint::kThrustToWeight), Range::closed(1, 10));
  l.setting(Constraint::kBatteryCurrent).limit =
      t.number_or("min_battery_current_margin", l.limit(Constraint::kBatteryCurrent), Range::closed(1, 10));
  if (t.contains("min_thrust_to_weight")) l.setting(Constraint::kThrustToWeight).where = t.pos("min_thrust_to_weight");
  if (t.contains("min_battery_current_margin")) {
    l.setting(Constraint::kBatteryCurrent).where = t.pos("min_battery_current_margin");
  }
}

void read_prices(const TomlTable& t, PriceRules& p) {
  p.motor_usd_per_g = t.number_or("motor_usd_per_g", p.motor_usd_per_g, Range::non_negative());
  p.motor_usd = t.number_or("motor_usd", p.motor_usd, Range::non_negative());
  p.propeller_usd_per_in = t.number_or("propeller_usd_per_in", p.propeller_usd_per_in, Range::non_negative());
  p.esc_usd = t.number_or("esc_usd", p.esc_usd, Range::non_negative());
  p.battery_usd_per_mAh = t.number_or("battery_usd_per_mAh", p.battery_usd_per_mAh, Range::non_negative());
  p.frame_usd = t.number_or("frame_usd", p.frame_usd, Range::non_negative());
  p.device_usd = t.number_or("device_usd", p.device_usd, Range::non_negative());
  p.station_usd = t.number_or("station_usd", p.station_usd, Range::non_negative());
}

}  // namespace

bool Formulation::needs_catalog() const {
  if (drone.needs_catalog()) return true;
  if (sweep) {
    for (const auto& p : sweep->propellers) {
      if (!p.combination.empty()) return true;
    }
  }
  return false;
}

Expected<Override> parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return Error{ErrorCode::kInvalidInput,
                 "expected KEY.PATH=VALUE (the value in TOML, e.g. design.payload.water_g=800)",
                 SourcePos{"(override)", 0, 0, text}};
  }
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

Expected<Formulation> parse_formulation(const std::string& text, const std::string& file,
                                        const std::vector<Override>& overrides) {
  return capture([&]() -> Formulation {
    namespace fs = std::filesystem;
    auto doc = TomlDocument::parse(text, file, formulation_key_registry());
    for (const auto& o : overrides) {
      if (auto s = doc.apply_override(o.path, o.value); !s) throw HeliodroneError(s.error());
    }
    auto root = doc.root();
    Formulation f;
    f.file = file;
    f.overrides = overrides;
    const fs::path base = fs::path(file).parent_path();
    f.catalog_dir = (base / ".." / "catalog").lexically_normal().string();
    f.catalog_source = "default (the formulation's folder/../catalog)";
    const auto meta = root.table_or_empty("formulation");
    f.name = meta.string_or("name", fs::path(file).stem().string());
    f.description = meta.string_or("description", "");
    if (meta.contains("catalog")) {
      f.catalog_dir = (base / meta.string("catalog")).lexically_normal().string();
      f.catalog_source = "[formulation] catalog";
    }
    read_physics(root.table_or_empty("physics"), f.physics);
    const bool has_design = root.contains("design");
    read_propulsion(root.table_or_empty("physics"), has_design, f);
    if (!f.propulsion_given && !has_design) {
      for (const char* k : {"esc_efficiency", "max_duty"}) {
        const auto physics = root.table_or_empty("physics");
        if (physics.contains(k))
          physics.fail(k, "the motor model's: only used with [physics] propulsion or a [design]");
      }
    }
    read_limits(root.table_or_empty("limits"), f.limits);
    read_prices(root.table_or_empty("prices"), f.prices);
    f.drone = read_drone_sections(root, base.string(),
                                  f.propulsion_given ? std::optional<PropulsionKind>(f.propulsion) : std::nullopt);
    if (auto t = root.optional_table("sweep")) f.sweep = read_sweep_section(*t, f.drone);
    if (auto t = root.optional_table("design")) {
      f.design = read_design_section(*t, f.limits, f.propulsion);
      f.design->flight.esc_efficiency = f.esc_efficiency;
      f.design->flight.max_duty = f.max_duty;
    }
    // Engineers state the depth of discharge with the battery; the model keeps it with the physics.
    // Its default is the thesis's 1, or the LiPo pack's usable share when the design flies one.
    const double dod_default =
        f.design && f.design->flight.battery == BatteryKind::kLipo ? kDefaultLipoDepthOfDischarge : 1.0;
    {
      const auto physics = root.table_or_empty("physics");
      if (f.drone.battery.depth_of_discharge) {
        if (physics.contains("depth_of_discharge")) {
          root.table("battery").fail("depth_of_discharge",
                                     "set depth_of_discharge in [battery] or in [physics], not both");
        }
        f.physics.depth_of_discharge = *f.drone.battery.depth_of_discharge;
        physics.mark_known("depth_of_discharge");
      } else {
        f.physics.depth_of_discharge = physics.number_or("depth_of_discharge", dod_default, Range::left_open(0, 1));
      }
    }
    if (root.contains("field") || root.contains("path")) {
      f.field = read_field_sections(root, base.string());
      if (f.field->name.empty()) f.field->name = f.name;  // the plant is named by its formulation
    }
    // [coupled] is checked in every formulation, whatever job it is for.
    if (root.contains("coupled")) {
      f.coupled = read_coupled_section(root);
      f.coupled->prices = f.prices;
    }
    doc.finish();
    f.defaults = doc.defaults();
    return f;
  });
}

Expected<Formulation> load_formulation(const std::string& path, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return Error{ErrorCode::kInvalidInput, "is a folder, not a formulation file", SourcePos{path, 0, 0, ""}};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{ErrorCode::kIo, "cannot open formulation file", SourcePos{path, 0, 0, ""}};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_formulation(buffer.str(), path, overrides);
}

}  // namespace heliodrone
