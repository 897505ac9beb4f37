#pragma once
// The flight-path model (docs/model.md section 2) as a discrete-event simulation: one or more
// drones, each serving k cleaning devices, event by event. Pure library code: no I/O; the
// timeline is a vector of events that src/report writes as CSV or draws as SVG.
//
// What the simulation does (docs/guide.md "Flight-path model" explains the choices):
//  - the field's visiting order is cut into sets of k consecutive mirrors; device j cleans the
//    j-th mirror of every set;
//  - the drone waits (docked, landed) until device j has finished, takes off, flies to it,
//    lands, picks it up, takes off, flies to its next mirror, lands and places it; every hop
//    between two landed points costs one take-off and one landing;
//  - after placing the last device of a set the drone stays docked on that heliostat
//    (central scenario; the thesis's idle = cleaning time - (k-1) x relocation time needs the
//    dock to cost no flight) or flies to the cart and docks on it (cart scenario);
//  - a device whose water does not cover its next mirror is carried via the station (central)
//    or the cart (parked by the working set) and refilled there;
//  - a heliostat that needs more water than a tank holds is cleaned in several fills: the device
//    cleans until its tank is empty, the drone takes it to water and back to the same heliostat,
//    and it carries on (a device arriving part-full uses its water first when that saves a trip);
//  - with several drones the visiting order is cut into contiguous sectors balanced by work time
//    (not by heliostat count), one per drone, each with its own devices; the drones share the
//    stations and queue for their chargers;
//  - stations (water and charging) are the central one (default: the tower) and any chosen
//    inside the field; every refill and charge goes to the nearest one;
//  - the work is spread over the cleaning period's days; each day starts at the station with
//    a battery charged overnight and ends when the drone is back there;
//  - with charging on, energy is drawn at the hover power on every airborne second (the thesis's
//    assumption, EnergyCharge::kHover), or leg by leg (kLegs): take-offs at the climb power to
//    the cruise height, flights at the forward-flight power at the path's speed, landings at
//    hover power (EnergyModel's factors, propulsion/flight_energy.hpp leg_power_factors); before
//    a relocation the drone checks it can do it and still reach the station (or cart), else it
//    goes to charge first, at `charge_rate_c` (1 C: a full charge takes 1 h).

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "../field/field.hpp"

namespace heliodrone {

enum class Scenario { kCentralStation, kCart };
const char* to_string(Scenario s);  // "central", "cart"
Scenario scenario_from_string(std::string_view text);

enum class VisitOrder { kBest, kRowByRow, kZigZag, kOptimised };

// When a working day ends. The thesis's day ends when the drone is home after placing the day's
// last device (its mirrors take 3.6 min, so their last cleans hardly matter); with heliostats of
// 100 m^2 a fill lasts hours, and counting the devices' last fills in the day is what the
// period must hold.
enum class DayEnd { kDroneHome, kDevicesDone };
const char* to_string(DayEnd e);  // "drone-home", "devices-done"
DayEnd day_end_from_string(std::string_view text);
const char* to_string(VisitOrder o);  // "best", "row-by-row", "zig-zag", "optimised"
VisitOrder visit_order_from_string(std::string_view text);

// The drone's battery, for runs with charging. Either hover power and usable battery energy,
// or a flight-time budget (then energy is counted in seconds of hover at the loaded power).
enum class EnergyCharge { kHover, kLegs };
const char* to_string(EnergyCharge e);  // "hover", "legs"

struct EnergyModel {
  double hover_power_loaded_w = 1.0;  // electrical power at hover carrying a device + water
  double hover_power_empty_w = 1.0;   // without a device (set equal to loaded to be conservative)
  double battery_energy_j = 2400.0;   // usable energy between charges
  double charge_rate_c = 1.0;         // 1 C: a full charge in one hour
  // How airborne time is charged. kLegs: each phase at its power, as a multiple of the hover
  // power with or without a device (1 under kHover): take-off (the climb to the cruise height
  // in takeoff_s) and flight (level at speed_m_s); landings are at hover power.
  EnergyCharge charge = EnergyCharge::kHover;
  double climb_factor_loaded = 1, climb_factor_empty = 1;
  double cruise_factor_loaded = 1, cruise_factor_empty = 1;

