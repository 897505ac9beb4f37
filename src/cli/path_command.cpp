// heliodrone path: the flight-path model (docs/model.md section 2) on a formulation's field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "core/output_files.hpp"
#include "field/field_io.hpp"
#include "fieldsim/path_model.hpp"
#include "formulation/formulation.hpp"
#include "jobs/opening.hpp"
#include "jobs/path_job.hpp"
#include "report/svg_path.hpp"

namespace heliodrone::cli {
namespace {

struct PathOptions {
  std::string formulation;
  std::optional<int> devices;
  std::optional<std::string> scenario;
  std::optional<double> water_l;
  bool charging = false;
  std::optional<int> drones;
  std::optional<std::string> order;
  std::string format = "table";
  std::string svg_file;
  std::string drawing = "auto";
  std::string timeline_file;
  std::string field_file;
  std::string field_format = "auto";
  bool field_format_given = false;
  std::optional<double> mirror_area_m2;
  std::string sweep;
};

[[noreturn]] void bad_option(const std::string& option, const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInvalidInput, message, SourcePos{option, 0, 0, ""}});
}

std::pair<int, int> parse_range(const std::string& text) {
  auto dots = text.find("..");
  try {
    std::size_t used = 0;
    if (dots == std::string::npos) {
      int v = std::stoi(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      return {v, v};
    }
    int a = std::stoi(text.substr(0, dots), &used);
    if (used != dots) throw std::invalid_argument(text);
    std::string rest = text.substr(dots + 2);
    int b = std::stoi(rest, &used);
    if (used != rest.size()) throw std::invalid_argument(text);
    if (a < 1 || b < a || b > 64) throw std::invalid_argument(text);
    return {a, b};
  } catch (const std::exception&) {
    bad_option("--sweep-devices", fmt::format("'{}' is not a range FROM..TO within 1..64 (e.g. 1..6)", text));
  }
}

int run(const PathOptions& o) {
  // [field]/[path] or --field: the job checks which (no catalogue).
  auto loaded = jobs::open_formulation(o.formulation, {}, "", jobs::Needs::Requires::kNothing);
  if (!loaded) throw HeliodroneError(loaded.error());
  if (o.field_file.empty() && o.mirror_area_m2)
    bad_option("--mirror-area-m2", "applies to --field only; give a --field");
  if (o.field_file.empty() && o.field_format_given)
    bad_option("--field-format", "applies to --field only; give a --field");
  if (o.mirror_area_m2 &&
      !(std::isfinite(*o.mirror_area_m2) && *o.mirror_area_m2 > 0 && *o.mirror_area_m2 <= kMaxMirrorAreaM2)) {
    bad_option("--mirror-area-m2", fmt::format("{} must be in (0, {:g}] m^2", *o.mirror_area_m2, kMaxMirrorAreaM2));
  }
  if (o.water_l && !(std::isfinite(*o.water_l) && *o.water_l > 0 && *o.water_l <= 100)) {
    bad_option("--water-l", fmt::format("{} must be in (0, 100] L", *o.water_l));
  }
  if (!o.sweep.empty() && (!o.svg_file.empty() || !o.timeline_file.empty())) {
    bad_option(o.svg_file.empty() ? "--timeline" : "--svg", "draws one run; --sweep-devices makes several");
  }
  if (!o.svg_file.empty() && !o.timeline_file.empty() &&
      std::filesystem::absolute(o.svg_file).lexically_normal() ==
          std::filesystem::absolute(o.timeline_file).lexically_normal()) {
    bad_option("--timeline", "is the same file as --svg");
  }
  // Output files are reserved before the work (a folder that cannot be written is refused now)
  // and appear together once the run succeeded; an error or an interrupt leaves none.
  OutputFiles out;
  if (!o.svg_file.empty()) out.stage(o.svg_file);
  if (!o.timeline_file.empty()) out.stage(o.timeline_file);
  jobs::PathJobOptions po;
  po.devices = o.devices;
  if (o.scenario) po.scenario = scenario_from_string(*o.scenario);
  po.water_l = o.water_l;
  po.charging = o.charging;
  po.drones = o.drones;
  if (o.order) po.order = visit_order_from_string(*o.order);
  po.field_file = o.field_file;
  po.field_format = layout_format_from_string(o.field_format);
  po.mirror_area_m2 = o.mirror_area_m2;
  if (!o.sweep.empty()) po.sweep_devices = parse_range(o.sweep);
  po.record_timeline = !o.svg_file.empty() || !o.timeline_file.empty();
  const auto ran = jobs::run_path_job(*loaded, po);
  if (!ran) return report_error(ran.error());
  const jobs::PathJobResult& r = *ran;
  if (r.run) {
    if (!o.svg_file.empty()) {
      PathSvgOptions so;
      so.detail = drawing_detail_from_string(o.drawing);
      out.write(o.svg_file, path_svg(*r.field, *r.run, so));
    }
    if (!o.timeline_file.empty()) out.write(o.timeline_file, timeline_csv(*r.field, *r.run));
  }
  out.commit();
  std::cout << (o.format == "json" ? r.to_json().dump(2) + "\n" : r.to_table());
  return kExitOk;
}

CommandRegistration reg(40, [](CLI::App& app) -> std::function<int()> {
  auto o = std::make_shared<PathOptions>();
  auto* sub = app.add_subcommand(
      "path",
      "Simulate the drone's flight path over a heliostat field, event by event: the drone carries its\n"
      "cleaning devices one at a time from mirror to mirror, docks while they clean, takes them for\n"
      "water (central station or cart) and, with --charging, flies to charge. Reports water per device,\n"
      "airborne time, idle time per set of mirrors, total time to clean the field (airborne + idle +\n"
      "charging), battery cycles per day and drones needed for the cleaning period.\n"
      "--svg and --timeline files are written whole once the run succeeded, or not at all.\n"
      "Exit status: 0 done, 1 a file that cannot be read or written, 2 bad formulation, layout or option,\n"
      "3 infeasible (a mirror needs more water than a device holds, a relocation more energy than a full\n"
      "battery, more than 1440 battery cycles a day); 130 / 143 when interrupted (SIGINT / SIGTERM).");
  sub->add_option("FORMULATION", o->formulation, "formulation TOML file with [field] and [path] sections")->required();
  sub->add_option("--devices", o->devices, "cleaning devices per drone (replaces [path] devices)");
  sub->add_option("--scenario", o->scenario,
                  "central: devices flown to the central station for water, where the drone charges;\n"
                  "cart: a cart parked by the working set refills devices and the drone docks and charges on it")
      ->check(CLI::IsMember({"central", "cart"}));
  sub->add_option("--water-l", o->water_l, "water one device carries, in litres (replaces [path] water_per_device_l)");
  sub->add_flag("--charging", o->charging,
                "draw battery energy (flight_time_min, or hover_power_w with battery_wh, of [path]) and\n"
                "charge at charge_rate_c when needed; without it the battery is unlimited and cycles per\n"
                "day come from the flight-time budget");
  sub->add_option("--drones", o->drones, "drones sharing the field, each with its own devices and part of the order");
  sub->add_option("--order", o->order,
                  "visiting order: best (simulate all, keep the fastest), row-by-row, zig-zag, or optimised\n"
                  "(nearest neighbour + 2-opt over pods)")
      ->check(CLI::IsMember({"best", "row-by-row", "zig-zag", "optimised"}));
  sub->add_option("--format", o->format,
                  "table (default) or json: an object with water_per_device_l, airborne_s, idle_per_set_s,\n"
                  "total_s, charging_s, cycles, drones_needed, sets, legs, distance_m and more")
      ->check(CLI::IsMember({"table", "json"}));
  sub->add_option("--svg", o->svg_file, "write a drawing of the field and the path (legs coloured by purpose)");
  sub->add_option("--drawing", o->drawing,
                  "--svg detail: auto (default: a summary of sectors, stations and landing density above 3000\n"
                  "heliostats, every leg below), summary, or full (every leg, however many)")
      ->check(CLI::IsMember({"auto", "summary", "full"}));
  sub->add_option("--timeline", o->timeline_file, "write every event as CSV (time, drone, event, leg, device, ...)");
  sub->add_option(
      "--field", o->field_file,
      "import a layout file in place of the formulation's field (csv id,x,y[,z]; SolarPILOT\n"
      "export; SAM x,y); the tower and station are at the origin unless a '# tower,X,Y' line says otherwise");
  auto* field_format =
      sub->add_option("--field-format", o->field_format, "format of --field: auto (default), csv, solarpilot, sam")
          ->check(CLI::IsMember({"auto", "csv", "solarpilot", "sam"}));
  sub->add_option("--mirror-area-m2", o->mirror_area_m2,
                  "mirror area of each imported heliostat (default: the formulation's mirror_area_m2)");
  sub->add_option("--sweep-devices", o->sweep,
                  "FROM..TO: simulate each device count and show its idle per set, marking the largest that\n"
                  "keeps the buffer (buffer_s of [path], 60 s by default)");
  return [o, field_format]() {
    o->field_format_given = field_format->count() > 0;
    return run(*o);
  };
});

}  // namespace
}  // namespace heliodrone::cli
