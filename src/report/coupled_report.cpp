#include "report/coupled_report.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/output_files.hpp"

extern char** environ;

namespace heliodrone {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A two-line gnuplot title in double quotes ("\n" breaks the line), printed as is (noenhanced).
std::string title_command(const std::string& first, const std::string& second) {
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t) {
      if (c == '"' || c == '\\') o += '\\';
      o += c;
    }
    return o;
  };
  return "set title \"" + esc(first) + "\\n" + esc(second) + "\" noenhanced\n";
}

// Runs `gnuplot script...` in the first script's folder (all in one folder) with stdout and
// stderr to `log`; throws with the log on failure. gnuplot runs the scripts one after another in
// one process, so many plots cost one start-up.
void run_gnuplot(const std::vector<fs::path>& scripts, const fs::path& log) {
  const fs::path& script = scripts.front();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  // In the output folder, so the script names its files relatively and can be re-run there.
  posix_spawn_file_actions_addchdir_np(&actions, script.parent_path().c_str());
  std::vector<std::string> args = {"gnuplot"};
  for (const auto& s : scripts) args.push_back(s.filename().string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw HeliodroneError(Error{ErrorCode::kIo, "cannot run gnuplot (install Debian's gnuplot-nox)",
                                SourcePos{script.string(), 0, 0, ""}});
  }
  OutputFiles::set_child_process(pid);  // a SIGTERM to us ends gnuplot before the files go
  int status = 0;
  waitpid(pid, &status, 0);
  OutputFiles::set_child_process(0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw HeliodroneError(
        Error{ErrorCode::kIo, "gnuplot failed: " + read_text(log), SourcePos{script.string(), 0, 0, ""}});
  }
}

void plot_with_gnuplot(OutputFiles& out, const std::string& dir, const std::string& stem, const std::string& data,
                       const std::string& gp) {
  heliodrone::plot_with_gnuplot(out, dir, std::vector<GnuplotPlot>{GnuplotPlot{stem, data, gp}});
}

}  // namespace

// Stages stem.dat, stem.gp and stem.svg of each plot in `out` and runs gnuplot in their staging
// folder, where they have their final names (as the scripts name them, so each re-runs in the
// output folder) and no other run's files: 8 runs into one folder do not collide, and the log is
// a scratch file, gone whether gnuplot succeeds or fails.
void plot_with_gnuplot(OutputFiles& out, const std::string& dir, const std::vector<GnuplotPlot>& plots) {
  if (plots.empty()) return;
  const fs::path base = fs::absolute(dir);
  std::vector<fs::path> scripts;
  for (const auto& p : plots) {
    out.write(base / (p.stem + ".dat"), p.data);
    out.write(base / (p.stem + ".gp"), p.script);
    out.stage(base / (p.stem + ".svg"));
    scripts.push_back(out.stage(base / (p.stem + ".gp")));
  }
  run_gnuplot(scripts, out.scratch(base, plots.front().stem + ".log"));
}

// Only the quote itself needs doubling in a single-quoted gnuplot string.
std::string gnuplot_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

