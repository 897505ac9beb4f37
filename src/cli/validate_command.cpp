// heliodrone validate: the propulsion models against the catalogue's thrust tables, and the
// hover-time prediction against published aircraft (src/validation/).
#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "catalog/catalog_io.hpp"
#include "cli/command.hpp"
#include "physics/motor.hpp"
#include "propulsion/motor_fit.hpp"
#include "validation/apc_per3.hpp"
#include "validation/flight_validation.hpp"
#include "validation/table_validation.hpp"

namespace heliodrone::cli {
namespace {

struct ValidateOptions {
  std::string catalog_dir;
  std::string apc_dir;
  bool no_apc = false;
  std::string format = "table";
  std::string flights_file;
};

std::string default_apc_dir() { return default_data_root() + "/../shared/catalog-sources/apc-per3-large"; }

std::vector<PropellerSample> load_apc(const ValidateOptions& o, std::vector<std::string>& notes) {
  if (o.no_apc) return {};
  const std::string dir = o.apc_dir.empty() ? default_apc_dir() : o.apc_dir;
  if (o.apc_dir.empty() && !std::filesystem::exists(dir)) {
    notes.push_back(fmt::format("no APC PER3 folder at {}: the APC class is not fitted (give --apc DIR)", dir));
    return {};
  }
  auto s = read_apc_per3_folder(dir);
  if (!s) throw HeliodroneError(s.error());
  notes.push_back(fmt::format("APC PER3 static data: {} rows from {}", s->size(), dir));
  return *s;
}

Catalog load(const ValidateOptions& o) {
  auto c = load_catalog(o.catalog_dir.empty() ? default_data_root() + "/catalog" : o.catalog_dir);
  if (!c) throw HeliodroneError(c.error());
  return std::move(*c);
}

nlohmann::ordered_json stats_json(const ErrorStats& s) {
  nlohmann::ordered_json j;
  j["points"] = s.points;
  j["median_abs_power_error"] = s.median_abs_power_error;
  j["p90_abs_power_error"] = s.p90_abs_power_error;
  j["max_abs_power_error"] = s.max_abs_power_error;
  j["median_power_error"] = s.median_power_error;
  j["median_abs_rpm_error"] = s.median_abs_rpm_error ? nlohmann::ordered_json(*s.median_abs_rpm_error) : nullptr;
  j["rpm_points"] = s.rpm_points;
  return j;
}

std::string pct(double x) { return fmt::format("{:.1f} %", 100 * x); }
std::string pct(const std::optional<double>& x) { return x ? pct(*x) : std::string("-"); }

void print_stats_row(const std::string& label, const ErrorStats& s) {
  std::cout << fmt::format("  {:<22} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9}\n", label, s.points,
                           pct(s.median_abs_power_error), pct(s.p90_abs_power_error), pct(s.max_abs_power_error),
                           pct(s.median_power_error), pct(s.median_abs_rpm_error));
}

int run_tables(const ValidateOptions& o) {
  std::vector<std::string> notes;
  const Catalog catalog = load(o);
  const auto apc = load_apc(o, notes);
  TableValidationOptions vo;
  if (isatty(STDERR_FILENO)) {
    vo.progress = [](int done, int total) {
      std::cerr << fmt::format("\rfitting {}/{}", done, total) << (done == total ? "\n" : "") << std::flush;
    };
  }
  auto r = validate_tables(catalog, apc, vo);
  if (!r) throw HeliodroneError(r.error());
  notes.insert(notes.end(), r->notes.begin(), r->notes.end());
  // What the motor model is when fitted on every table (what a design run would use).
  auto full = fit_propulsion(catalog, apc, vo.fit);
  if (!full) throw HeliodroneError(full.error());
  nlohmann::ordered_json classes = nlohmann::ordered_json::array();
  for (const auto& [cls, cp] : full->cp_law) {
    if (!full->ct_law.count(cls)) continue;
    const auto& ct = full->ct_law.at(cls);
    const double d = std::clamp(0.6, cp.diameter_min_m, cp.diameter_max_m);
    const double ctv = ct.at(0.33, d), cpv = cp.at(0.33, d);
    nlohmann::ordered_json c;
    c["class"] = cls;
    c["samples"] = cp.samples;
    c["diameter_range_in"] = {cp.diameter_min_m / 0.0254, cp.diameter_max_m / 0.0254};
    c["at_diameter_in"] = d / 0.0254;
    c["ct_at_pitch_ratio_0.33"] = ctv;
    c["cp_at_pitch_ratio_0.33"] = cpv;
    c["figure_of_merit"] = propeller_figure_of_merit(ctv, cpv);
    classes.push_back(c);
  }
  if (o.format == "json") {
    nlohmann::ordered_json j;
    j["catalog"] = catalog.directory;
    j["combinations"] = r->combinations;
    j["points"] = r->points;
    j["hover_band"] = {vo.fit.hover_band_min, vo.fit.hover_band_max};
    j["models"] = nlohmann::ordered_json::array();
    for (const auto& m : r->models) {
      nlohmann::ordered_json mj;
      mj["name"] = m.name;
      mj["median_abs_power_error"] = m.all.median_abs_power_error;
      mj["p90_abs_power_error"] = m.all.p90_abs_power_error;
      mj["median_abs_rpm_error"] =
          m.all.median_abs_rpm_error ? nlohmann::ordered_json(*m.all.median_abs_rpm_error) : nullptr;
      mj["max_abs_power_error"] = m.all.max_abs_power_error;
      mj["median_power_error"] = m.all.median_power_error;
      mj["points"] = m.all.points;
      mj["combinations"] = m.combinations;
      mj["skipped_points"] = m.skipped_points;
      mj["description"] = m.description;
      for (const auto& [k, s] : m.by_maker) mj["by_maker"][k] = stats_json(s);
      for (const auto& [k, s] : m.by_size_band) mj["by_size_band"][k] = stats_json(s);
      j["models"].push_back(mj);
    }
    j["propeller_classes"] = classes;
    j["motor_loss_law"] = {{"friction_nm_per_kg", full->loss.friction_nm_per_kg},
                           {"friction_nm_s_per_kg", full->loss.friction_nm_s_per_kg},
                           {"resistance_ohm_kg_a2_per_nm2", full->loss.resistance_ohm_kg_a2_per_nm2}};
    j["notes"] = notes;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << fmt::format(
      "{} thrust tables, {} points in the hover band ({:.0f}-{:.0f} % of each table's maximum "
      "thrust)\nerror = predicted / measured - 1 of battery-side power (rpm where the table has "
      "it)\n\n",
      r->combinations, r->points, 100 * vo.fit.hover_band_min, 100 * vo.fit.hover_band_max);
  for (const auto& m : r->models) {
    std::cout << fmt::format("{}: {}\n", m.name, m.description);
    std::cout << fmt::format("  {:<22} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "", "points", "median|e|", "p90|e|",
                             "max|e|", "median e", "rpm|e|");
    print_stats_row("all", m.all);
    for (const auto& [k, s] : m.by_maker) print_stats_row(k, s);
    for (const char* band : {"<16 in", "16-24 in", "24-28 in", ">=28 in"}) {
      if (auto it = m.by_size_band.find(band); it != m.by_size_band.end()) print_stats_row(band, it->second);
    }
    std::cout << "\n";
  }
  std::cout << "propeller classes fitted on every table" << (apc.empty() ? "" : " and the APC data")
            << " (static, at pitch/diameter 0.33):\n";
  for (const auto& c : classes) {
    std::cout << fmt::format(
        "  {:<22} {:>4} samples, {:>4.1f}-{:<4.1f} in: at {:.1f} in Ct {:.4f}, Cp {:.4f}, FM {:.2f}\n",
        c["class"].get<std::string>(), c["samples"].get<int>(), c["diameter_range_in"][0].get<double>(),
        c["diameter_range_in"][1].get<double>(), c["at_diameter_in"].get<double>(),
        c["ct_at_pitch_ratio_0.33"].get<double>(), c["cp_at_pitch_ratio_0.33"].get<double>(),
        c["figure_of_merit"].get<double>());
  }
  std::cout << fmt::format(
      "motor loss law (motors without a stated R or I0): Kt I0 = ({:.4f} + {:.2e} omega) N m/kg x "
      "mass, R = {:.2f} Kt^2 / mass\n",
      full->loss.friction_nm_per_kg, full->loss.friction_nm_s_per_kg, full->loss.resistance_ohm_kg_a2_per_nm2);
  for (const auto& n : notes) std::cerr << "note: " << n << "\n";
  return kExitOk;
}

int run_flights(const ValidateOptions& o) {
  std::vector<std::string> notes;
  const Catalog catalog = load(o);
  const auto apc = load_apc(o, notes);
  auto rows = read_flight_rows(o.flights_file);
  if (!rows) throw HeliodroneError(rows.error());
  FlightValidationOptions fo;
  auto r = validate_flights(*rows, catalog, apc, fo);
  if (!r) throw HeliodroneError(r.error());
  notes.insert(notes.end(), r->notes.begin(), r->notes.end());
  const auto& def = r->models.at(r->default_model);
  if (o.format == "json") {
    auto rows_json = [](const FlightModelResult& m) {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (const auto& p : m.rows) {
        nlohmann::ordered_json j;
        j["product"] = p.product;
        j["takeoff_mass_g"] = p.takeoff_mass_g;
        j["published_min"] = p.published_min;
        j["predicted_min"] = p.predicted_min;
        j["error"] = p.error;
        j["hover_power_w"] = p.hover_power_w;
        a.push_back(j);
      }
      return a;
    };
    nlohmann::ordered_json j;
    j["file"] = o.flights_file;
    j["default_model"] = def.name;
    j["rows"] = rows_json(def);
    j["median_abs_error"] = def.median_abs_error;
    j["p90_abs_error"] = def.p90_abs_error;
    j["models"] = nlohmann::ordered_json::array();
    for (const auto& m : r->models) {
      nlohmann::ordered_json mj;
      mj["name"] = m.name;
      mj["description"] = m.description;
      mj["rows"] = rows_json(m);
      mj["median_abs_error"] = m.median_abs_error;
      mj["p90_abs_error"] = m.p90_abs_error;
      mj["median_error"] = m.median_error;
      j["models"].push_back(mj);
    }
    j["assumptions"] = r->assumptions;
    j["notes"] = notes;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("{} rows of {}; error = predicted / published - 1\n\n", def.rows.size(), o.flights_file);
  for (const auto& m : r->models) {
    std::cout << fmt::format("{}{}: {}\n", m.name, m.name == def.name ? " (default)" : "", m.description);
    std::cout << fmt::format("  {:<14} {:>9} {:>10} {:>10} {:>9} {:>9}\n", "product", "TOM [g]", "published",
                             "predicted", "error", "hover W");
    for (const auto& p : m.rows) {
      std::cout << fmt::format("  {:<14} {:>9.0f} {:>10.1f} {:>10.1f} {:>9} {:>9.0f}\n", p.product, p.takeoff_mass_g,
                               p.published_min, p.predicted_min, pct(p.error), p.hover_power_w);
    }
    std::cout << fmt::format("  median |error| {}, p90 |error| {}, median error {}\n\n", pct(m.median_abs_error),
                             pct(m.p90_abs_error), pct(m.median_error));
  }
  for (const auto& a : r->assumptions) std::cout << "assumed: " << a << "\n";
  for (const auto& n : notes) std::cerr << "note: " << n << "\n";
  return kExitOk;
}

CommandRegistration reg(60, [](CLI::App& app) -> std::function<int()> {
  auto o = std::make_shared<ValidateOptions>();
  auto* v = app.add_subcommand("validate",
                               "Check the propulsion and hover models against measured data: the catalogue's\n"
                               "thrust tables (validate tables) or published aircraft (validate flights FILE.csv).\n"
                               "Fitted models are never scored on the rows they were fitted on.\n"
                               "Exit status: 0 done, 1 an input file that cannot be read, 2 bad input.");
  v->require_subcommand(1);
  auto common = [&](CLI::App* s) {
    s->add_option("--catalog", o->catalog_dir, "catalogue folder (default: the shipped catalog/)");
    s->add_option("--apc", o->apc_dir,
                  "folder of APC PER3_*.dat files for the APC propeller class (default: "
                  "../shared/catalog-sources/apc-per3-large beside the source tree, when present)");
    s->add_flag("--no-apc", o->no_apc, "do not read APC data");
    s->add_option("--format", o->format, "table (default) or json")->check(CLI::IsMember({"table", "json"}));
  };
  auto* tables = v->add_subcommand(
      "tables",
      "Every thrust table against each model (thesis, data, motor, motor-new-motor) in the hover band\n"
      "(30-80 % of maximum thrust): median, p90 and max of |power error|, signed median, median |rpm\n"
      "error|, overall, by motor maker and by propeller-size band. JSON: models [{name,\n"
      "median_abs_power_error, p90_abs_power_error, median_abs_rpm_error, ...}] as fractions.");
  common(tables);
  auto* flights =
      v->add_subcommand("flights",
                        "Predicted hover time of each row of FILE.csv (the format of\n"
                        "../shared/validation/dji-payload-flight-time.csv) under each model, its error against the\n"
                        "published time, and the median and p90. JSON: rows [{product, takeoff_mass_g, published_min,\n"
                        "predicted_min, error}], median_abs_error (default model) and models [...] for each model.");
  flights->add_option("FILE", o->flights_file, "CSV of published aircraft")->required();
  common(flights);
  return [o, tables, flights]() {
    if (tables->parsed()) return run_tables(*o);
    if (flights->parsed()) return run_flights(*o);
    return kExitBadInput;
  };
});

}  // namespace
}  // namespace heliodrone::cli
