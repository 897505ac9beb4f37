#include "jobs/sweep_job.hpp"

#include <cmath>

#include <fmt/format.h>

#include "formulation/sections.hpp"

namespace heliodrone::jobs {

const std::vector<std::string>& SweepJobResult::row_keys(bool curve) {
  static const std::vector<std::string> target_keys{
      "target_min", "diameter_in", "pitch_in",  "battery_mAh", "battery_g",       "auw_g",
      "rpm",        "power_w",     "current_a", "torque_nm",   "flight_time_min", "feasible"};
  static const std::vector<std::string> curve_keys(target_keys.begin() + 1, target_keys.end());
  return curve ? curve_keys : target_keys;
}

namespace {

nlohmann::ordered_json row_json(const SweepRow& r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  if (r.target_min) j["target_min"] = *r.target_min;
  j["diameter_in"] = r.diameter_in;
  j["pitch_in"] = r.pitch_in;
  // An unreachable target has no battery: its values are null, never made-up numbers.
  auto value = [&](double v) { return r.reached ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  j["battery_mAh"] = value(r.battery_mAh);
  j["battery_g"] = value(r.battery_g);
  j["auw_g"] = value(r.auw_g);
  j["rpm"] = value(r.rpm);
  j["power_w"] = value(r.power_w);
  j["current_a"] = value(r.current_a);
  j["torque_nm"] = value(r.torque_nm);
  j["flight_time_min"] = value(r.flight_time_min);
  j["feasible"] = r.reached && r.feasible;
  return j;
}

}  // namespace

nlohmann::ordered_json SweepJobResult::to_json() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& r : result.rows) out.push_back(row_json(r));
  return out;
}

std::string SweepJobResult::to_csv() const {
  const bool curve = problem.curve;
  std::string o;
  const auto& keys = row_keys(curve);
  for (std::size_t i = 0; i < keys.size(); ++i) o += (i ? "," : "") + keys[i];
  o += "\n";
  for (const auto& r : result.rows) {
    auto v = [&](double x) { return r.reached ? fmt::format("{:.6g}", x) : std::string(); };
    if (!curve) o += fmt::format("{:g},", r.target_min.value_or(0));
    o += fmt::format("{:g},{:g},{},{},{},{},{},{},{},{},{}\n", r.diameter_in, r.pitch_in, v(r.battery_mAh),
                     v(r.battery_g), v(r.auw_g), v(r.rpm), v(r.power_w), v(r.current_a), v(r.torque_nm),
                     v(r.flight_time_min), r.reached && r.feasible ? "true" : "false");
  }
  return o;
}

namespace {

std::string feasibility_text(const SweepRow& r) {
  if (!r.reached) return "unreachable";
  if (r.feasible) return r.thrust_to_weight ? "yes" : "yes (T/W unknown)";
  std::string why;
  if (!r.thrust_ok) why += fmt::format("T/W {:.2f}", r.thrust_to_weight.value_or(0));
  if (!r.current_ok) why += fmt::format("{}current margin {:.2f}", why.empty() ? "" : ", ", r.battery_current_margin);
  return "no (" + why + ")";
}

}  // namespace

std::string SweepJobResult::to_table() const {
  const bool curve = problem.curve;
  std::string o = fmt::format("{}: {} rotors, battery {} ({}S), propulsion {}\n", name, problem.rotors,
                              problem.battery.name, problem.battery.cells, propulsion);
  bool named = false;  // show the combination column only when some row is a catalogue combination
  for (const auto& r : result.rows) named = named || r.label != fmt::format("{:g}x{:g}", r.diameter_in, r.pitch_in);
  std::vector<std::string> header;
  if (!curve) header.push_back("target [min]");
  if (named) header.push_back("combination");
  for (const char* h : {"D [in]", "pitch [in]", "battery [mAh]", "battery [g]", "AUW [g]", "rpm [1/min]",
                        "power/motor [W]", "battery current [A]", "torque [N m]", "flight time [min]", "feasible"}) {
    header.push_back(h);
  }
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : result.rows) {
    std::vector<std::string> row;
    if (!curve) row.push_back(fmt::format("{:g}", r.target_min.value_or(0)));
    if (named) row.push_back(r.label);
    row.push_back(fmt::format("{:g}", r.diameter_in));
    row.push_back(fmt::format("{:g}", r.pitch_in));
    auto v = [&](double x, int decimals) { return r.reached ? fmt::format("{:.{}f}", x, decimals) : std::string("-"); };
    row.push_back(v(r.battery_mAh, 0));
    row.push_back(v(r.battery_g, 0));
    row.push_back(v(r.auw_g, 0));
    row.push_back(v(r.rpm, 0));
    row.push_back(v(r.power_w, 1));
    row.push_back(v(r.current_a, 2));
    row.push_back(v(r.torque_nm, 3));
    row.push_back(v(r.flight_time_min, 2));
    row.push_back(feasibility_text(r));
    cells.push_back(std::move(row));
  }
  std::vector<std::size_t> width(header.size());
  for (std::size_t i = 0; i < header.size(); ++i) width[i] = header[i].size();
  for (const auto& row : cells) {
    for (std::size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  }
  auto line = [&](const std::vector<std::string>& row) {
    std::string out;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const bool last = i + 1 == row.size();
      // Numbers right-aligned; the free-text columns (combination, feasible) left-aligned.
      const bool text = last || (named && i == (curve ? 0u : 1u));
      if (i) out += "  ";
      out += text ? fmt::format("{:<{}}", row[i], last ? 0 : width[i]) : fmt::format("{:>{}}", row[i], width[i]);
    }
    o += out + "\n";
  };
  line(header);
  for (const auto& row : cells) line(row);
  return o;
}

namespace {

SweepJobResult sweep_unguarded(const Formulation& formulation, const Catalog* catalog, const SweepJobOptions& options) {
  Formulation f = formulation;
  if (!f.sweep) throw HeliodroneError(missing_section(f, Section::kSweep));
  if (!options.targets_min.empty()) {
    for (double t : options.targets_min) {
      if (!(std::isfinite(t) && t > 0)) {
        throw HeliodroneError(Error{ErrorCode::kInvalidInput, fmt::format("target {} min must be positive", t),
                                    SourcePos{"--targets", 0, 0, ""}});
      }
    }
    f.sweep->targets_min = options.targets_min;
  }
  if (options.curve) f.sweep->curve = true;
  auto problem = build_sweep(f, catalog);
  if (!problem) throw HeliodroneError(problem.error());
  SweepJobResult r;
  r.name = f.name;
  r.propulsion = to_string(f.drone.propulsion);
  r.problem = std::move(*problem);
  r.result = run_sweep(r.problem);
  return r;
}

}  // namespace

Expected<SweepJobResult> run_sweep_job(const Formulation& formulation, const Catalog* catalog,
                                       const SweepJobOptions& options) {
  return guarded([&]() -> Expected<SweepJobResult> { return sweep_unguarded(formulation, catalog, options); });
}

}  // namespace heliodrone::jobs
