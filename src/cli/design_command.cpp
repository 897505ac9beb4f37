// heliodrone design: the design optimiser, and the coupled job for formulations with
// [field]/[path]. Parses arguments, calls the job layer (src/jobs/), prints.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli/command.hpp"
#include "formulation/formulation.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/opening.hpp"
#include "report/coupled_report.hpp"

namespace heliodrone::cli {
namespace {

struct DesignArgs {
  std::string formulation;
  std::vector<std::string> sets;  // --set key.path=value
  std::string catalog_dir;
  std::string format = "table";
  jobs::DesignJobOptions design;
  bool nlp_given = false;  // --nlp on the command line (the coupled job has its own default)
  bool no_explain = false;
  // The coupled job only (a formulation with [field]/[path]).
  std::string out_dir;
  bool no_joint = false;
  std::string joint_objective;
  int max_drones = 0;
  std::string drawing;
};

int run_coupled(const Formulation& f, const DesignArgs& args) {
  jobs::CoupledJobOptions co;
  if (args.nlp_given) co.nlp = args.design.nlp;
  co.joint = !args.no_joint;
  if (JointObjective jo; joint_objective_from_string(args.joint_objective, jo)) co.joint_objective = jo;
  if (args.max_drones > 0) co.max_drones = args.max_drones;
  if (!args.drawing.empty()) co.drawing = drawing_detail_from_string(args.drawing);
  if (!args.out_dir.empty() && !gnuplot_version()) {
    // Refuse before the work rather than leave a partial report.
    std::cerr << "heliodrone: gnuplot is not installed (Debian: apt-get install gnuplot-nox); --out needs it for "
                 "the plots, so nothing was written\n";
    return kExitFailure;
  }
  const bool tty = isatty(fileno(stderr));
  if (tty) co.progress = [](const std::string& line) { std::cerr << "\r  " << line << "   " << std::flush; };
  auto catalog = jobs::open_catalog(f, jobs::CatalogUse::kIfNeeded);
  if (!catalog) return report_error(catalog.error());
  const auto ran = jobs::run_coupled(f, *catalog ? &**catalog : nullptr, co);
  if (tty) std::cerr << "\n";
  if (!ran) return report_error(ran.error());
  const jobs::CoupledJobResult& result = *ran;
  if (result.status != jobs::CoupledStatus::kDesign) {
    std::cout << (args.format == "json" ? result.to_json().dump(2) + "\n" : result.to_table());
    std::cerr << "heliodrone: " << jobs::to_string(result.status) << ": " << result.message << "\n";
    return exit_status(result.outcome());
  }
  std::vector<std::string> written;
  if (!args.out_dir.empty()) {
    auto w = result.write_outputs(args.out_dir);
    if (!w) {
      std::cerr << "heliodrone: " << w.error().to_string() << "\n";
      return kExitFailure;
    }
    written = *w;
  }
  if (args.format == "json") {
    auto j = result.to_json();
    j["files"] = written;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << result.to_table();
    if (!written.empty()) {
      std::cout << "\nFiles (with the plots' gnuplot data and scripts, hover-time.{dat,gp}, field-path.{dat,gp})\n";
      for (const auto& w : written) std::cout << "  " << w << "\n";
    }
  }
  return kExitOk;
}

int run_design(DesignArgs args) {
  std::vector<Override> overrides;
  for (const auto& s : args.sets) {
    auto o = parse_override(s);
    if (!o) return report_error(o.error());
    overrides.push_back(*o);
  }
  // [design], unless [field]/[path] make it the coupled job.
  auto f = jobs::open_formulation(args.formulation, overrides, args.catalog_dir, jobs::Needs::Requires::kDesignOrField);
  if (!f) return report_error(f.error());
  if (f->field) return run_coupled(*f, args);
  if (!args.out_dir.empty() || args.no_joint || !args.joint_objective.empty() || args.max_drones > 0 ||
      !args.drawing.empty()) {
    return report_error(Error{ErrorCode::kInvalidInput,
                              "--out, --no-joint, --joint-objective, --max-drones and --drawing are for the coupled "
                              "job (a formulation with [field]/[path])",
                              SourcePos{args.formulation, 0, 0, ""}});
  }
  if (auto why = args.design.validate(); !why.empty()) {
    return report_error(Error{ErrorCode::kInvalidInput, why, SourcePos{"(options)", 0, 0, ""}});
  }
  auto catalog = jobs::open_catalog(*f, jobs::CatalogUse::kAlways);
  if (!catalog) return report_error(catalog.error());
  auto job = jobs::DesignJob::create(*f, **catalog);
  if (!job) return report_error(job.error());
  args.design.explain = !args.no_explain;
  const bool tty = isatty(fileno(stderr));
  if (tty) {
    args.design.progress = [](const bnb::Progress& p) {
      std::cerr << fmt::format("\r  {} nodes, {} open, best {:.6g}, bound {:.6g}, {:.1f} s   ", p.nodes, p.open_nodes,
                               p.incumbent, p.bound, p.seconds)
                << std::flush;
      return true;
    };
  }
  const auto r = job->run(args.design);
  if (tty && r.summary.seconds_total >= 0.5) std::cerr << "\n";
  if (!r.call) return report_error(r.call.error());
  std::cout << (args.format == "json" ? r.to_json().dump(2) + "\n" : r.to_table());
  return exit_status(r.outcome());
}

CommandRegistration reg(20, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<DesignArgs>();
  auto* sub = app.add_subcommand(
      "design",
      "Choose motor, propeller, ESC, battery capacity and rotor count from the catalogue to optimise the\n"
      "formulation's [design] objective (branch-and-bound over catalogue subsets, exact against enumeration).\n"
      "A formulation that also has [field]/[path] is the coupled job (the main job, run by `heliodrone` with\n"
      "no arguments): the flight-path model and the sizing are iterated to a fixed point, then the joint\n"
      "optimum over devices, water, cycles, drones and components is searched.\n"
      "The catalogue is the formulation's [formulation] catalog, by default the catalog/ folder beside the\n"
      "formulation's folder; the output names the one used and every default the formulation did not set.\n"
      "Exit status: 0 design found, 2 bad formulation, catalogue or option, 3 infeasible,\n"
      "1 solver failure, no convergence, or gnuplot missing with --out.");
  sub->add_option("FORMULATION", args->formulation,
                  "formulation TOML file with a [design] section (and [field]/[path] for the coupled job);\n"
                  "every key is in docs/reference.md")
      ->required();
  sub->add_option("--set", args->sets,
                  "KEY.PATH=VALUE: set a formulation key before reading (the value in TOML), e.g.\n"
                  "--set design.payload.water_g=800 --set 'design.rotors=[4,6]'; repeatable");
  add_registered(sub, "design.solver", args->design.solver);
  auto* nlp = add_registered(sub, "design.nlp", args->design.nlp);
  sub->add_option("--catalog", args->catalog_dir, "catalogue folder in place of the formulation's");
  sub->add_option("--format", args->format, "table or json")->check(CLI::IsMember({"table", "json"}));
  add_registered(sub, "design.top", args->design.top, " (JSON: alternatives)");
  add_registered(sub, "design.active_tolerance", args->design.active_tolerance);
  sub->add_flag("--no-explain", args->no_explain,
                "skip the explanations: the better designs the constraints excluded, and for an infeasible\n"
                "problem what relaxing each constraint alone would do");
  add_registered(sub, "design.max_nodes", args->design.max_nodes);
  add_registered(sub, "design.time_limit_s", args->design.time_limit_s);
  auto* coupled = "Coupled job (a formulation with [field]/[path])";
  sub->add_option("--out", args->out_dir,
                  "folder for design.json, path.svg, timeline.csv, hover-time.svg and field-path.svg (gnuplot)")
      ->group(coupled);
  sub->add_flag("--no-joint", args->no_joint, "run the thesis's loop only, not the joint optimum")->group(coupled);
  sub->add_option("--joint-objective", args->joint_objective,
                  "what the joint optimum seeks (replaces [coupled] joint_objective)")
      ->check(CLI::IsMember(joint_objective_names()))
      ->group(coupled);
  sub->add_option("--drawing", args->drawing,
                  "path.svg and field-path.svg detail with --out: auto (default: a summary of sectors, stations and\n"
                  "landing density above 3000 heliostats, every leg below), summary, or full")
      ->check(CLI::IsMember({"auto", "summary", "full"}))
      ->group(coupled);
  add_registered(sub, "coupled.max_drones", args->max_drones)->group(coupled);
  return [args, nlp]() {
    args->nlp_given = nlp->count() > 0;
    return run_design(*args);
  };
});

}  // namespace
}  // namespace heliodrone::cli
