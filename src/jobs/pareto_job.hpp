#pragma once
// The Pareto job as a library call: a formulation (plus overrides), the objectives by name, and
// the front back as a result that writes itself as JSON, a table and CSV, and writes front.json,
// front.csv and front.svg (gnuplot) whole or not at all.
//
//   jobs::ParetoJobOptions o;
//   o.objectives = "mass,flight-time";
//   auto r = jobs::run_pareto("formulations/thesis-40min.toml", {{"design.required_flight_time_min", "10"}}, o);
//   std::cout << r->to_json().dump(2);
//
// A formulation with [design] gives design fronts (mass, empty-mass, cost, flight-time, payload,
// thrust-margin; pareto/design_front.hpp); one with [field]/[path] gives coupled fronts
// (fleet-cost, field-time, drones, devices; pareto/coupled_front.hpp).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"
#include "../pareto/coupled_front.hpp"
#include "../pareto/design_front.hpp"
#include "design_job.hpp"

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT ParetoJobOptions {
  std::string objectives;         // "mass,flight-time[,cost]"
  pareto::FrontOptions front;     // points, tolerances, ranges, reference, NLP
  std::optional<int> max_drones;  // coupled: replaces [coupled] max_drones
  // One line of progress text (coupled fronts: the joint search).
  std::function<void(const std::string&)> progress_text;
};

struct HELIODRONE_EXPORT ParetoJobResult {
  Status call;             // whether the call ran (DesignJobResult::call)
  std::string name, file;  // formulation
  std::string catalog_dir, catalog_source;
  std::vector<DefaultUsed> defaults;
  std::vector<Override> overrides;
  bool coupled = false;
  std::vector<pareto::ParetoObjective> objectives;
  pareto::DesignFront design;          // when !coupled
  pareto::CoupledFront coupled_front;  // when coupled

  pareto::FrontStatus status() const { return coupled ? coupled_front.status : design.status; }
  // A design front whose search was stopped early (time limit, caller, solver limit).
  bool partial() const { return !coupled && design.status == pareto::FrontStatus::kFront && design.partial.partial; }
  // kDone a front, kPartial a front stopped early, kInfeasible, kFailed, or the call error's.
  Outcome outcome() const;
  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
  std::string to_csv() const;
  // front.json, front.csv, front.svg (+ front.dat, front.gp) into dir, all or none; the names.
  Expected<std::vector<std::string>> write_outputs(const std::string& dir) const;
};

// `catalog` may be null for a coupled formulation sized by the thesis's sweep. Never throws: a
// refused input or a failure is the result's `call`.
HELIODRONE_EXPORT ParetoJobResult run_pareto(const Formulation& formulation, const Catalog* catalog,
                                             const ParetoJobOptions& options);
// Loads the formulation (with overrides) and the catalogue it needs (or `catalog_dir`), then runs.
HELIODRONE_EXPORT Expected<ParetoJobResult> run_pareto(const std::string& formulation_path,
                                                       const std::vector<Override>& overrides,
                                                       const ParetoJobOptions& options,
                                                       const std::string& catalog_dir = "");

}  // namespace heliodrone::jobs
