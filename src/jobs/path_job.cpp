#include "jobs/path_job.hpp"

#include <cmath>

#include <fmt/format.h>

namespace heliodrone::jobs {
namespace {

[[noreturn]] void bad_option(const std::string& option, const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInvalidInput, message, SourcePos{option, 0, 0, ""}});
}

// "1 h 23 min 5 s", "1 min 23 s", "45 s".
std::string hms(double seconds) {
  long long s = std::llround(seconds);
  long long h = s / 3600, m = (s % 3600) / 60, r = s % 60;
  if (h > 0) return fmt::format("{} h {} min {} s", h, m, r);
  if (m > 0) return fmt::format("{} min {} s", m, r);
  return fmt::format("{} s", r);
}

}  // namespace

namespace {

PathJobResult path_unguarded(const Formulation& f, const PathJobOptions& o) {
  if (!f.field && o.field_file.empty()) {
    throw HeliodroneError(Error{ErrorCode::kInvalidInput, "has no [field] or [path] section; add one or pass --field",
                                SourcePos{f.file, 0, 0, ""}});
  }
  FieldSpec spec = f.field.value_or(FieldSpec{});
  PathParams& p = spec.path;
  if (p.energy.charge == EnergyCharge::kLegs && !p.legs_drone_given) {
    throw HeliodroneError(Error{ErrorCode::kInvalidInput,
                                "[path] energy = \"legs\" here leaves the drone to the coupled job's designs; the path "
                                "job needs the drone: [path.legs] mass_kg, rotors, propeller_diameter_in and [path] "
                                "hover_power_w with battery_wh",
                                SourcePos{f.file, 0, 0, "path.energy"}});
  }
  if (o.devices) {
    if (*o.devices < 1 || *o.devices > 64) bad_option("--devices", fmt::format("{} must be in [1, 64]", *o.devices));
    p.devices = *o.devices;
  }
  if (o.scenario) p.scenario = *o.scenario;
  if (o.water_l) {
    if (!(std::isfinite(*o.water_l) && *o.water_l > 0 && *o.water_l <= 100)) {
      bad_option("--water-l", fmt::format("{} must be in (0, 100]", *o.water_l));
    }
    p.water_per_device_l = *o.water_l;
  }
  if (o.charging) p.charging = true;
  if (o.drones) {
    if (*o.drones < 1 || *o.drones > 1000) bad_option("--drones", fmt::format("{} must be in [1, 1000]", *o.drones));
    p.drones = *o.drones;
  }
  if (o.order) p.order = *o.order;

  PathJobResult r;
  r.name = f.name;
  auto field = std::make_shared<Field>();
  if (!o.field_file.empty()) {
    LayoutImportOptions import;
    import.format = o.field_format;
    import.mirror_area_m2 = o.mirror_area_m2.value_or(
        spec.source == FieldSource::kHeliopod ? spec.heliopod.mirror_area_m2 : spec.import.mirror_area_m2);
    if (!(std::isfinite(import.mirror_area_m2) && import.mirror_area_m2 > 0)) {
      bad_option("--mirror-area-m2", fmt::format("{} must be a finite number greater than 0", import.mirror_area_m2));
    }
    *field = read_layout_file(o.field_file, import);
    p.station.reset();  // the imported field's tower (origin unless the file says otherwise)
  } else {
    *field = build_field(spec);
    if (spec.source != FieldSource::kFile) field->name = f.name;
  }
  r.field = field;
  r.params = p;
  if (o.sweep_devices) {
    auto [from, to] = *o.sweep_devices;
    if (from < 1 || to < from || to > 64)
      bad_option("--sweep-devices", fmt::format("{}..{} must be within 1..64", from, to));
    r.sweep = sweep_devices(*field, p, from, to);
    return r;
  }
  PathParams run_params = p;
  run_params.record_timeline = o.record_timeline;
  r.run = simulate_best_path(*field, run_params);
  return r;
}

}  // namespace

Expected<PathJobResult> run_path_job(const Formulation& f, const PathJobOptions& o) {
  return guarded([&]() -> Expected<PathJobResult> { return path_unguarded(f, o); });
}

