// heliodrone sensitivity: shadow prices, derivatives and ranges of a formulation's optimum.
// Parses arguments, calls the job layer (src/jobs/sensitivity_job.hpp), prints.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.hpp"
#include "core/output_files.hpp"
#include "formulation/formulation.hpp"
#include "jobs/opening.hpp"
#include "jobs/sensitivity_job.hpp"
#include "report/coupled_report.hpp"

namespace heliodrone::cli {
namespace {

struct SensitivityArgs {
  std::string formulation;
  std::vector<std::string> params;
  std::vector<std::string> sets;
  std::string catalog_dir;
  std::string out_dir;
  std::string format = "table";
  std::string nlp = "ipopt";
};

int run(const SensitivityArgs& args) {
  std::vector<Override> overrides;
  for (const auto& s : args.sets) {
    auto o = parse_override(s);
    if (!o) throw HeliodroneError(o.error());
    overrides.push_back(*o);
  }
  auto f = jobs::open_formulation(args.formulation, overrides, args.catalog_dir, jobs::Needs::Requires::kDesign);
  if (!f) throw HeliodroneError(f.error());
  // Refuse what would stop the writing before the work: no gnuplot, an unwritable folder.
  std::optional<OutputFiles> out;
  if (!args.out_dir.empty()) {
    if (!gnuplot_version()) {
      std::cerr << "heliodrone: gnuplot is not installed (Debian: apt-get install gnuplot-nox); --out needs it for "
                   "the plots, so nothing was written\n";
      return kExitFailure;
    }
    out.emplace();
    out->stage(std::filesystem::absolute(args.out_dir) / "sensitivity.json");
  }
  auto catalog = jobs::open_catalog(*f, jobs::CatalogUse::kAlways);
  if (!catalog) throw HeliodroneError(catalog.error());
  jobs::SensitivityJobOptions o;
  o.parameters = args.params;
  o.nlp = args.nlp;
  o.curves = out.has_value();
  const bool tty = isatty(fileno(stderr));
  if (tty) std::cerr << "  sensitivity study..." << std::flush;
  auto r = jobs::run_sensitivity(*f, **catalog, o);
  if (tty) std::cerr << "\r                      \r" << std::flush;
  if (!r) throw HeliodroneError(r.error());
  std::vector<std::string> written;
  if (out) {
    written = r->write_outputs(*out, args.out_dir);
    out->commit();
  }
  if (args.format == "json") {
    auto j = r->to_json();
    j["files"] = written;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << r->to_table();
    if (!written.empty()) {
      std::cout << "\nFiles (each plot beside its gnuplot data and script, *.dat, *.gp)\n";
      for (const auto& w : written) std::cout << "  " << w << "\n";
    }
  }
  return kExitOk;
}

CommandRegistration reg(25, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<SensitivityArgs>();
  auto* sub = app.add_subcommand(
      "sensitivity",
      "Constraint sensitivity study of the formulation's optimum: for each constraint its shadow price (change\n"
      "of the optimal objective per unit of the limit, from Ipopt's multipliers) and the optimum with it\n"
      "switched off; for each parameter the derivatives of the optimum (objective, capacity, all-up mass, hover\n"
      "power, elasticity) at the fixed catalogue choice, by the KKT system, flagged where the point is degenerate,\n"
      "and the interval over which the catalogue choice stays optimal, with the design that takes over past each\n"
      "end (bracketing and bisection over the branch-and-bound). A coupled formulation ([field]/[path]) is\n"
      "studied at its loop's final drone.\n"
      "Exit status: 0 done, 2 bad formulation, option or parameter name (the valid names are listed),\n"
      "3 infeasible, 1 solver failure, or gnuplot missing / a file not written with --out.");
  sub->add_option("FORMULATION", args->formulation, "formulation TOML file with a [design] section")->required();
  sub->add_option("--params", args->params,
                  "P1,P2,...: the parameters to study, by formulation key path (e.g. design.payload.water_g,\n"
                  "physics.altitude_m, design.constraints.thrust_to_weight); default: payload, masses, air,\n"
                  "figure of merit, depth of discharge, own battery lines' slopes and every enabled limit")
      ->delimiter(',');
  sub->add_option("--set", args->sets, "KEY.PATH=VALUE: set a formulation key before reading; repeatable");
  sub->add_option("--catalog", args->catalog_dir, "catalogue folder in place of the formulation's");
  sub->add_option("--out", args->out_dir,
                  "folder for sensitivity.json, tornado.svg and range-<parameter>.svg (gnuplot), all or none");
  sub->add_option("--format", args->format, "table or json")->check(CLI::IsMember({"table", "json"}));
  add_registered(sub, "sensitivity.nlp", args->nlp);
  return [args]() { return run(*args); };
});

}  // namespace
}  // namespace heliodrone::cli