namespace {

struct LegStyle {
  LegKind kind;
  const char* colour;
  const char* label;
};
// The same hues as report/svg_path.cpp, so both drawings read alike.
constexpr LegStyle kLegStyles[] = {
    {LegKind::kTransport, "#2e7d32", "transport (device to its next mirror)"},
    {LegKind::kReposition, "#9e9d24", "to a device (empty)"},
    {LegKind::kDocking, "#8e24aa", "docking on the cart"},
    {LegKind::kRefill, "#1565c0", "water (via a station or the cart)"},
    {LegKind::kCharging, "#c62828", "to and from charging"},
    {LegKind::kHome, "#616161", "home (day start and end)"},
};

const char* sizer_objective_text(DesignObjective o) {
  switch (o) {
    case DesignObjective::kMinMass:
      return "lightest";
    case DesignObjective::kMinCost:
      return "cheapest";
    case DesignObjective::kMaxFlightTime:
      return "longest-flying";
    default:
      return to_string(o);
  }
}

json drone_json(const DroneDesign& d) {
  json j{{"label", d.label},
         {"models", d.models},
         {"motor", d.motor},
         {"propeller", d.propeller},
         {"diameter_in", d.diameter_in},
         {"pitch_in", d.pitch_in},
         {"esc", d.esc},
         {"battery", d.battery},
         {"cells", d.cells},
         {"capacity_mAh", d.capacity_mAh},
         {"battery_g", d.battery_g},
         {"rotors", d.rotors},
         {"mass_without_payload_g", d.mass_without_payload_g},
         {"payload_g", d.payload_g},
         {"auw_g", d.auw_g},
         {"flight_time_min", d.flight_time_min},
         {"hover_power_w", d.hover_power_w},
         {"hover_current_a", d.hover_current_a},
         {"motor_current_a", d.motor_current_a},
         {"rpm", d.rpm},
         {"torque_nm", d.torque_nm},
         {"hover_thrust_g", d.hover_thrust_g},
         {"max_thrust_g", d.max_thrust_g > 0 ? json(d.max_thrust_g) : json(nullptr)},
         {"hover_thrust_share", d.max_thrust_g > 0 ? json(d.hover_thrust_g / d.max_thrust_g) : json(nullptr)},
         {"price_usd", d.price_usd},
         {"price_notes", d.price_notes}};
  if (d.range_km) {
    j["range_km"] = *d.range_km;
    j["best_range_speed_m_s"] = d.best_range_speed_m_s;
    j["range_headwind_m_s"] = d.range_headwind_m_s;
  }
  return j;
}

json stations_json(const PathResult& r) {
  json a = json::array();
  for (std::size_t k = 0; k < r.stations.size(); ++k) {
    a.push_back({{"x_m", r.stations[k].x_m}, {"y_m", r.stations[k].y_m}, {"central", k == 0}});
  }
  return a;
}

json drones_json(const PathResult& r) {
  json a = json::array();
  for (std::size_t d = 0; d < r.drones.size(); ++d) {
    const auto& x = r.drones[d];
    a.push_back({{"drone", static_cast<int>(d)},
                 {"heliostats", x.mirrors},
                 {"area_m2", x.area_m2},
                 {"home_station", x.home_station},
                 {"total_s", x.total_s},
                 {"airborne_s", x.airborne_s},
                 {"idle_s", x.idle_s},
                 {"charging_s", x.charging_s},
                 {"queue_s", x.queue_s},
                 {"charges", x.charges},
                 {"fill_trips", x.fill_trips},
                 {"longest_task_s", x.longest_task_s},
                 {"farthest_station_m", x.farthest_station_m}});
  }
  return a;
}

json path_json(const PathResult& r) {
  const WaterFigures w = water_figures(r);
  return json{{"water_per_device_l", r.water_per_device_l},
              {"water_per_fill_l", w.per_fill_l},
              {"water_per_device_day_l", w.per_device_day_l},
              {"water_per_device_period_l", w.per_device_period_l},
              {"water_total_l", r.water_total_l},
              {"fills", r.fills},
              {"multi_fill_heliostats", r.multi_fill_heliostats},
              {"max_fills", r.max_fills},
              {"fill_trips", r.fill_trips},
              {"queue_s", r.queue_s},
              {"shortest_drone_s", r.shortest_drone_s},
              {"fits_period", r.fits_period},
              {"available_s", r.available_s},
              {"longest_task_s", r.longest_task_s},
              {"farthest_station_m", r.farthest_station_m},
              {"chargers_per_station", r.chargers_per_station},
              {"stations", stations_json(r)},
              {"per_drone", drones_json(r)},
              {"airborne_s", r.airborne_s},
              {"idle_per_set_s", r.idle_per_set_s},
              {"charging_s", r.charging_s},
              {"total_s", r.total_s},
              {"cycles", r.cycles},
              {"drones_needed", r.drones_needed},
              {"drones", static_cast<int>(r.drones.size())},
              {"devices", r.devices},
              {"order", to_string(r.order)},
              {"scenario", to_string(r.scenario)},
              {"sets", r.sets_count},
              {"legs", r.legs},
              {"distance_m", r.distance_m},
              {"keeps_buffer", r.keeps_buffer}};
}

json point_json(const PointEvaluation& p, JointObjective o) {
  json j{{"devices", p.devices},
         {"cycles_per_day", p.cycles},
         {"water_per_device_l", p.water_l},
         {"tank_needed_l", p.tank_needed_l},
         {"drones", p.drones},
         {"drones_needed", p.drones_needed},
         {"stations", p.stations},
         {"feasible", p.feasible},
         {"airborne_per_day_s", p.airborne_per_day_s},
         {"water_per_device_day_l", p.water_per_device_day_l},
         {"design_flight_time_min", p.design_flight_time_min},
         {"field_time_s", p.field_time_s},
         {"fleet_cost_usd", p.fleet_cost_usd},
         {"objective_value", joint_value(o, p)}};
  j["drone"] = p.drone ? drone_json(*p.drone) : json(nullptr);
  j["path"] = path_json(p.run);
  return j;
}

}  // namespace