  // A budget of `minutes` of hover at the loaded power (what the sizing model's flight time is).
  static EnergyModel from_flight_time(double minutes, double charge_rate_c = 1.0);
  // Hover powers in W and a usable battery energy in Wh.
  static EnergyModel from_power(double loaded_w, double empty_w, double battery_wh, double charge_rate_c = 1.0);
  double flight_time_s() const { return battery_energy_j / hover_power_loaded_w; }
};

struct PathParams {
  Scenario scenario = Scenario::kCentralStation;
  int devices = 4;                         // cleaning devices per drone (k)
  int drones = 1;                          // drones sharing the field (each its own balanced sector)
  double water_per_device_l = 1.0;         // tank of one device
  double water_l_per_m2 = 0.03;            // ultrasonic cleaning
  double cleaning_time_s = 216;            // one mirror of reference_mirror_area_m2 (3 min 36 s)
  double reference_mirror_area_m2 = 2.23;  // cleaning time scales with area / this
  double speed_m_s = 3.0;                  // drone mean speed
  double takeoff_s = 10;
  double landing_s = 10;
  double pickup_s = 0;  // latching a device once landed
  double place_s = 0;
  double refill_s = 0;                // filling a device's tank at the station or cart
  double buffer_s = 60;               // minimum drone idle per set of mirrors
  std::optional<Point2> station;      // central station; default: the tower
  int station_count = 1;              // stations: the central one + station_count - 1 chosen by
                                      // choose_stations from station_sites
  std::vector<Point2> station_sites;  // candidate sites (empty: candidate_station_sites(field))
  std::vector<Point2> stations;       // resolved positions; when not empty they replace station
                                      // and station_count (stations[0] is the central one)
  int chargers_per_station = 1;       // drones sharing a station queue for its chargers
  double cart_offset_m = 3.0;         // cart parks this far from the working set's centre, tower side
  VisitOrder order = VisitOrder::kBest;
  int cleaning_period_days = 7;
  double working_hours_per_day = 24;  // for drones_needed
  DayEnd day_end = DayEnd::kDroneHome;
  bool return_devices_at_end = false;  // fly the devices home after the last mirror (the
                                       // thesis stops when the last mirror is clean)
  bool charging = false;               // draw energy and charge (else the battery is unlimited)
  EnergyModel energy;
  // energy = "legs": the [path.legs] airframe and air the factors above were derived with (the
  // coupled job derives them again for each drone it designs); empty under "hover".
  struct LegAirframe {
    double frontal_area_m2 = 0, drag_coefficient = 0;
    double cruise_height_m = 0;
    double air_density_kg_m3 = 1.225;
    double drive_efficiency = 0.8;
  };
  std::optional<LegAirframe> legs;
  // False in a coupled formulation ([design] or [coupled] beside [path]) whose energy = "legs"
  // leaves the drone to each design: no [path.legs] drone and no [path] hover_power_w /
  // battery_wh, so the factors above are 1 and the path job refuses to run it (the coupled job
  // derives its own).
  bool legs_drone_given = true;
  bool record_timeline = true;      // off for searches; results are the same
  bool find_drones_needed = true;   // simulate_best_path: fill drones_needed by size_fleet
  double balance_tolerance = 0.03;  // sectors: stop rebalancing when longest / shortest <= 1 + this
  int balance_iterations = 6;       // sectors: most simulations spent balancing one fleet

