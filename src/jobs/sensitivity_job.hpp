#pragma once
// The sensitivity job as a library call: a formulation in, a sensitivity study of its optimum
// out (sensitivity/study.hpp says what is computed and how), which writes itself as JSON and a
// table and writes sensitivity.json with its plots (report/sensitivity_plots.hpp).
//
//   auto f = load_formulation("formulations/thesis-40min.toml");
//   auto catalog = load_catalog(f->catalog_dir);
//   auto r = jobs::run_sensitivity(*f, *catalog, {});   // Expected<SensitivityJobResult>
//   std::cout << r->to_json().dump(2);
//
// A design formulation ([design] only) is studied as it stands. A coupled formulation
// ([field]/[path], [coupled] sizing = "design") first runs the coupled loop (not the joint
// search) and studies its final drone: the [design] problem with one device and the loop's
// water per device, the loop's design objective and its design flight time as the required
// flight time. The study holds the loop's outcome fixed (water and flight time are parameters
// like any other); what a changed drone would do to the flight path is not followed.
//
// Thread safety: as the design job (the multipliers' Ipopt solve is one per process at a time).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"
#include "../sensitivity/study.hpp"

namespace heliodrone {
class OutputFiles;
}

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT SensitivityJobOptions {
  std::vector<std::string> parameters;  // key paths; empty: sensitivity::default_parameters
  std::string nlp = "ipopt";            // multipliers: "ipopt" or "nlopt" (least squares)
  bool curves = false;                  // the objective across each range (needed by write_outputs' plots)
  sensitivity::StudyOptions study;      // tolerances; its parameters/nlp/curves are replaced by the above
};

// The coupled loop's outcome the final drone was sized for.
struct HELIODRONE_EXPORT CoupledContext {
  int devices = 0, cycles = 0, iterations = 0;
  double water_l = 0;
  double design_flight_time_min = 0;
  DesignObjective design_objective = DesignObjective::kMinMass;
};

struct HELIODRONE_EXPORT SensitivityJobResult {
  std::string file;
  std::string catalog_dir, catalog_source;
  std::optional<CoupledContext> coupled;
  sensitivity::SensitivityReport report;

  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
  // sensitivity.json, tornado.svg and one range-<parameter>.svg per parameter with a curve (each
  // beside its gnuplot data and script) into `dir`, all or none (core/output_files.hpp); the
  // files written, or an Error (kIo; nothing left behind).
  Expected<std::vector<std::string>> write_outputs(const std::string& dir) const;
  // The same into files staged in `out` (a caller stages before the work, so an unwritable folder
  // is refused first); `out.commit()` is the caller's. Throws HeliodroneError (kIo).
  std::vector<std::string> write_outputs(OutputFiles& out, const std::string& dir) const;
};

// Errors: kInvalidInput (no [design]; a coupled job sized by the sweep; an unknown parameter:
// the message lists the valid ones), kInfeasible (no design), kSolverFailure.
HELIODRONE_EXPORT Expected<SensitivityJobResult> run_sensitivity(const Formulation& formulation, const Catalog& catalog,
                                                                 const SensitivityJobOptions& options);

}  // namespace heliodrone::jobs