std::string hms_text(double seconds) {
  const long long s = std::llround(seconds);
  const long long h = s / 3600, m = (s % 3600) / 60, r = s % 60;
  if (h > 0) return fmt::format("{} h {} min", h, m);
  if (m > 0) return fmt::format("{} min {} s", m, r);
  return fmt::format("{} s", r);
}

std::string plant_name(const CoupledReport& r) { return r.field && !r.field->name.empty() ? r.field->name : r.name; }

std::string coupled_summary(const CoupledReport& r) {
  std::string s;
  auto row = [&s](const std::string& label, const std::string& value) {
    s += fmt::format("  {:<24}{}\n", label, value);
  };
  const auto& pe = r.loop.design;
  const auto& d = *pe.drone;
  const auto& p = r.final_run;
  const std::string plant = plant_name(r);
  s += fmt::format("{}: coupled sizing and flight path, converged in {} iteration(s){}\n", plant,
                   r.loop.iterations.size(), plant != r.name ? fmt::format(" ({})", r.name) : std::string());
  s += fmt::format("  sizer: {}\n", r.sizer);
  if (r.field) {
    s +=
        fmt::format("  field: {} heliostats, {:.0f} m^2 of mirror ({:.1f} to {:.1f} m^2 each)\n",
                    r.field->heliostats.size(), r.field->total_area_m2(),
                    r.field->heliostats.empty()
                        ? 0.0
                        : std::min_element(r.field->heliostats.begin(), r.field->heliostats.end(),
                                           [](const Heliostat& a, const Heliostat& b) { return a.area_m2 < b.area_m2; })
                              ->area_m2,
                    r.field->heliostats.empty()
                        ? 0.0
                        : std::max_element(r.field->heliostats.begin(), r.field->heliostats.end(),
                                           [](const Heliostat& a, const Heliostat& b) { return a.area_m2 < b.area_m2; })
                              ->area_m2);
  }
  for (const auto& n : r.loop.notes) s += fmt::format("  note: {}\n", n);
  s += "\nThe loop (docs/model.md section 3)\n";
  s += fmt::format("  {:>2}  {:>8}  {:>6}  {:>8}  {:>13}  {:>8}  {:>6}  {:>8}  {:>9}  {:>9}  {:>6}\n", "it", "water",
                   "drones", "stations", "airborne/day", "longest", "cycles", "design", "drone", "water", "run");
  s += fmt::format("  {:>2}  {:>8}  {:>6}  {:>8}  {:>13}  {:>8}  {:>6}  {:>8}  {:>9}  {:>9}  {:>6}\n", "", "in [L]", "",
                   "", "(per drone)", "[min]", "", "[min]", "[min]", "out [L]", "cycles");
  for (const auto& it : r.loop.iterations) {
    s += fmt::format("  {:>2}  {:>8.3f}  {:>6}  {:>8}  {:>13}  {:>8.1f}  {:>6}  {:>8.1f}  {:>9}  {:>9.3f}  {:>6}\n",
                     it.iteration, it.water_in_l, it.drones, it.stations, hms_text(it.airborne_per_day_s),
                     it.longest_flight_min, it.cycles, it.design_flight_time_min,
                     it.drone.empty() ? "none" : fmt::format("{:.1f}", it.drone_flight_time_min), it.water_out_l,
                     it.cycles_run);
    if (!it.change.empty()) s += fmt::format("      -> {}\n", it.change);
  }
  if (r.loop.longest) {
    row("longest flight", fmt::format("{:.1f} min ({} at {:.0f} mAh)", r.loop.longest->flight_time_min,
                                      r.loop.longest->propeller, r.loop.longest->capacity_mAh));
  }
  s += fmt::format("\nThe drone ({} for the design flight time; thesis Table 4.8)\n",
                   sizer_objective_text(r.spec.design_objective));
  if (!d.models.empty()) row("models", d.models);
  row("motor", fmt::format("{} x {}", d.rotors, d.motor));
  row("propeller", fmt::format("{} ({:.1f} x {:.1f} in)", d.propeller, d.diameter_in, d.pitch_in));
  row("battery", fmt::format("{} {}S {:.0f} mAh ({:.0f} g)", d.battery, d.cells, d.capacity_mAh, d.battery_g));
  row("ESC", fmt::format("{} x {}", d.rotors, d.esc));
  if (d.max_thrust_g > 0) {
    row("thrust at hover",
        fmt::format("{:.1f} kg, {:.0f} % of the {:.1f} kg full-throttle thrust", d.hover_thrust_g / 1000,
                    100 * d.hover_thrust_g / d.max_thrust_g, d.max_thrust_g / 1000));
  } else {
    row("thrust at hover", fmt::format("{:.1f} kg (full-throttle thrust not known)", d.hover_thrust_g / 1000));
  }
  row("mass without payload", fmt::format("{:.0f} g", d.mass_without_payload_g));
  row("payload", fmt::format("{:.0f} g (one device + {:.2f} L of water)", d.payload_g, pe.water_l));
  // F = A / c + margin, rounded to the step: the numbers shown are the ones it was made from.
  row("hover time", fmt::format("{:.1f} min (design flight time {:.0f} min = {:.1f} min a day / {} cycles + {:.0f} min "
                                "margin, to {:g} min)",
                                d.flight_time_min, pe.design_flight_time_min, pe.airborne_per_day_s / 60, pe.cycles,
                                r.spec.takeoff_margin_min, r.spec.flight_time_step_min));
  row("hover power", fmt::format("{:.0f} W, {:.1f} A from the battery, {:.0f} rpm, {:.2f} N m", d.hover_power_w,
                                 d.hover_current_a, d.rpm, d.torque_nm));
  if (d.range_km) {
    row("range", fmt::format("{:.2f} km at {:.2f} m/s airspeed into a {:g} m/s headwind (min_range_km)", *d.range_km,
                             d.best_range_speed_m_s, d.range_headwind_m_s));
  }
  row("price", fmt::format("about {:.0f} USD", d.price_usd));
  for (const auto& n : d.price_notes) s += fmt::format("  {:<24}  {}\n", "", n);
  const WaterFigures water = water_figures(p);
  s += "\nThe flight path (thesis Table 4.5)\n";
  row("devices per drone",
      fmt::format("{}{}", pe.devices, r.spec.devices == 0 ? " (largest that keeps the buffer)" : ""));
  std::string tank = fmt::format("{:.2f} L per fill (the tank", pe.water_l);
  if (r.spec.max_water_per_device_l > 0) tank += fmt::format("; largest {:.2f} L", r.spec.max_water_per_device_l);
  tank += fmt::format("; one fill must hold {:.3f} L)",
                      one_fill_water_l(*r.field, r.path.water_l_per_m2, r.spec.max_water_per_device_l));
  row("water per device", tank);
  row("", fmt::format("{:.2f} L a day at most, {:.2f} L over the {} days", water.per_device_day_l,
                      water.per_device_period_l, r.path.cleaning_period_days));
  row("water for the field",
      fmt::format("{:.1f} L over the period (0.03 L/m^2 x {:.0f} m^2)", p.water_total_l, r.field->total_area_m2()));
  if (p.multi_fill_heliostats > 0) {
    row("fills",
        fmt::format("{} heliostats need more than one tank (up to {}): {} fills in all, {} mid-mirror trips to "
                    "water and back",
                    p.multi_fill_heliostats, p.max_fills, p.fills, p.fill_trips));
  } else {
    row("fills", fmt::format("one per heliostat ({})", p.fills));
  }
  row("airborne", fmt::format("{} (all drones)", hms_text(p.airborne_s)));
  row("idle per set", hms_text(p.idle_per_set_s));
  row("charging", fmt::format("{}{}", hms_text(p.charging_s),
                              p.queue_s > 0 ? fmt::format(", and {} waiting for a charger", hms_text(p.queue_s)) : ""));
  row("total time", fmt::format("{} (field time: the longest drone's airborne + idle + charging, {} order)",
                                hms_text(p.total_s), to_string(p.order)));
  {
    // The two counts shown add up: the plan's c flights of A / c each (+ margin = the design
    // flight time before rounding), and the charging run's count on its busiest drone-day
    // (charges + the overnight one).
    const double per_cycle_min = pe.cycles > 0 ? pe.airborne_per_day_s / 60 / pe.cycles : 0;
    std::string plan = fmt::format(
        "planned {}: {:.1f} min a day in {} flights of {:.1f} min (+ {:.0f} min margin = "
        "{:.1f} min, the design flight time {:.0f} min to {:g} min)",
        pe.cycles, pe.airborne_per_day_s / 60, pe.cycles, per_cycle_min, r.spec.takeoff_margin_min,
        per_cycle_min + r.spec.takeoff_margin_min, pe.design_flight_time_min, r.spec.flight_time_step_min);
    if (p.cycles > pe.cycles) {
      plan += "; the charging run charges more often: before any relocation it could not finish and fly back from";
    }
    row("cycles per day", fmt::format("{} on the charging run's busiest drone-day; {}", p.cycles, plan));
  }
  row("drones", fmt::format("{} ({} days of {:g} h: the fewest, from [path] drones up, whose longest sector fits{})",
                            pe.drones, r.path.cleaning_period_days, r.path.working_hours_per_day,
                            p.fits_period ? "" : "; this run does NOT fit"));
  if (p.drones.size() > 1) {
    row("per drone",
        fmt::format(
            "{} longest, {} shortest ({:.1f} % apart), {} to {} heliostats each", hms_text(p.total_s),
            hms_text(p.shortest_drone_s), 100 * (p.total_s / p.shortest_drone_s - 1),
            std::min_element(p.drones.begin(), p.drones.end(),
                             [](const DroneSummary& a, const DroneSummary& b) { return a.mirrors < b.mirrors; })
                ->mirrors,
            std::max_element(p.drones.begin(), p.drones.end(), [](const DroneSummary& a, const DroneSummary& b) {
              return a.mirrors < b.mirrors;
            })->mirrors));
  }
  row("stations", fmt::format("{} ({}; {} charger(s) each)", p.stations.size(),
                              p.stations.size() > 1 ? "the central one and sites inside the field" : "the central one",
                              r.path.chargers_per_station));
  row("relocations", fmt::format("the longest needs {:.0f} s of flight with the way to a charger (battery {:.0f} s); "
                                 "the farthest heliostat is {:.0f} m from its station",
                                 p.longest_task_s, pe.design_flight_time_min * 60, p.farthest_station_m));
  const int stations_priced = std::max(0, static_cast<int>(p.stations.size()) - 1);
  row("fleet cost",
      fmt::format("{:.0f} USD = {} drone(s) x {:.0f} USD + {} device(s) x {:.0f} USD{}", pe.fleet_cost_usd, pe.drones,
                  d.price_usd, pe.drones * pe.devices, r.spec.prices.device_usd,
                  stations_priced > 0
                      ? fmt::format(" + {} station(s) x {:.0f} USD", stations_priced, r.spec.prices.station_usd)
                      : std::string()));
  if (r.joint) {
    const auto& j = *r.joint;
    s += fmt::format("\nThe joint optimum ({}; drone per point: {})\n", to_string(j.objective),
                     to_string(j.drone_objective));
    if (j.best) {
      const auto& b = *j.best;
      const auto& bd = *b.drone;
      row("devices, drones",
          fmt::format("{} devices per drone, {} drone(s), {} station(s)", b.devices, b.drones, b.stations));
      row("water, cycles", fmt::format("{:.3f} L per fill, {} cycles a day", b.water_l, b.cycles));
      row("drone", bd.label);
      row("battery", fmt::format("{:.0f} mAh, hover {:.1f} min (needs {:.1f}), AUW {:.0f} g", bd.capacity_mAh,
                                 bd.flight_time_min, b.design_flight_time_min, bd.auw_g));
      row("field time", fmt::format("{}{}", hms_text(b.field_time_s),
                                    b.run.drones.size() > 1
                                        ? fmt::format(" (the least busy drone {})", hms_text(b.run.shortest_drone_s))
                                        : std::string()));
      row("fleet cost", fmt::format("{:.0f} USD (drone {:.0f} USD)", b.fleet_cost_usd, bd.price_usd));
      const char* unit = j.objective == JointObjective::kMinFleetCost   ? "USD"
                         : j.objective == JointObjective::kMinFieldTime ? "s"
                                                                        : "min";
      row("objective", fmt::format("{:.6g} {} (the loop's design: {:.6g} {})", j.value, unit, j.loop_value, unit));
    } else {
      row("result", "no feasible point");
    }
    row("search", fmt::format("{} points evaluated ({} infeasible), {} pruned, {} path runs, {} drone solves, {:.1f} s",
                              j.evaluated, j.infeasible, j.pruned, j.path_runs, j.drone_solves, j.seconds));
    for (const auto& n : j.notes) row("note", n);
  }
  return s;
}