  // Throws HeliodroneError (kInvalidInput) naming the first bad parameter.
  void validate() const;
};

enum class EventKind {
  kTakeOff,
  kFlight,
  kLanding,
  kPickUp,
  kPlace,
  kCleanStart,
  kCleanEnd,
  kRefill,
  kIdle,
  kCharge,
  kDayStart,
  kDayEnd,
  kQueue,
};
const char* to_string(EventKind k);

// Why a flight leg was flown (drawn in distinct colours).
enum class LegKind { kNone, kTransport, kReposition, kDocking, kRefill, kCharging, kHome };
const char* to_string(LegKind k);

// One event. Durations are 0 for instants (pick up with pickup_s = 0, clean start/end).
struct PathEvent {
  double t_s = 0;  // start time, working time since the first day's start
  double duration_s = 0;
  int drone = 0;
  EventKind kind = EventKind::kIdle;
  LegKind leg = LegKind::kNone;  // flights, take-offs and landings
  int device = -1;               // device concerned (-1 none); for flights: carried device
  int heliostat = -1;            // index into Field::heliostats (-1: station, cart or none)
  Point2 from, to;               // flights; other events: from == to == where it happens
  double water_l = 0;            // place/refill: water in the device after the event
  double energy_j = 0;           // airborne events: energy drawn; charge: energy restored
  int set = -1;
  int day = -1;
  double water_delta_l = 0;  // refill: water put in; clean-start: water this fill uses
  int fill = -1;             // clean-start: which fill of its heliostat (0 = first)
  int station = -1;          // refill, charge, queue: index into PathResult::stations
};

struct SetRecord {
  int drone = 0;
  int set = 0;  // index within the drone's work
  int day = 0;
  int mirrors = 0;
  double start_s = 0;
  double idle_s = 0;    // drone docked waiting for a device during this set
  bool refill = false;  // a device went for water in this set
  bool charge = false;
};

struct DroneSummary {
  double airborne_s = 0;  // take-offs + flights + landings
  double idle_s = 0;      // docked waiting for devices
  double charging_s = 0;
  double queue_s = 0;     // waiting for a free charger at a shared station
  double handling_s = 0;  // pick-up, place, refill
  double total_s = 0;     // working time over the whole period (sum of days)
  double distance_m = 0;
  int legs = 0;  // flights
  int sets = 0;
  int charges = 0;
  int refills = 0;     // every refill (on the way to a mirror or mid-mirror)
  int fill_trips = 0;  // mid-mirror trips: a device taken to water and back to its heliostat
  int mirrors = 0;
  int home_station = 0;           // where its days start and end (nearest to its sector)
  double area_m2 = 0;             // mirror area of its sector
  double water_loaded_l = 0;      // initial tanks + every refill
  double water_left_l = 0;        // in its devices at the end
  double longest_task_s = 0;      // longest relocation + the way back to a charger, in flight seconds
  double farthest_station_m = 0;  // farthest heliostat of its sector from its nearest station
  std::vector<double> airborne_per_day_s;
  std::vector<double> total_per_day_s;
  std::vector<int> charges_per_day;
  std::vector<double> water_per_device_l;  // water each device used over the period
};

struct PathResult {
  VisitOrder order = VisitOrder::kRowByRow;  // the order that was simulated
  Scenario scenario = Scenario::kCentralStation;
  int devices = 0;
  std::vector<DroneSummary> drones;
  std::vector<SetRecord> sets;
  std::vector<PathEvent> timeline;  // sorted by time, then by drone
  Point2 station;                   // the central station (stations[0])
  std::vector<Point2> stations;     // every station (water and charging)
  std::vector<int> sector_of;       // heliostat index -> drone whose sector holds it
  int balance_runs = 1;             // simulations spent balancing the sectors

