// heliodrone pareto: the trade-off between two or three objectives over the catalogue (or the
// coupled model). Parses arguments, calls the job layer (src/jobs/pareto_job.hpp), prints.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "formulation/formulation.hpp"
#include "jobs/pareto_job.hpp"
#include "pareto/objectives.hpp"
#include "report/coupled_report.hpp"

namespace heliodrone::cli {
namespace {

struct ParetoArgs {
  std::string formulation;
  std::string objectives;
  std::vector<std::string> sets;
  std::vector<std::string> ranges;  // NAME=LO:HI
  std::string reference;            // v1,v2[,v3]
  std::string catalog_dir;
  std::string out_dir;
  std::string format = "table";
  int max_drones = 0;
  jobs::ParetoJobOptions job;
};

std::vector<double> parse_numbers(const std::string& text, const char* what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw_input_error(SourcePos{"(options)", 0, 0, what}, fmt::format("'{}' is not a number", item));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

pareto::ObjectiveRange parse_range(const std::string& text) {
  const auto eq = text.find('=');
  const auto colon = text.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos) {
    throw_input_error(SourcePos{"(options)", 0, 0, "--range"},
                      fmt::format("'{}': expected NAME=LO:HI (either end may be empty), e.g. flight-time=10:70", text));
  }
  const auto name = text.substr(0, eq);
  auto o = pareto::pareto_objective_by_name(name);
  if (!o) {
    throw_input_error(
        SourcePos{"(options)", 0, 0, "--range"},
        fmt::format("'{}' is not an objective; the objectives are: {}", name, pareto::pareto_objective_names()));
  }
  pareto::ObjectiveRange r;
  r.objective = *o;
  const auto lo = text.substr(eq + 1, colon - eq - 1), hi = text.substr(colon + 1);
  if (!lo.empty()) r.lo = parse_numbers(lo, "--range").front();
  if (!hi.empty()) r.hi = parse_numbers(hi, "--range").front();
  return r;
}

int run_pareto_command(ParetoArgs args) {
  // Bad objective names first: exit 2 with the list, before any file is read.
  const auto parsed = pareto::parse_objectives(args.objectives);
  if (!parsed.error.empty()) {
    std::cerr << "heliodrone: --objectives: " << parsed.error << "\n";
    return kExitBadInput;
  }
  std::vector<Override> overrides;
  for (const auto& s : args.sets) {
    auto o = parse_override(s);
    if (!o) throw HeliodroneError(o.error());
    overrides.push_back(*o);
  }
  for (const auto& r : args.ranges) args.job.front.ranges.push_back(parse_range(r));
  if (!args.reference.empty()) {
    auto ref = parse_numbers(args.reference, "--reference");
    if (ref.size() != parsed.objectives.size()) {
      throw_input_error(SourcePos{"(options)", 0, 0, "--reference"},
                        fmt::format("{} values for {} objectives", ref.size(), parsed.objectives.size()));
    }
    args.job.front.reference = ref;
  }
  if (auto why = args.job.front.validate(); !why.empty()) throw_input_error(SourcePos{"(options)", 0, 0, ""}, why);
  if (args.max_drones > 0) args.job.max_drones = args.max_drones;
  if (!args.out_dir.empty() && !gnuplot_version()) {
    std::cerr << "heliodrone: gnuplot is not installed (Debian: apt-get install gnuplot-nox); --out needs it for "
                 "front.svg, so nothing was written\n";
    return kExitFailure;
  }
  const bool tty = isatty(fileno(stderr));
  if (tty) {
    args.job.front.progress = [](const pareto::FrontProgress& p) {
      std::cerr << fmt::format("\r  {} points, {} solves, largest gap {:.2g} of the hypervolume, {:.1f} s   ", p.points,
                               p.solves, p.gap_share, p.seconds)
                << std::flush;
      return true;
    };
    args.job.progress_text = [](const std::string& line) { std::cerr << "\r  " << line << "   " << std::flush; };
  }
  auto r = jobs::run_pareto(args.formulation, overrides, args.job, args.catalog_dir);
  if (tty) std::cerr << "\r" << std::string(100, ' ') << "\r" << std::flush;
  if (!r) return report_error(r.error());
  if (!r->call) return report_error(r->call.error());
  if (r->status() != pareto::FrontStatus::kFront) {
    // No front: say why; no files.
    std::cout << (args.format == "json"  ? r->to_json().dump(2) + "\n"
                  : args.format == "csv" ? r->to_csv()
                                         : r->to_table());
    std::cerr << "heliodrone: " << pareto::to_string(r->status()) << ": "
              << (r->coupled ? r->coupled_front.message : r->design.message) << "\n";
    return exit_status(r->outcome());
  }
  std::vector<std::string> written;
  if (!args.out_dir.empty()) {
    auto w = r->write_outputs(args.out_dir);
    if (!w) {
      std::cerr << "heliodrone: " << w.error().to_string() << "\n";
      return kExitFailure;
    }
    written = *w;
  }
  if (args.format == "json") {
    auto j = r->to_json();
    j["files"] = written;
    std::cout << j.dump(2) << "\n";
  } else if (args.format == "csv") {
    std::cout << r->to_csv();
  } else {
    std::cout << r->to_table();
    if (!written.empty()) {
      std::cout << "\nFiles (front.svg with its gnuplot data and script, front.dat, front.gp)\n";
      for (const auto& w : written) std::cout << "  " << w << "\n";
    }
  }
  if (r->partial()) {
    std::cerr << "heliodrone: partial front: stopped by the " << r->design.partial.stopped_by << " (missing "
              << r->design.partial.missing << ")\n";
  }
  return exit_status(r->outcome());
}

CommandRegistration reg(25, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<ParetoArgs>();
  auto* sub = app.add_subcommand(
      "pareto",
      "The trade-off between two or three objectives: the exact Pareto front over the catalogue, by the\n"
      "epsilon-constraint method over the branch-and-bound (one objective optimised, the others held by their\n"
      "constraints; no weakly dominated point), with the winning catalogue combination of each stretch, the\n"
      "switch points where it changes, the hypervolume, the knee and, per point, the full design and the\n"
      "`heliodrone design --set ...` that reproduces it. A formulation with [field]/[path] gives the coupled\n"
      "front (fleet-cost, field-time, drones, devices) over every point of the joint search.\n"
      "Exit status: 0 a front, 2 bad formulation, catalogue or option (an unknown objective lists the valid\n"
      "ones), 3 infeasible (no design meets the constraints), 1 solver failure or gnuplot missing with --out.");
  sub->add_option("FORMULATION", args->formulation, "formulation TOML file with [design] (or [field]/[path])")
      ->required();
  sub->add_option(
         "--objectives", args->objectives,
         "two or three of: " + pareto::pareto_objective_names() +
             "\n(mass, empty-mass, payload in g; cost, fleet-cost in USD; flight-time in min; field-time in h;\n"
             "thrust-margin a ratio; drones and devices counts); sorted along the first")
      ->required();
  add_registered(sub, "pareto.points", args->job.front.max_points);
  add_registered(sub, "pareto.hv_tolerance", args->job.front.hv_tolerance);
  add_registered(sub, "pareto.switch_tolerance", args->job.front.switch_tolerance);
  sub->add_option("--range", args->ranges,
                  "NAME=LO:HI, either end optional: the end its constraint holds (a lower flight time, an upper\n"
                  "mass) constrains every point; the other end bounds the sweep; repeatable");
  sub->add_option("--reference", args->reference,
                  "hypervolume reference point, one value per objective in their units (default: the worst value\n"
                  "of each objective on the front, 10 % of its range beyond)");
  sub->add_option("--set", args->sets,
                  "KEY.PATH=VALUE: set a formulation key before reading (as for design); repeatable");
  sub->add_option("--catalog", args->catalog_dir, "catalogue folder in place of the formulation's");
  add_registered(sub, "pareto.nlp", args->job.front.nlp);
  add_registered(sub, "pareto.time_limit_s", args->job.front.time_limit_s);
  add_registered(sub, "pareto.max_drones", args->max_drones);
  sub->add_option("--out", args->out_dir,
                  "folder for front.json, front.csv and front.svg (gnuplot; with front.dat, front.gp)");
  sub->add_option("--format", args->format, "table, json or csv")->check(CLI::IsMember({"table", "json", "csv"}));
  return [args]() {
    args->job.objectives = args->objectives;
    return run_pareto_command(*args);
  };
});

}  // namespace
}  // namespace heliodrone::cli
