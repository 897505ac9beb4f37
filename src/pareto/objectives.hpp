#pragma once
// The objectives a Pareto front can trade off, by their command-line names. Each design
// objective is one of the design model's objectives (model/objectives.hpp) with the constraint
// that bounds it (model/constraints.hpp): the epsilon-constraint method optimises one and holds
// the others by their constraints, so the front is made of the same solves `heliodrone design`
// makes. The coupled objectives are measured on the coupled model's points (design/joint.hpp).
// Units are the constraints' (g, USD, min, ratio) so an epsilon is a constraint limit as it is.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "../model/constraints.hpp"
#include "../model/objectives.hpp"

namespace heliodrone::pareto {

enum class ParetoObjective {
  kMass,          // "mass": all-up mass [g], minimised
  kEmptyMass,     // "empty-mass": mass without payload [g], minimised
  kCost,          // "cost": parts cost by the price model [USD], minimised
  kFlightTime,    // "flight-time": hover flight time [min], maximised
  kPayload,       // "payload": devices, water and extra payload [g], maximised
  kThrustMargin,  // "thrust-margin": full-throttle thrust over weight [ratio], maximised
  kFleetCost,     // "fleet-cost": drones x (drone + devices) [USD], minimised (coupled)
  kFieldTime,     // "field-time": time to clean the field once [h], minimised (coupled)
  kDrones,        // "drones": drones in the fleet, minimised (coupled)
  kDevices,       // "devices": cleaning devices in the fleet (drones x devices per drone), minimised (coupled)
};

struct ParetoObjectiveDef {
  ParetoObjective id;
  const char* name;
  bool maximised;
  const char* unit;
  bool coupled;            // measured on the coupled model (a formulation with [field])
  DesignObjective design;  // design objectives: what the branch-and-bound optimises
  Constraint constraint;   // ... and the constraint an epsilon sets
  double factor;           // design objective units (model/objectives.hpp) -> this unit
  const char* meaning;
};

std::span<const ParetoObjectiveDef> pareto_objective_table();
const ParetoObjectiveDef& pareto_objective_def(ParetoObjective o);
std::optional<ParetoObjective> pareto_objective_by_name(std::string_view name);
// "mass, empty-mass, cost, ..." (for messages).
std::string pareto_objective_names();
inline const char* to_string(ParetoObjective o) { return pareto_objective_def(o).name; }

// Minimisation form: the value for minimised objectives, minus it for maximised ones.
inline double to_min_form(ParetoObjective o, double value) {
  return pareto_objective_def(o).maximised ? -value : value;
}
inline double from_min_form(ParetoObjective o, double y) { return pareto_objective_def(o).maximised ? -y : y; }

// "mass,flight-time" -> the objectives; "" and a reason when a name is unknown (the reason lists
// the valid names), repeated, or there are not two or three, or coupled and design ones are mixed.
struct ObjectiveList {
  std::vector<ParetoObjective> objectives;
  std::string error;
};
ObjectiveList parse_objectives(std::string_view list);

}  // namespace heliodrone::pareto