  // Field-level figures (docs/model.md outputs).
  double water_per_device_l = 0;  // most water any device used over the period
  double water_total_l = 0;
  double airborne_s = 0;      // sum over drones
  double idle_s = 0;          // sum over drones of docked waiting
  double idle_per_set_s = 0;  // median over sets of the docked wait (steady state)
  double mean_idle_per_set_s = 0;
  double charging_s = 0;
  double total_s = 0;  // time to clean the field: the longest drone's working time
  double distance_m = 0;
  int legs = 0;
  int sets_count = 0;
  int cycles = 0;  // battery cycles per day (most over days and drones)
  int cycles_total = 0;
  double airborne_per_day_s = 0;      // most airborne time of one drone in one day
  double required_flight_time_s = 0;  // airborne per day / cycles per day (no margin)
  // Drones needed: the smallest n whose longest sector fits the period (size_fleet, partition
  // rebuilt for each n). 0 when not searched (simulate_path, or find_drones_needed = false) or
  // when no fleet up to the search's limit fits.
  int drones_needed = 0;
  bool keeps_buffer = true;  // idle_per_set_s >= buffer_s
  // The run's own terms, so reports read without the parameters beside them.
  double tank_l = 0;    // water_per_device_l: one device's tank
  int period_days = 0;  // cleaning_period_days
  int chargers_per_station = 1;
  // Fleet figures.
  double available_s = 0;         // cleaning_period_days x working_hours_per_day
  bool fits_period = true;        // total_s (the longest drone) <= available_s
  double shortest_drone_s = 0;    // the least busy drone's working time
  double queue_s = 0;             // sum over drones of charger waiting
  double water_loaded_l = 0;      // every tank filled over the period (initial + refills)
  double water_left_l = 0;        // in the devices at the end
  int fills = 0;                  // cleaning segments (a heliostat needing f fills counts f)
  int fill_trips = 0;             // mid-mirror trips to water and back
  int multi_fill_heliostats = 0;  // heliostats needing more than one fill
  int max_fills = 1;              // most fills any heliostat needs
  double longest_task_s = 0;      // longest relocation + return to a charger (flight seconds)
  double farthest_station_m = 0;  // farthest heliostat from its nearest station
};

// The heliostat indices of `field` in the given order (kBest is not an order: it throws).
std::vector<int> visiting_order(const Field& field, VisitOrder order, const Point2& station);

// Fills a heliostat of `need_l` takes with a tank of `tank_l` (1 when it fits).
int fills_for(double need_l, double tank_l);
// The water one fill must hold: each heliostat cleaned in the fewest fills a tank of at most
// `max_tank_l` allows, the largest of need / fills (max_tank_l <= 0: no limit, so one fill per
// heliostat and this is the largest heliostat's need).
double one_fill_water_l(const Field& field, double water_l_per_m2, double max_tank_l);

// The stations of a run: `params.stations` when given, else the central station (params.station
// or the tower) and station_count - 1 more chosen from the candidate sites (params.station_sites,
// else candidate_station_sites(field)) to minimise the water-weighted distance from each
// heliostat to its nearest station (greedy p-median with one interchange pass; deterministic).
std::vector<Point2> choose_stations(const Field& field, const PathParams& params);

// Cuts `order` into n contiguous pieces whose summed weights are as equal as the pieces allow;
// returns the n + 1 cut positions (0 = first, order.size() = last).
std::vector<std::size_t> balanced_cuts(const std::vector<int>& order, const std::vector<double>& weight, int n);

// Simulates the field in one order with params.drones drones (sectors balanced by work time:
// the order is cut, simulated, and re-cut with each sector's simulated time until the longest
// and shortest are within balance_tolerance or balance_iterations runs are spent; the run with
// the shortest longest sector is kept). Throws HeliodroneError: kInvalidInput for bad
// parameters, kInfeasible when a relocation needs more energy than a full battery.
PathResult simulate_path(const Field& field, const PathParams& params, VisitOrder order);
// What a fleet run computes that the next run of the same field and parameters (drones aside)
// reuses: the visiting order, and the starting weights of the partition (from a one-drone
// run). Results do not depend on it: a run with a fresh state gives the same partition.
struct SectorState {
  VisitOrder order = VisitOrder::kBest;
  Point2 origin;  // the central station the route starts from
  std::vector<int> route;
  std::vector<double> probe;                     // per heliostat: its set's time in a one-drone run, seconds
  std::map<int, std::vector<std::size_t>> cuts;  // the partition each fleet size settled on
};
// The same, reusing and updating `state` (may be null).
PathResult simulate_path(const Field& field, const PathParams& params, VisitOrder order, SectorState* state);
// Simulates every order (row-by-row, zig-zag, optimised) when params.order is kBest and keeps
// the one with the least total time; else simulates params.order. With find_drones_needed,
// drones_needed comes from size_fleet in the chosen order.
PathResult simulate_best_path(const Field& field, const PathParams& params);

// The fleet the period needs: the smallest n (1..max_drones) whose longest sector fits
// cleaning_period_days x working_hours_per_day, each n simulated with its own balanced
// partition (a search: a lower bound from one run's total work, then up by doubling and down
// by bisection, so `n` fits and `n - 1` was simulated and does not). params.order must be an
// order (not kBest). `tried` lists every n simulated with its longest sector.
struct FleetSizing {
  int drones_needed = 0;  // 0: not even max_drones fit
  PathResult run;         // at drones_needed (at max_drones when none fits)
  std::vector<std::pair<int, double>> tried;
};
FleetSizing size_fleet(const Field& field, const PathParams& params, int max_drones, SectorState* state = nullptr);

struct DeviceSweepRow {
  int devices = 0;
  double idle_per_set_s = 0;
  double total_s = 0;
  double airborne_s = 0;
  bool keeps_buffer = false;
};
struct DeviceSweep {
  std::vector<DeviceSweepRow> rows;
  int best_devices = 0;  // largest count that keeps the buffer (0: none does)
};
DeviceSweep sweep_devices(const Field& field, const PathParams& params, int from, int to);

// The coupled loop's rule (docs/model.md section 3): cycles per day so that each flight fits the
// longest flight time available, and the flight time each cycle then needs (+ margin).
struct CyclePlan {
  int cycles_per_day = 1;
  double flight_time_per_cycle_s = 0;  // airborne per day / cycles
  double required_flight_time_s = 0;   // per cycle + margin
};
// More battery cycles a day than one a minute is no plan (kInfeasible): each takes a landing,
// a battery change or charge and a take-off.
inline constexpr int kMaxCyclesPerDay = 1440;
// Throws kInvalidInput for a non-finite or non-positive flight time or a non-finite time, and
// kInfeasible when the day needs more than kMaxCyclesPerDay cycles.
CyclePlan plan_cycles(double airborne_per_day_s, double max_flight_time_s, double margin_s);

// Checks a simulated run; returns one line per broken invariant (empty: all hold). Needs the
// timeline. Invariants: each mirror cleaned once, in the fills its water needs, with exactly its
// water; water never negative; water loaded = water used + water left; a device is in one place
// at a time and cleaning whenever the drone idles; the drone carries at most one device;
// airborne time equals the sum of its legs; energy between charges within the battery; no
// station charges more drones at once than it has chargers.
std::vector<std::string> check_path_invariants(const Field& field, const PathParams& params, const PathResult& result);

}  // namespace heliodrone
