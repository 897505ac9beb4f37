#pragma once
// The command line that re-runs a result as one design: what the Pareto job prints for each point
// and the sensitivity job for each constraint switched off.

#include <string>
#include <vector>

#include "../formulation/formulation.hpp"

namespace heliodrone::jobs {

// `heliodrone design FILE [--catalog DIR] [--set K=V ...]`, shell-quoted, with the catalogue when
// the command line gave it (catalog_source "--catalog": the formulation alone would look for its
// own) and the run's overrides. Callers append their own --set.
std::string design_command(const std::string& file, const std::string& catalog_source, const std::string& catalog_dir,
                           const std::vector<Override>& overrides);

}  // namespace heliodrone::jobs
