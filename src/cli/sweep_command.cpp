// heliodrone sweep: the thesis's battery sweep over propellers (Table 4.4, Figures 3.14, 4.2).
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/command.hpp"
#include "formulation/formulation.hpp"
#include "jobs/opening.hpp"
#include "jobs/sweep_job.hpp"

namespace heliodrone::cli {
namespace {

struct SweepOptions {
  std::string formulation;
  std::vector<double> targets;
  bool curve = false;
  std::string format = "table";
  std::string catalog_dir;
};

int run(const SweepOptions& options) {
  auto opened = jobs::open_job(options.formulation, {}, options.catalog_dir,
                               {jobs::Needs::Requires::kSweep, jobs::CatalogUse::kIfNamed});
  if (!opened) throw HeliodroneError(opened.error());
  const Formulation& f = opened->formulation;
  jobs::SweepJobOptions so;
  so.targets_min = options.targets;
  so.curve = options.curve;
  const auto ran = jobs::run_sweep_job(f, opened->catalog_or_null(), so);
  if (!ran) return report_error(ran.error());
  const jobs::SweepJobResult& r = *ran;
  if (options.format == "json") {
    std::cout << r.to_json().dump(2) << "\n";
  } else if (options.format == "csv") {
    std::cout << r.to_csv();
  } else {
    std::cout << r.to_table();
  }
  for (const auto& note : r.result.notes) std::cerr << "note: " << note << "\n";
  return kExitOk;
}

CommandRegistration reg(10, [](CLI::App& app) -> std::function<int()> {
  auto options = std::make_shared<SweepOptions>();
  auto* sub = app.add_subcommand(
      "sweep",
      "Fly every propeller of a formulation's [sweep] with every battery capacity and report, for each\n"
      "target hover time, the smallest capacity that reaches it (the thesis's Table 4.4); with --curve,\n"
      "every capacity for every propeller (its Figures 3.14 and 4.2). Power is per motor, current is\n"
      "drawn from the battery, feasible means both the 2:1 thrust and the 1.5x battery-current checks\n"
      "pass. Targets that no capacity reaches are listed as unreachable and explained on stderr.\n"
      "Exit status: 0 done, 1 a file that cannot be read, 2 bad formulation, catalogue or option.");
  sub->add_option("FORMULATION", options->formulation, "formulation TOML file with a [sweep] section")->required();
  sub->add_option("--targets", options->targets,
                  "target hover times in minutes, comma-separated (e.g. 30,35,40); replaces the\n"
                  "formulation's [sweep] targets_min")
      ->delimiter(',');
  sub->add_flag("--curve", options->curve,
                "every capacity for every propeller instead of the target search (rows have no target_min)");
  sub->add_option("--format", options->format,
                  "table: aligned columns with units (default); csv: one header row, then rows; json: an\n"
                  "array of objects with exactly the keys target_min (absent with --curve), diameter_in,\n"
                  "pitch_in, battery_mAh, battery_g, auw_g, rpm, power_w, current_a, torque_nm,\n"
                  "flight_time_min, feasible (null values where a target is unreachable)")
      ->check(CLI::IsMember({"table", "csv", "json"}));
  sub->add_option("--catalog", options->catalog_dir,
                  "catalogue folder to load instead of the formulation's (loaded only when the\n"
                  "formulation names catalogue parts or this option is given)");
  return [options]() { return run(*options); };
});

}  // namespace
}  // namespace heliodrone::cli
