#include "formulation/coupled_section.hpp"

#include <fmt/format.h>

#include "core/options.hpp"

namespace heliodrone {

const char* to_string(CoupledSizing s) { return s == CoupledSizing::kSweep ? "sweep" : "design"; }
const char* to_string(DayRule r) { return r == DayRule::kWorstDay ? "worst-day" : "mean"; }
namespace {
constexpr EnumName<JointObjective> kJointObjectives[] = {
    {JointObjective::kMinFleetCost, "min-fleet-cost"},
    {JointObjective::kMinFieldTime, "min-field-time"},
    {JointObjective::kMaxFlightTime, "max-flight-time"},
};
}  // namespace

const char* to_string(JointObjective o) { return enum_to_string(kJointObjectives, o).data(); }

std::vector<std::string> joint_objective_names() {
  std::vector<std::string> names;
  for (const auto& e : kJointObjectives) names.emplace_back(e.name);
  return names;
}

bool joint_objective_from_string(std::string_view name, JointObjective& out) {
  return enum_from_string(kJointObjectives, name, out);
}

const char* unit_of(JointObjective o) {
  switch (o) {
    case JointObjective::kMinFleetCost:
      return "USD";
    case JointObjective::kMinFieldTime:
      return "s";
    case JointObjective::kMaxFlightTime:
      return "min";
  }
  return "";
}

CoupledSpec read_coupled_section(const TomlTable& root) {
  CoupledSpec s;
  const auto coupled = root.table_or_empty("coupled");
  const auto* t = &coupled;
  s.where = root.pos("coupled");
  s.sizing =
      t->choice_or("sizing", "design", {"design", "sweep"}) == "sweep" ? CoupledSizing::kSweep : CoupledSizing::kDesign;
  if (t->contains("devices")) {
    const toml::node* node = t->raw("devices");
    if (auto str = node->as_string()) {
      if (str->get() != "buffer-rule") {
        t->fail("devices", fmt::format("'{}' is not a device count; give 1..64 or \"buffer-rule\"", str->get()));
      }
      s.devices = 0;
    } else {
      s.devices = static_cast<int>(t->integer("devices", 1, 64));
    }
  }
  s.devices_max = static_cast<int>(t->integer_or("devices_max", s.devices_max, 1, 64));
  if (s.devices > s.devices_max) s.devices_max = s.devices;
  s.takeoff_margin_min = t->number_or("takeoff_margin_min", s.takeoff_margin_min, Range::closed(0, 600));
  s.water_margin_l = t->number_or("water_margin_l", s.water_margin_l, Range::closed(0, 100));
  s.water_step_l = t->number_or("water_step_l", s.water_step_l, Range::closed(0, 10));
  s.flight_time_step_min = t->number_or("flight_time_step_min", s.flight_time_step_min, Range::closed(0, 60));
  s.day_rule =
      t->choice_or("day_rule", "mean", {"mean", "worst-day"}) == "worst-day" ? DayRule::kWorstDay : DayRule::kMean;
  const std::string obj = t->choice_or("design_objective", "min-mass", {"min-mass", "min-cost", "max-flight-time"});
  s.design_objective = obj == "min-cost"          ? DesignObjective::kMinCost
                       : obj == "max-flight-time" ? DesignObjective::kMaxFlightTime
                                                  : DesignObjective::kMinMass;
  s.max_iterations = static_cast<int>(t->integer_or("max_iterations", s.max_iterations, 1, 1000));
  s.water_tolerance_l = t->number_or("water_tolerance_l", s.water_tolerance_l, Range::left_open(0, 10));
  s.max_cycles_per_day = static_cast<int>(t->integer_or("max_cycles_per_day", s.max_cycles_per_day, 1, 48));
  s.max_drones = static_cast<int>(t->integer_or("max_drones", s.max_drones, 1, 1000));
  s.joint = t->boolean_or("joint", s.joint);
  const std::string jo = t->choice_or("joint_objective", "min-fleet-cost", joint_objective_names());
  (void)joint_objective_from_string(jo, s.joint_objective);  // choice_or allowed only the names
  s.joint_water_span_l = t->number_or("joint_water_span_l", s.joint_water_span_l, Range::closed(0, 10));
  s.max_water_per_device_l = t->number_or("max_water_per_device_l", s.max_water_per_device_l, Range::closed(0, 100));
  s.max_stations = static_cast<int>(t->integer_or("max_stations", s.max_stations, 1, 1000));
  s.joint_cycles_span = static_cast<int>(t->integer_or("joint_cycles_span", s.joint_cycles_span, 0, 48));
  for (long long v : t->integers_or("joint_devices", {}, 1, 64)) s.joint_devices.push_back(static_cast<int>(v));
  for (long long v : t->integers_or("joint_stations", {}, 1, 1000)) {
    if (v > s.max_stations) {
      t->fail("joint_stations", fmt::format("{} is more than max_stations = {}", v, s.max_stations));
    }
    s.joint_stations.push_back(static_cast<int>(v));
  }
  if (t->contains("prices")) {
    t->fail("prices",
            "prices moved to the top-level [prices] section (one price model for the optimiser and the "
            "coupled job): rename [coupled.prices] to [prices]");
  }
  return s;
}

}  // namespace heliodrone
