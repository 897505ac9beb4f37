#pragma once
// [coupled]: the sizing/flight-path loop and the joint optimum (docs/model.md section 3).
// Read with the rest of the formulation (formulation.cpp), in every formulation that has it.

#include <string>
#include <string_view>
#include <vector>

#include "../core/error.hpp"
#include "../core/toml_reader.hpp"
#include "../model/prices.hpp"
#include "design_section.hpp"

namespace heliodrone {

// Where the drone of the loop comes from.
enum class CoupledSizing {
  kDesign,  // "design": the [design] catalogue optimiser (src/bnb), payload = one device + water
  kSweep,   // "sweep": the fixed-mass [drone] with the [sweep] propellers and capacities (thesis)
};
const char* to_string(CoupledSizing s);

// How the airborne time per day is taken from the flight-path run.
enum class DayRule {
  kMean,      // "mean": airborne over the period / working days (the thesis: field / 7 days)
  kWorstDay,  // "worst-day": the busiest day of the busiest drone
};
const char* to_string(DayRule r);

// What the joint optimum minimises or maximises.
enum class JointObjective {
  kMinFleetCost,   // "min-fleet-cost": drones x drone price + devices x device price [USD]
  kMinFieldTime,   // "min-field-time": time to clean the field (longest drone) [s]
  kMaxFlightTime,  // "max-flight-time": hover flight time of the drone [min]
};
const char* to_string(JointObjective o);
// The names, in the enum's order ("min-fleet-cost", ...), and the value of a name (false: none).
std::vector<std::string> joint_objective_names();
bool joint_objective_from_string(std::string_view name, JointObjective& out);
// The unit of joint_value (design/joint.hpp): USD, s, min.
const char* unit_of(JointObjective o);

// The fleet's prices are the formulation's [prices] (model/prices.hpp), one price model for the
// optimiser and the coupled job.
using PriceTable = PriceRules;

struct CoupledSpec {
  CoupledSizing sizing = CoupledSizing::kDesign;
  int devices = 0;                  // devices per drone; 0: largest that keeps the buffer
  int devices_max = 8;              // searched by the buffer rule and the joint optimum
  double takeoff_margin_min = 7;    // added to the flight time per cycle
  double water_margin_l = 0.15;     // added to the water per device per cycle
  double water_step_l = 0.05;       // water per device rounded up to this (0: exact)
  double flight_time_step_min = 1;  // design flight time rounded to the nearest step (0: exact)
  DayRule day_rule = DayRule::kMean;
  DesignObjective design_objective = DesignObjective::kMinMass;  // the loop's drone
  int max_iterations = 20;
  double water_tolerance_l = 1e-3;
  int max_cycles_per_day = 6;
  int max_drones = 4;  // drones available to meet the cleaning period
  bool joint = true;   // also search the joint optimum
  JointObjective joint_objective = JointObjective::kMinFleetCost;
  double joint_water_span_l = 0.2;    // joint: tanks up to this above the minimum, in water steps
  double max_water_per_device_l = 0;  // the device's largest tank (0: no limit); heliostats needing
                                      // more water are cleaned in several fills
  int max_stations = 1;               // stations the loop may add and the joint search tries
  int joint_cycles_span = 0;          // joint: cycles above the fewest that fit (0: all up to the max)
  std::vector<int> joint_devices;     // joint: device counts tried (empty: every one keeping the buffer)
  std::vector<int> joint_stations;    // joint: station counts tried (empty: 1..max_stations)
  PriceTable prices;                  // a copy of the formulation's [prices]
  SourcePos where;
};

// Reads [coupled] (absent: all defaults). Throws HeliodroneError naming file:line:col.
CoupledSpec read_coupled_section(const TomlTable& root);

}  // namespace heliodrone
