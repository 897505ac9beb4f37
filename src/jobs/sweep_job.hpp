#pragma once
// The thesis's sweep (Table 4.4, Figures 3.14 and 4.2) as a library call: the result writes
// itself as JSON (an array of rows with exactly the row keys), CSV and an aligned table.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"
#include "../sweep/sweep.hpp"

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT SweepJobOptions {
  std::vector<double> targets_min;  // replaces [sweep] targets_min when not empty (each > 0)
  bool curve = false;               // every capacity for every propeller
};

struct HELIODRONE_EXPORT SweepJobResult {
  std::string name;
  SweepProblem problem;  // what was flown (rotors, battery, cases)
  SweepResult result;    // rows and notes
  std::string propulsion;

  // The row keys, in order; JSON objects and CSV columns carry exactly these.
  static const std::vector<std::string>& row_keys(bool curve);
  nlohmann::ordered_json to_json() const;
  std::string to_csv() const;
  std::string to_table() const;
};

// `catalog` may be null when the formulation names no catalogue parts. Bad input (no [sweep], a
// bad target) is an Error (kInvalidInput) with its position; never throws.
HELIODRONE_EXPORT Expected<SweepJobResult> run_sweep_job(const Formulation& formulation, const Catalog* catalog,
                                                         const SweepJobOptions& options);

}  // namespace heliodrone::jobs
