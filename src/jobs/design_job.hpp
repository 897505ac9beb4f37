#pragma once
// The design job as a library call: a loaded formulation (plus overrides) and a catalogue in, a
// self-contained result out, which writes itself as JSON and as a table. The CLI's `design`
// parses arguments, calls this and prints; batch, Pareto and sensitivity studies call it too.
//
//   auto f = load_formulation("formulations/thesis-40min.toml", {{"design.payload.water_g", "600"}});
//   auto catalog = load_catalog(f->catalog_dir);
//   auto job = jobs::DesignJob::create(*f, *catalog);       // builds the problem once
//   jobs::DesignJobResult r = job->run({});                // options: solver, NLP, --top, ...
//   std::cout << r.to_json().dump(2);
//   job->set_parameter("design.payload.water_g", 800);     // re-solve without the catalogue
//   r = job->run({});
//
// Thread safety: a DesignJob is not shared between threads; with the "ipopt" node NLP, solve in
// one thread per process (Ipopt 3.11 with MUMPS is not thread-safe); "nlopt" and "none" may run
// in threads, one DesignJob each.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../bnb/explain.hpp"
#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"
#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT DesignJobOptions {
  std::string solver = "bnb";  // "bnb", "enumerate", "bonmin" (when built with Bonmin)
  std::string nlp = "ipopt";   // node NLP: "ipopt", "nlopt", "none"
  long max_nodes = 10'000'000;
  double time_limit_s = 3600;
  int top = 1;                               // the N best distinct designs (alternatives)
  double active_tolerance = 1e-3;            // relative: a constraint within this of its limit is active
  bool explain = true;                       // excluded better designs; relaxations when infeasible
  int explain_count = 5;                     // excluded designs listed at most
  std::vector<bnb::DesignPoint> incumbents;  // warm start (from a neighbouring solve)
  std::optional<double> cutoff;              // only designs better than this
  std::function<bool(const bnb::Progress&)> progress;
  // Makes the node NLP solver in place of `nlp` (bnb::SolverOptions::nlp_factory): a batch hands
  // out one long-lived Ipopt solver, whose application is set up once, instead of one per solve.
  std::function<std::unique_ptr<nlp::NlpSolver>()> nlp_factory;
  // "" when valid, else what is wrong.
  std::string validate() const;
};

struct HELIODRONE_EXPORT DesignJobResult {
  // Whether the call ran, apart from what it found (HiGHS's two statuses): a bad option
  // (kInvalidInput) or a solver this build leaves out (kUnavailable) is a call error; optimal,
  // infeasible and limit are the summary's.
  Status call;
  std::string name, file;  // formulation
  std::string catalog_dir, catalog_source;
  DesignObjective objective = DesignObjective::kMaxFlightTime;
  std::string solver, nlp;
  double active_tolerance = 1e-3;
  bnb::Summary summary;                                // status, design, alternatives, search statistics
  std::vector<bnb::ExcludedDesign> excluded;           // better designs the constraints excluded
  std::vector<bnb::ConstraintRelaxation> relaxations;  // when infeasible
  std::vector<DefaultUsed> defaults;                   // formulation values not given
  std::vector<Override> overrides;
  std::vector<std::pair<std::string, double>> parameters;  // set on the built problem since

  bool has_design() const { return summary.design.has_value(); }
  // kDone with a design, kInfeasible, kFailed (solver failure, or a limit with no design), or
  // the call error's.
  Outcome outcome() const;
  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
};

// JSON of one design as `design` prints it (ids, capacity, performance, constraints).
HELIODRONE_EXPORT nlohmann::ordered_json design_json(const bnb::DesignRecord& d);

class HELIODRONE_EXPORT DesignJob {
 public:
  // Builds the problem from the formulation's [design] and the catalogue (once).
  static Expected<DesignJob> create(const Formulation& formulation, const Catalog& catalog);

  // Never throws: a refused option or a failure inside the solve is the result's `call`.
  DesignJobResult run(const DesignJobOptions& options) const;
  // Re-solve with one number changed (formulation key path; model/parameters.hpp lists them).
  Status set_parameter(std::string_view key_path, double value);
  Status set_parameters(const DesignParameters& parameters);
  const bnb::Problem& problem() const { return problem_; }
  const Formulation& formulation() const { return formulation_; }

 private:
  DesignJob(Formulation f, bnb::Problem p) : formulation_(std::move(f)), problem_(std::move(p)) {}
  void solve(const DesignJobOptions& options, DesignJobResult& r) const;
  Formulation formulation_;
  bnb::Problem problem_;
  std::vector<std::pair<std::string, double>> parameters_;
};

// Loads the formulation (with overrides) and its catalogue (or `catalog_dir`), then runs.
HELIODRONE_EXPORT Expected<DesignJobResult> run_design(const std::string& formulation_path,
                                                       const std::vector<Override>& overrides,
                                                       const DesignJobOptions& options,
                                                       const std::string& catalog_dir = "");

// `s` quoted for a POSIX shell (single quotes), for the commands the jobs print to re-run a result.
HELIODRONE_EXPORT std::string shell_quoted(const std::string& s);

}  // namespace heliodrone::jobs