nlohmann::ordered_json PathJobResult::to_json() const {
  nlohmann::ordered_json j;
  const PathParams& p = params;
  if (sweep) {
    j["buffer_s"] = p.buffer_s;
    j["best_devices"] = sweep->best_devices;
    j["rows"] = nlohmann::ordered_json::array();
    for (const auto& row : sweep->rows) {
      j["rows"].push_back({{"devices", row.devices},
                           {"idle_per_set_s", row.idle_per_set_s},
                           {"total_s", row.total_s},
                           {"airborne_s", row.airborne_s},
                           {"keeps_buffer", row.keeps_buffer}});
    }
    return j;
  }
  const PathResult& res = *run;
  j["water_per_device_l"] = res.water_per_device_l;
  j["airborne_s"] = res.airborne_s;
  j["idle_per_set_s"] = res.idle_per_set_s;
  j["total_s"] = res.total_s;
  j["charging_s"] = res.charging_s;
  j["cycles"] = res.cycles;
  j["drones_needed"] = res.drones_needed;
  j["sets"] = res.sets_count;
  j["legs"] = res.legs;
  j["distance_m"] = res.distance_m;
  j["heliostats"] = field->heliostats.size();
  j["devices"] = res.devices;
  j["drones"] = static_cast<int>(res.drones.size());
  j["scenario"] = to_string(res.scenario);
  j["order"] = to_string(res.order);
  j["water_total_l"] = res.water_total_l;
  j["idle_s"] = res.idle_s;
  j["mean_idle_per_set_s"] = res.mean_idle_per_set_s;
  j["buffer_s"] = p.buffer_s;
  j["keeps_buffer"] = res.keeps_buffer;
  j["airborne_per_day_s"] = res.airborne_per_day_s;
  j["required_flight_time_s"] = res.required_flight_time_s;
  j["cycles_total"] = res.cycles_total;
  j["charging"] = p.charging;
  return j;
}

std::string PathJobResult::to_table() const {
  const PathParams& p = params;
  std::string o;
  if (sweep) {
    o += fmt::format("{}: devices per drone against idle per set (buffer {:g} s)\n", name, p.buffer_s);
    o += fmt::format("  {:>7}  {:>13}  {:>16}  {:>16}  {}\n", "devices", "idle/set [s]", "total", "airborne", "buffer");
    for (const auto& row : sweep->rows) {
      o += fmt::format("  {:>7}  {:>13.1f}  {:>16}  {:>16}  {}{}\n", row.devices, row.idle_per_set_s, hms(row.total_s),
                       hms(row.airborne_s), row.keeps_buffer ? "kept" : "below",
                       row.devices == sweep->best_devices ? "   <- largest that keeps the buffer" : "");
    }
    if (sweep->best_devices == 0) o += "  no device count keeps the buffer\n";
    return o;
  }
  const PathResult& r = *run;
  o += fmt::format("{}: {} heliostats ({:.0f} m^2), {} scenario, {} device(s) per drone, {} drone(s), order {}\n", name,
                   field->heliostats.size(), field->total_area_m2(), to_string(r.scenario), r.devices, r.drones.size(),
                   to_string(r.order));
  auto row = [&](const char* label, const std::string& value) { o += fmt::format("  {:<26}{}\n", label, value); };
  row("water per device", fmt::format("{:.2f} L (tank {:g} L; field {:.1f} L)", r.water_per_device_l,
                                      p.water_per_device_l, r.water_total_l));
  row("airborne time", fmt::format("{} ({:.0f} s)", hms(r.airborne_s), r.airborne_s));
  row("idle per set",
      fmt::format("{} ({:.1f} s median, {:.1f} s mean; buffer {:g} s {})", hms(r.idle_per_set_s), r.idle_per_set_s,
                  r.mean_idle_per_set_s, p.buffer_s, r.keeps_buffer ? "kept" : "NOT kept"));
  row("charging",
      p.charging ? fmt::format("{} ({:.0f} s)", hms(r.charging_s), r.charging_s) : std::string("not simulated"));
  row("total time", fmt::format("{} ({:.0f} s) over {} day(s)", hms(r.total_s), r.total_s, p.cleaning_period_days));
  row("cycles per day", fmt::format("{} (airborne per day {}, {} per cycle)", r.cycles, hms(r.airborne_per_day_s),
                                    hms(r.required_flight_time_s)));
  row("drones needed",
      fmt::format("{} ({:g} h a day for {} days)", r.drones_needed, p.working_hours_per_day, p.cleaning_period_days));
  row("sets, legs, distance", fmt::format("{} sets, {} legs, {:.2f} km", r.sets_count, r.legs, r.distance_m / 1000));
  return o;
}

}  // namespace heliodrone::jobs