json coupled_failure_json(const std::string& status, const std::string& message) {
  return json{{"status", status}, {"message", message}};
}

json coupled_json(const CoupledReport& r) {
  json j;
  j["status"] = "converged";
  j["formulation"] = r.name;
  j["plant"] = plant_name(r);
  j["notes"] = r.loop.notes;
  j["sizer"] = r.sizer;
  const auto& pe = r.loop.design;
  json its = json::array();
  for (const auto& it : r.loop.iterations) {
    its.push_back({{"iteration", it.iteration},
                   {"water_in_l", it.water_in_l},
                   {"airborne_per_day_s", it.airborne_per_day_s},
                   {"water_per_device_day_l", it.water_per_device_day_l},
                   {"longest_flight_min", it.longest_flight_min},
                   {"cycles", it.cycles},
                   {"design_flight_time_min", it.design_flight_time_min},
                   {"drone", it.drone},
                   {"drone_flight_time_min", it.drone_flight_time_min},
                   {"water_out_l", it.water_out_l},
                   {"cycles_run", it.cycles_run},
                   {"drones_needed", it.drones_needed},
                   {"drones", it.drones},
                   {"stations", it.stations},
                   {"cycles_by_flight", it.cycles_by_flight},
                   {"change", it.change},
                   {"field_time_s", it.field_time_s}});
  }
  const JointObjective o = r.joint ? r.joint->objective : r.spec.joint_objective;
  json loop = point_json(pe, o);
  loop["iterations"] = its;
  loop["longest_flight"] = r.loop.longest ? drone_json(*r.loop.longest) : json(nullptr);
  loop["path"] = path_json(r.final_run);
  j["loop"] = loop;
  if (r.joint) {
    const auto& jr = *r.joint;
    json jj{{"objective", to_string(jr.objective)},
            {"drone_objective", to_string(jr.drone_objective)},
            {"value", jr.best ? num(jr.value) : json(nullptr)},
            {"loop_value", num(jr.loop_value)},
            {"evaluated", jr.evaluated},
            {"infeasible", jr.infeasible},
            {"pruned", jr.pruned},
            {"path_runs", jr.path_runs},
            {"drone_solves", jr.drone_solves},
            {"seconds", jr.seconds},
            {"notes", jr.notes}};
    jj["best"] = jr.best ? point_json(*jr.best, jr.objective) : json(nullptr);
    j["joint"] = jj;
  } else {
    j["joint"] = nullptr;
  }
  j["constants"] = {{"takeoff_margin_min", r.spec.takeoff_margin_min},
                    {"water_margin_l", r.spec.water_margin_l},
                    {"water_step_l", r.spec.water_step_l},
                    {"flight_time_step_min", r.spec.flight_time_step_min},
                    {"day_rule", to_string(r.spec.day_rule)},
                    {"cleaning_period_days", r.path.cleaning_period_days},
                    {"buffer_s", r.path.buffer_s},
                    {"device_price_usd", r.spec.prices.device_usd},
                    {"station_price_usd", r.spec.prices.station_usd},
                    {"max_water_per_device_l", r.spec.max_water_per_device_l},
                    {"max_stations", r.spec.max_stations},
                    {"max_drones", r.spec.max_drones},
                    {"chargers_per_station", r.path.chargers_per_station},
                    {"day_end", to_string(r.path.day_end)}};
  return j;
}

