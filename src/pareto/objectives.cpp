#include "pareto/objectives.hpp"

#include <array>

#include <fmt/format.h>

namespace heliodrone::pareto {
namespace {

// Coupled objectives have no design objective or constraint of their own; the fields are unused.
constexpr DesignObjective kNoDesign = DesignObjective::kMinCost;
constexpr Constraint kNoConstraint = Constraint::kMaxCost;

const std::array<ParetoObjectiveDef, 10> kTable = {{
    {ParetoObjective::kMass, "mass", false, "g", false, DesignObjective::kMinMass, Constraint::kMaxAuw, 1000.0,
     "all-up mass (min-mass / max_auw_g)"},
    {ParetoObjective::kEmptyMass, "empty-mass", false, "g", false, DesignObjective::kMinEmptyMass,
     Constraint::kMaxEmptyMass, 1000.0, "mass without the payload (min-empty-mass / max_empty_mass_g)"},
    {ParetoObjective::kCost, "cost", false, "USD", false, DesignObjective::kMinCost, Constraint::kMaxCost, 1.0,
     "parts cost by the price model (min-cost / max_cost_usd)"},
    {ParetoObjective::kFlightTime, "flight-time", true, "min", false, DesignObjective::kMaxFlightTime,
     Constraint::kMinFlightTime, 1.0, "hover flight time (max-flight-time / min_flight_time_min)"},
    {ParetoObjective::kPayload, "payload", true, "g", false, DesignObjective::kMaxPayload, Constraint::kMinPayload,
     1000.0, "payload carried: devices, water and extra payload (max-payload / min_payload_g)"},
    {ParetoObjective::kThrustMargin, "thrust-margin", true, "ratio", false, DesignObjective::kMaxThrustMargin,
     Constraint::kMinThrustMargin, 1.0,
     "full-throttle thrust of all rotors over the weight (max-thrust-margin / min_thrust_margin)"},
    {ParetoObjective::kFleetCost, "fleet-cost", false, "USD", true, kNoDesign, kNoConstraint, 1.0,
     "drones x (drone + devices per drone x device price)"},
    {ParetoObjective::kFieldTime, "field-time", false, "h", true, kNoDesign, kNoConstraint, 1.0,
     "time to clean the field once (airborne, idle, charging)"},
    {ParetoObjective::kDrones, "drones", false, "", true, kNoDesign, kNoConstraint, 1.0, "drones in the fleet"},
    {ParetoObjective::kDevices, "devices", false, "", true, kNoDesign, kNoConstraint, 1.0,
     "cleaning devices in the fleet (drones x devices per drone)"},
}};

}  // namespace

std::span<const ParetoObjectiveDef> pareto_objective_table() { return kTable; }

const ParetoObjectiveDef& pareto_objective_def(ParetoObjective o) { return kTable[static_cast<std::size_t>(o)]; }

std::optional<ParetoObjective> pareto_objective_by_name(std::string_view name) {
  for (const auto& d : kTable) {
    if (name == d.name) return d.id;
  }
  return std::nullopt;
}

std::string pareto_objective_names() {
  std::string out;
  for (const auto& d : kTable) out += (out.empty() ? "" : ", ") + std::string(d.name);
  return out;
}

ObjectiveList parse_objectives(std::string_view list) {
  ObjectiveList out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    std::string_view name =
        list.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
    auto o = pareto_objective_by_name(name);
    if (!o) {
      out.error = fmt::format("'{}' is not an objective; the objectives are: {}", name, pareto_objective_names());
      out.objectives.clear();
      return out;
    }
    for (auto x : out.objectives) {
      if (x == *o) {
        out.error = fmt::format("'{}' is listed twice", name);
        out.objectives.clear();
        return out;
      }
    }
    out.objectives.push_back(*o);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (out.objectives.size() < 2 || out.objectives.size() > 3) {
    out.error = fmt::format("a front needs two or three objectives, got {}; the objectives are: {}",
                            out.objectives.size(), pareto_objective_names());
    out.objectives.clear();
    return out;
  }
  const bool coupled = pareto_objective_def(out.objectives.front()).coupled;
  for (auto x : out.objectives) {
    if (pareto_objective_def(x).coupled != coupled) {
      out.error =
          "design objectives (mass, empty-mass, cost, flight-time, payload, thrust-margin) and coupled ones "
          "(fleet-cost, field-time, drones, devices) cannot share a front";
      out.objectives.clear();
      return out;
    }
  }
  return out;
}

}  // namespace heliodrone::pareto
