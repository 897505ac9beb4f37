#pragma once
// The coupled model (docs/model.md section 3): the flight-path model and the drone sizer feed each
// other until the water per device, the cycles per day, the fleet and the drone agree.
//
//   CoupledEvaluator ev(field, path_params, coupled_spec, sizer);
//   LoopResult loop = run_coupled_loop(ev);          // the thesis's iteration, automated
//   JointResult joint = run_joint_search(ev, &loop);  // design/joint.hpp
//
// One point of the coupled model is (k devices per drone, c cycles per day, w litres per device,
// n drones, S stations). evaluate() is the single definition both the loop and the joint search
// use:
//   1. flight path with k, w, n drones (sectors balanced by work time) and S stations, no
//      battery limit -> work airborne time per drone per day A of the busiest drone (day rule:
//      the period's mean, as the thesis, or the worst day) and water per device per day;
//   2. design flight time F = A / c + take-off margin (rounded to flight_time_step_min);
//   3. the drone: the sizer's best design for payload = one device + w that hovers >= F;
//   4. flight path again with charging on a battery of F minutes at 1 C (drones queueing for the
//      stations' chargers): the cycles it really needs, the time to clean the field (the longest
//      sector: airborne + idle + charging + queueing);
//   5. feasible when a drone exists, every relocation fits the battery, the run needs no more
//      than c cycles a day, its longest sector fits the period, the buffer (idle per set) is kept
//      and w holds what the tank must (tank_needed_l).
// evaluate_fleet() finds the drones: the fewest whose longest sector meets the period without
// a battery limit (size_fleet), then more while the point's charging run does not fit.
//
// The tank: at least what one fill must hold (one_fill_water_l: each heliostat cleaned in the
// fewest fills the device's largest tank allows), at most that largest tank
// ([coupled] max_water_per_device_l), and in between the thesis's rule (a day's water over the
// cycles, plus the margin). A heliostat needing more than the tank is cleaned in several fills.
//
// The required flight time comes from the work airborne time (step 1), not from the charging
// run: the flights to the charger are what the take-off margin is for, and the charging run
// (step 4) checks that the cycles really fit.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "../field/field.hpp"
#include "../fieldsim/path_model.hpp"
#include "../formulation/coupled_section.hpp"
#include "sizer.hpp"

namespace heliodrone {

// The first rule a point breaks.
// kLegs: the designed drone has no leg powers ([path] energy = "legs": its hover power below its
// rotors' profile power at the [path.legs] drive efficiency); no station or fleet size helps.
enum class PointFailure { kNone, kWater, kNoDrone, kPath, kCycles, kDrones, kBuffer, kLegs };
const char* to_string(PointFailure f);

struct PointEvaluation {
  int devices = 0, cycles = 0, drones = 0, stations = 1;
  double water_l = 0;
  bool feasible = false;
  PointFailure failure = PointFailure::kNone;
  std::string why;                // when infeasible: the rule broken, in words
  double airborne_per_day_s = 0;  // work (step 1), the busiest drone, by the day rule
  double water_per_device_day_l = 0;
  double min_water_l = 0;             // water per device per day / c + margin (unrounded)
  double tank_needed_l = 0;           // what the tank must hold: min_water_l within [one fill, largest tank]
  double design_flight_time_min = 0;  // F
  std::optional<DroneDesign> drone;
  PathResult work;                    // step 1 (no timeline)
  PathResult run;                     // step 4 (no timeline)
  int cycles_needed = 0;              // by the charging run
  int drones_needed = 0;              // n when the run meets the period (the fewest found by evaluate_fleet)
  double field_time_s = 0;            // run.total_s
  double fleet_cost_usd = 0;          // n x (drone + k x device) + (S - 1) x station
  double flight_time_min = 0;         // the drone's hover time
  std::vector<Point2> station_sites;  // where the S stations are
};

class CoupledEvaluator {
 public:
  // Keeps references to field and sizer (they must outlive it).
  CoupledEvaluator(const Field& field, PathParams path, CoupledSpec spec, DroneSizer& sizer);

  const Field& field() const { return field_; }
  const PathParams& base_path() const { return path_; }
  const CoupledSpec& spec() const { return spec_; }
  DroneSizer& sizer() { return sizer_; }

  // The stations for a count: the central one and count - 1 chosen (choose_stations), cached.
  const std::vector<Point2>& stations(int count);
  // The visiting order for (devices, water, stations): [path] order, or with "best" the one a
  // single drone finishes soonest without a battery limit (cached).
  VisitOrder order_for(int devices, double water_l, int stations);

  // [path] energy = "legs": the phases' multiples of hover power for a designed drone, from its
  // all-up and empty masses, rotors, propeller and hover power with the [path.legs] airframe and
  // air (physics/forward_flight.hpp via leg_power_factors); without a drone, or under "hover",
  // [path]'s own. Throws kInfeasible (naming the drone) when it has no leg powers (its hover
  // power below its rotors' profile power at the drive efficiency: leg_power_factors).
  struct LegFactors {
    double climb_loaded = 1, cruise_loaded = 1, climb_empty = 1, cruise_empty = 1;
  };
  LegFactors leg_factors(const DroneDesign* drone) const;
  // "" under "hover"; else what the legs are charged with (for the notes).
  std::string legs_note() const;