std::optional<std::string> gnuplot_version() {
  FILE* p = popen("gnuplot --version 2>/dev/null", "r");
  if (!p) return std::nullopt;
  std::array<char, 256> buf{};
  std::string out;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int rc = pclose(p);
  if (rc != 0 || out.empty()) return std::nullopt;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

void write_hover_plot(const CoupledReport& r, const std::string& dir, const std::string& stem) {
  OutputFiles out;
  write_hover_plot(r, out, dir, stem);
  out.commit();
}

void write_field_plot(const CoupledReport& r, const std::string& dir, const std::string& stem) {
  OutputFiles out;
  write_field_plot(r, out, dir, stem);
  out.commit();
}

void write_hover_plot(const CoupledReport& r, OutputFiles& out, const std::string& dir, const std::string& stem) {
  const auto& d = *r.loop.design.drone;
  std::string data;
  std::string plot;
  int index = 0;
  for (const auto& c : r.curves) {
    data += fmt::format("# {}\n", c.label);
    for (const auto& [m, t] : c.auw_kg_time_min) data += fmt::format("{:.5f} {:.5f}\n", m, t);
    data += "\n\n";
    plot += fmt::format("{}{} index {} with lines lw {} title {}", plot.empty() ? "" : ", \\\n     ",
                        gnuplot_quoted(stem + ".dat"), index++, c.chosen ? 3.5 : 1.8,
                        gnuplot_quoted(c.label + (c.chosen ? " (chosen)" : "")));
  }
  data += fmt::format("# design\n{:.5f} {:.5f}\n", d.auw_g / 1000, d.flight_time_min);
  const double F = r.loop.design.design_flight_time_min;
  plot += fmt::format(", \\\n     {} with lines dt 2 lw 1.5 lc rgb '#555555' title {}", F,
                      gnuplot_quoted(fmt::format("design flight time {:.0f} min", F)));
  plot += fmt::format(", \\\n     {} index {} with points pt 7 ps 1.6 lc rgb '#c62828' title {}",
                      gnuplot_quoted(stem + ".dat"), index,
                      gnuplot_quoted(fmt::format("design: {:.0f} mAh, {:.1f} kg, {:.1f} min", d.capacity_mAh,
                                                 d.auw_g / 1000, d.flight_time_min)));
  std::string gp;
  gp += "# Hover time against all-up mass (thesis Figures 3.14 and 4.2), written by heliodrone.\n";
  gp += fmt::format("set terminal svg size 900,640 dynamic enhanced font 'Helvetica,14' background rgb 'white'\n");
  gp += fmt::format("set output {}\n", gnuplot_quoted(stem + ".svg"));
  gp +=
      title_command("Hover time against all-up mass", fmt::format("{} rotors, {}, {} {}S, payload {:.1f} kg", d.rotors,
                                                                  d.motor, d.battery, d.cells, d.payload_g / 1000));
  gp += "set xlabel 'all-up mass [kg]'\nset ylabel 'hover flight time [min]'\n";
  gp +=
      "set grid lc rgb '#dddddd'\nset key inside right bottom box opaque spacing 1.2\nset border 3\nset tics "
      "nomirror\n";
  gp += "set yrange [0:*]\n";
  gp += "plot " + plot + "\n";
  plot_with_gnuplot(out, dir, stem, data, gp);
}

void write_field_plot(const CoupledReport& r, OutputFiles& out, const std::string& dir, const std::string& stem) {
  const auto& run = r.final_run;
  const Field& field = *r.field;
  const bool summary = draws_summary(field, r.drawing);
  const int drones = static_cast<int>(run.drones.size());
  const bool sectors = drones > 1 && run.sector_of.size() == field.heliostats.size();
  const std::string file = gnuplot_quoted(stem + ".dat");
  // Heliostats with their sector's colour (gnuplot's "lc rgb variable" reads 0xRRGGBB).
  std::string data = "# heliostats: x_m y_m colour (their drone's sector)\n";
  for (std::size_t i = 0; i < field.heliostats.size(); ++i) {
    const auto& h = field.heliostats[i];
    const char* colour = sectors && run.sector_of[i] >= 0 ? sector_colour(run.sector_of[i]) : "#9e9e9e";
    data += fmt::format("{:.3f} {:.3f} 0x{}\n", h.x_m, h.y_m, colour + 1);
  }
  data += "\n\n";
  int index = 1;
  std::string plot =
      fmt::format("{} index 0 using 1:2:3 with points pt 5 ps {} lc rgb variable title {}", file, summary ? 0.3 : 0.45,
                  gnuplot_quoted(sectors ? fmt::format("heliostats, coloured by drone ({} sectors)", drones)
                                         : std::string("heliostat")));
  if (summary) {
    // Landings per cell, as circles of area in proportion (one drawing, not 10^5 legs).
    const VisitDensity v = visit_density(field, run);
    std::string block;
    for (int j = 0; j < v.ny; ++j) {
      for (int i = 0; i < v.nx; ++i) {
        const int c = v.landings[static_cast<std::size_t>(j) * v.nx + i];
        if (c > 0)
          block += fmt::format("{:.3f} {:.3f} {:.3f}\n", v.cell_x(i), v.cell_y(j),
                               0.5 * v.cell_m * std::sqrt(static_cast<double>(c) / std::max(v.most, 1)));
      }
    }
    if (!block.empty()) {
      data += fmt::format("# landings per {:.0f} m cell: x y radius (area in proportion; most {})\n", v.cell_m, v.most);
      data += block + "\n\n";
      plot += fmt::format(
          ", \\\n     {} index {} with circles fs transparent solid 0.35 noborder lc rgb '#263238' "
          "title {}",
          file, index++,
          gnuplot_quoted(fmt::format("drone landings per {:.0f} m cell (circle area; most {})", v.cell_m, v.most)));
    }
  } else {
    for (const auto& st : kLegStyles) {
      std::string block;
      int legs = 0;
      for (const auto& e : run.timeline) {
        if (e.kind != EventKind::kFlight || e.leg != st.kind) continue;
        block += fmt::format("{:.3f} {:.3f} {:.3f} {:.3f}\n", e.from.x_m, e.from.y_m, e.to.x_m - e.from.x_m,
                             e.to.y_m - e.from.y_m);
        ++legs;
      }
      if (legs == 0) continue;
      data += fmt::format("# {} ({} legs): x y dx dy\n", st.label, legs);
      data += block + "\n\n";
      plot += fmt::format(", \\\n     {} index {} with vectors nohead lw 1.1 lc rgb '{}' title {}", file, index++,
                          st.colour, gnuplot_quoted(fmt::format("{} ({})", st.label, legs)));
    }
  }
  data += "# central station\n" + fmt::format("{:.3f} {:.3f}\n\n\n", run.station.x_m, run.station.y_m);
  plot += fmt::format(", \\\n     {} index {} with points pt 5 ps 2.2 lc rgb '#0d47a1' title {}", file, index++,
                      gnuplot_quoted(run.scenario == Scenario::kCart ? "depot" : "central station (water, charging)"));
  if (run.stations.size() > 1) {
    data += "# stations inside the field: x y label\n";
    for (std::size_t k = 1; k < run.stations.size(); ++k) {
      data += fmt::format("{:.3f} {:.3f} S{}\n", run.stations[k].x_m, run.stations[k].y_m, k + 1);
    }
    data += "\n\n";
    plot += fmt::format(", \\\n     {} index {} with points pt 5 ps 1.6 lc rgb '#1976d2' title {}", file, index,
                        gnuplot_quoted(fmt::format("stations inside the field ({}, {} charger(s) each)",
                                                   run.stations.size() - 1, run.chargers_per_station)));
    plot +=
        fmt::format(", \\\n     {} index {} using 1:2:3 with labels offset 1.2,0.6 font ',11' notitle", file, index);
    ++index;
  }
  const bool tower_is_station = distance_m(field.tower, run.station) < 1e-6;
  if (!tower_is_station) {
    data += fmt::format("# tower\n{:.3f} {:.3f}\n", field.tower.x_m, field.tower.y_m);
    plot +=
        fmt::format(", \\\n     {} index {} with points pt 6 ps 2.6 lw 2 lc rgb '#ef6c00' title 'tower'", file, index);
  }
  const WaterFigures water = water_figures(run);
  std::string gp;
  gp += "# The field and the drones' paths, written by heliodrone.\n";
  gp += "set terminal svg size 1200,860 dynamic enhanced font 'Helvetica,14' background rgb 'white'\n";
  gp += fmt::format("set output {}\n", gnuplot_quoted(stem + ".svg"));
  gp += title_command(
      fmt::format("{}: {} drone(s) over {} days, field time {}{}", plant_name(r), drones, r.path.cleaning_period_days,
                  hms_text(run.total_s), summary ? " (summary view)" : ""),
      fmt::format(
          "{} heliostats, {} devices a drone, {} station(s); water {:.2f} L per fill, at most {:.2f} L per device "
          "a day, {:.0f} L for the field; {} order",
          field.heliostats.size(), run.devices, run.stations.size(), water.per_fill_l, water.per_device_day_l,
          water.field_l, to_string(run.order)));
  gp += "set xlabel 'x (east) [m]'\nset ylabel 'y (north) [m]'\nset size ratio -1\n";
  gp +=
      "set grid lc rgb '#eeeeee'\nset key outside right center box opaque spacing 1.3\nset offsets graph 0.03, graph "
      "0.03, graph 0.03, graph 0.03\n";
  gp += "plot " + plot + "\n";
  plot_with_gnuplot(out, dir, stem, data, gp);
}

void plot_with_gnuplot_staged(OutputFiles& out, const std::string& dir, const std::string& stem,
                              const std::string& data, const std::string& script) {
  plot_with_gnuplot(out, dir, stem, data, script);
}

json drone_design_json(const DroneDesign& d) { return drone_json(d); }

}  // namespace heliodrone
