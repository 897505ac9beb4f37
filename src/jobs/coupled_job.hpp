#pragma once
// The coupled job (the main job) as a library call: a formulation with [field]/[path] (and
// [design] or [sweep]) sized and flown together: the thesis's loop to a fixed point, then the
// joint optimum over devices, water, cycles, drones and components. The result holds the whole
// report, writes itself as JSON and as a table, and writes its files (design.json, path.svg,
// timeline.csv, the gnuplot plots) with write_outputs.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../design/joint.hpp"
#include "../design/sizer.hpp"
#include "../formulation/formulation.hpp"
#include "../report/coupled_report.hpp"

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT CoupledJobOptions {
  std::string nlp = "none";                       // node NLP of the drone's branch-and-bound (none: exact bracketing)
  bool joint = true;                              // false: the loop only
  std::optional<JointObjective> joint_objective;  // replaces [coupled] joint_objective
  std::optional<int> max_drones;                  // replaces [coupled] max_drones
  DrawingDetail drawing = DrawingDetail::kAuto;   // path.svg and field-path.svg: summary above 3000 heliostats
  std::function<void(const std::string&)> progress;  // one line of progress text (loop, joint search)
};

enum class CoupledStatus { kDesign, kInfeasible, kFailed };
HELIODRONE_EXPORT const char* to_string(CoupledStatus s);

struct HELIODRONE_EXPORT CoupledJobResult {
  CoupledStatus status = CoupledStatus::kFailed;
  std::string message;                 // when not a design: what could not be met, or why it failed
  std::shared_ptr<const Field> field;  // the report points into it
  CoupledReport report;                // loop, joint optimum, final run, curves
  std::string catalog_dir, catalog_source;
  std::vector<DefaultUsed> defaults;

  Outcome outcome() const;  // kDone a design, kInfeasible, kFailed
  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
  // design.json, path.svg, timeline.csv, hover-time.svg, field-path.svg (with their gnuplot data
  // and scripts) into `dir`; the names written, or an Error (nothing left behind) when a file
  // cannot be written or gnuplot fails.
  Expected<std::vector<std::string>> write_outputs(const std::string& dir) const;
};

// The drone sizer the coupled job uses for a formulation (the catalogue's branch-and-bound, or the
// thesis's fixed-mass sweep), for other jobs over the coupled model (the Pareto front).
HELIODRONE_EXPORT std::unique_ptr<DroneSizer> make_coupled_sizer(const Formulation& formulation,
                                                                 const CoupledSpec& spec, const Catalog* catalog,
                                                                 const CoupledJobOptions& options);

// `catalog` is needed when [coupled] sizing = "design" (or the sweep names catalogue parts);
// it may be null otherwise. Bad input is an Error (kInvalidInput); never throws.
HELIODRONE_EXPORT Expected<CoupledJobResult> run_coupled(const Formulation& formulation, const Catalog* catalog,
                                                         const CoupledJobOptions& options);

// Loads the formulation (with overrides) and the catalogue it needs, then runs.
HELIODRONE_EXPORT Expected<CoupledJobResult> run_coupled(const std::string& formulation_path,
                                                         const std::vector<Override>& overrides,
                                                         const CoupledJobOptions& options,
                                                         const std::string& catalog_dir = "");

}  // namespace heliodrone::jobs