  // Flight-path runs, cached (no timeline). `flight_time_min` <= 0: no battery limit. Runs with
  // charging under energy = "legs" are the drone's (its leg factors); nullptr: [path]'s factors.
  const PathResult& path_run(int devices, double water_l, int drones, double flight_time_min, int stations,
                             const DroneDesign* drone = nullptr);
  const PathResult& path_run(int devices, double water_l, int drones, double flight_time_min) {
    return path_run(devices, water_l, drones, flight_time_min, path_.station_count);
  }
  // The fewest drones (up to max_drones) whose longest sector meets the period, cached.
  const FleetSizing& fleet(int devices, double water_l, double flight_time_min, int stations,
                           const DroneDesign* drone = nullptr);
  // The parameters of such a run (for re-running it with a timeline): a concrete order and the
  // stations' positions.
  PathParams path_params(int devices, double water_l, int drones, double flight_time_min, int stations,
                         const DroneDesign* drone = nullptr);
  PathParams path_params(const PointEvaluation& p) {
    return path_params(p.devices, p.water_l, p.drones, p.design_flight_time_min, p.stations,
                       p.drone ? &*p.drone : nullptr);
  }
  // With the stations of the loop's design when (devices, water, drones, flight time) is its
  // point (remember()), else [path] stations. Drivers should prefer path_params(point).
  PathParams path_params(int devices, double water_l, int drones, double flight_time_min,
                         const DroneDesign* drone = nullptr);
  void remember(const PointEvaluation& p);

  // Airborne time and water per device per day of the busiest drone, by the day rule.
  double airborne_per_day_s(const PathResult& r) const;
  double water_per_device_day_l(const PathResult& r) const;
  // F for a work airborne time per day and cycles.
  double design_flight_time_min(double airborne_per_day_s, int cycles) const;
  // The water one fill must hold (the tank's lower bound) and the largest tank (0: none).
  double one_fill_l() const { return one_fill_l_; }
  double max_tank_l() const { return spec_.max_water_per_device_l; }
  // What a tank must hold for a daily need and cycles: need / c + margin, within [one fill,
  // largest tank], unrounded; and rounded up to the water step (never past the largest tank).
  double tank_needed_l(double water_per_day_l, int cycles) const;
  double water_for_cycles_l(double water_per_day_l, int cycles) const;

  PointEvaluation evaluate(int devices, int cycles, double water_l, int drones, int stations,
                           DesignObjective objective);
  PointEvaluation evaluate(int devices, int cycles, double water_l, int drones, DesignObjective objective) {
    return evaluate(devices, cycles, water_l, drones, path_.station_count, objective);
  }
  // The point with the fewest drones that meets the period (see the header comment).
  // `drones_hint` > 0: start the search there (a lower bound) instead of at the fewest drones
  // without a battery limit (a fleet search of its own). `drones_guess` > 0: start there instead
  // (e.g. a neighbouring point's drones), searching down as well as up.
  PointEvaluation evaluate_fleet(int devices, int cycles, double water_l, int stations, DesignObjective objective,
                                 int drones_hint = 0, int drones_guess = 0);

  long path_runs() const { return path_runs_; }
  // Balancing runs per fleet for the runs that follow (the loop's default: [path]'s; the joint
  // search balances coarsely: a coarser balance can only lengthen the longest sector, so a point
  // that meets the period still does when balanced finely). Runs are cached per setting.
  void set_balance_iterations(int runs);
  int balance_iterations() const { return balance_; }

 private:
  const Field& field_;
  PathParams path_;
  CoupledSpec spec_;
  DroneSizer& sizer_;
  double one_fill_l_ = 0;
  int balance_ = 6;
  // The leg factors a charging run flew with (zeros without charging or under "hover").
  using LegKey = std::array<long long, 4>;
  LegKey leg_key(double flight_time_min, const DroneDesign* drone) const;
  std::map<std::tuple<int, long long, int, long long, int, int, LegKey>, PathResult> runs_;
  std::map<std::tuple<int, long long, long long, int, int, LegKey>, FleetSizing> fleets_;
  std::map<int, std::vector<Point2>> stations_;
  std::map<std::tuple<int, long long, int>, VisitOrder> orders_;
  std::map<std::tuple<int, long long, int, long long>, int> remembered_;
  // What the runs of one (devices, water, flight time, stations) share: the route and the
  // partition's starting weights (results do not depend on them, only the time they take).
  std::map<std::tuple<int, long long, long long, int, int>, SectorState> states_;
  std::map<int, SectorState> routes_;  // per station count: the route alone
  SectorState& state_for(int devices, double water_l, double flight_time_min, int stations);
  long path_runs_ = 0;
};

struct LoopIteration {
  int iteration = 0;
  double water_in_l = 0;
  int drones = 0;  // n this iteration flew
  int stations = 1;
  double airborne_per_day_s = 0;
  double water_per_device_day_l = 0;
  double longest_flight_min = 0;
  int cycles = 0;
  int cycles_by_flight = 0;  // ceil(airborne per day / usable flight per cycle)
  double design_flight_time_min = 0;
  std::string drone;  // "" when none
  double drone_flight_time_min = 0;
  double water_out_l = 0;
  int cycles_run = 0;  // cycles the charging run needed
  int drones_needed = 0;
  double field_time_s = 0;
  std::string change;  // what this iteration changed for the next ("" none)
};

struct LoopResult {
  int devices = 0;           // k (given, or by the buffer rule)
  DeviceSweep device_sweep;  // when k came from the buffer rule
  std::vector<LoopIteration> iterations;
  PointEvaluation design;              // the fixed point
  std::optional<DroneDesign> longest;  // the longest-flight drone at the fixed point's water
  std::vector<std::string> notes;      // e.g. the first pass's water raised to one fill
};

// The thesis's loop. Throws HeliodroneError: kInfeasible when the period cannot be met (no drone
// carries the payload, the cycles or drones needed exceed the limits with max_stations tried, no
// device count keeps the buffer), naming what; kSolverFailure when it does not converge within
// max_iterations.
LoopResult run_coupled_loop(CoupledEvaluator& ev);

}  // namespace heliodrone
