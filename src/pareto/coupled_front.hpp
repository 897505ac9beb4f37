#pragma once
// The coupled front: fleet cost, field time, drones and devices of a plant traded off over the
// coupled model's points (S stations, k devices per drone, c cycles a day, w litres per device,
// n drones, and the cheapest drone for them). The joint search (design/joint.hpp) is run over its
// whole grid with an observer that keeps every point it evaluates; the non-dominated feasible
// ones are the front. The drone at each point is the branch-and-bound's min-cost drone: field
// time, drones and devices do not depend on which drone flies the point (the design flight time
// does not), so the cheapest one is the one every objective of this front wants.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "../design/coupled_loop.hpp"
#include "../design/joint.hpp"
#include "design_front.hpp"
#include "objectives.hpp"

namespace heliodrone::pareto {

struct CoupledFrontPoint {
  std::vector<double> values;  // native units, the objectives' order
  PointEvaluation point;       // devices per drone, cycles, water, drones, the drone
};

struct CoupledFront {
  FrontStatus status = FrontStatus::kFailed;
  std::string message;
  std::vector<ParetoObjective> objectives;
  std::vector<CoupledFrontPoint> points;  // sorted along objectives[0]
  std::vector<Segment> segments;          // two objectives: runs of one drone along the first
  std::vector<SwitchPoint> switches;
  Hypervolume hypervolume;
  int knee = -1;
  int combinations = 0;              // distinct drones on the front
  long evaluated = 0, feasible = 0;  // grid points the joint search evaluated
  long path_runs = 0, drone_solves = 0;
  double seconds = 0;
  std::vector<std::string> notes;
};

// The objective's value at a point (fleet cost USD, field time h, drones, devices in the fleet).
double coupled_value(ParetoObjective o, const PointEvaluation& p);

// Every point of the joint search's grid (stations, devices per drone, cycles, tank) with each
// fleet size n = 1..spec.max_drones, each with the cheapest drone that flies it: the joint search
// (design/joint.hpp) is run once per n as a min-field-time search with exactly n drones and min-cost
// drones, pruning nothing (JointObserver::evaluate_all), and keeps every point. Throws
// HeliodroneError (kInvalidInput) for design objectives or a reference of the wrong size.
CoupledFront coupled_front(const Field& field, const PathParams& path, const CoupledSpec& spec, DroneSizer& sizer,
                           const std::vector<ParetoObjective>& objectives,
                           const std::optional<std::vector<double>>& reference = std::nullopt,
                           const std::function<void(const JointProgress&)>& progress = {});

}  // namespace heliodrone::pareto
