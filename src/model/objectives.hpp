#pragma once
// The objective table: every objective the design optimiser offers, defined once (name, sense,
// unit, whether it needs a required flight time, and its value). The formulation reader, the
// problem, the node relaxation, the Bonmin model and the reports all use this table.

#include <optional>
#include <span>
#include <string_view>

#include "design_model.hpp"

namespace heliodrone {

enum class DesignObjective {
  kMaxFlightTime,      // "max-flight-time": hover flight time [min]
  kMaxScreeningScore,  // "max-screening-score": mean hover time over a list of capacities [min]
  kMinMass,            // "min-mass": all-up mass [kg] for the required flight time
  kMinCost,            // "min-cost": parts cost [USD] for the required flight time
  kMaxPayload,         // "max-payload": payload [kg] for the required flight time
  kMinEmptyMass,       // "min-empty-mass": all-up mass without the payload [kg] for the required flight time
  kMaxThrustMargin,    // "max-thrust-margin": full-throttle thrust over weight [ratio] for the required flight time
};
inline constexpr int kNumObjectives = 7;

struct ObjectiveDef {
  DesignObjective id;
  const char* name;  // formulation value and report name
  bool maximised;
  const char* unit;        // of the objective's value
  bool needs_flight_time;  // a required flight time must be given
  const char* meaning;
};

std::span<const ObjectiveDef> objective_table();
const ObjectiveDef& objective_def(DesignObjective o);
std::optional<DesignObjective> objective_by_name(std::string_view name);

const char* to_string(DesignObjective o);
// True for objectives that are maximised.
bool is_maximised(DesignObjective o);

// The objective in its units (flight time min, mass kg, cost USD, payload kg) at a state.
// Templated so the NLPs take derivatives through it. The screening score's value at one
// capacity is that capacity's flight time (its mean over the list is taken by the caller).
template <class T>
T objective_value(DesignObjective o, const DesignProperties<T>& p, const DesignState<T>& s) {
  switch (o) {
    case DesignObjective::kMaxFlightTime:
    case DesignObjective::kMaxScreeningScore:
      return s.flight_time_s / 60.0;
    case DesignObjective::kMinMass:
      return s.auw_kg;
    case DesignObjective::kMinCost:
      return s.cost_usd;
    case DesignObjective::kMaxPayload:
      return s.payload_kg;
    case DesignObjective::kMinEmptyMass:
      return s.auw_kg - s.payload_kg;
    // Infinite when the catalogue states no thrust: bnb::Problem refuses this objective then.
    case DesignObjective::kMaxThrustMargin:
      return p.max_thrust_per_rotor_n / s.thrust_per_rotor_n;
  }
  return T(0.0);
}

// What an NLP minimises: the objective, negated for max-objectives, divided by scale.
template <class T>
T minimised_objective(DesignObjective o, const DesignProperties<T>& p, const DesignState<T>& s, double scale) {
  const T v = objective_value(o, p, s);
  return (is_maximised(o) ? -v : v) / scale;
}

// Score to maximise: the objective for max-objectives, minus it for min-objectives.
inline double to_score(DesignObjective o, double objective) { return is_maximised(o) ? objective : -objective; }

}  // namespace heliodrone
