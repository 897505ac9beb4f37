// The flight-path model's parameters, order choice, device sweep and cycle rule (see
// path_model.hpp for the rules; drone_sim.cpp simulates one drone, fleet.cpp the fleet).
#include <fmt/format.h>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "fieldsim/path_model.hpp"

namespace heliodrone {
namespace {

void require(bool ok, const char* field, const std::string& message) {
  if (!ok) throw_input_error(SourcePos{"", 0, 0, field}, message);
}

[[noreturn]] void infeasible(const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInfeasible, message, SourcePos{}});
}

}  // namespace

const char* to_string(EnergyCharge e) { return e == EnergyCharge::kLegs ? "legs" : "hover"; }

EnergyModel EnergyModel::from_flight_time(double minutes, double charge_rate_c) {
  EnergyModel m;
  m.hover_power_loaded_w = 1.0;
  m.hover_power_empty_w = 1.0;
  m.battery_energy_j = minutes * 60.0;
  m.charge_rate_c = charge_rate_c;
  return m;
}

EnergyModel EnergyModel::from_power(double loaded_w, double empty_w, double battery_wh, double charge_rate_c) {
  EnergyModel m;
  m.hover_power_loaded_w = loaded_w;
  m.hover_power_empty_w = empty_w;
  m.battery_energy_j = battery_wh * 3600.0;
  m.charge_rate_c = charge_rate_c;
  return m;
}

void PathParams::validate() const {
  // Finite and physically meaningful (the formulation reader's ranges, and a floor for speed):
  // within them no time, distance or count the simulation computes can overflow.
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  auto above = [](double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; };
  require(devices >= 1 && devices <= 64, "devices", fmt::format("{} must be in [1, 64]", devices));
  require(drones >= 1 && drones <= 1000, "drones", fmt::format("{} must be in [1, 1000]", drones));
  require(above(water_per_device_l, 0, 100), "water_per_device_l",
          fmt::format("{} must be in (0, 100]", water_per_device_l));
  require(in(water_l_per_m2, 0, 10), "water_l_per_m2", "must be in [0, 10]");
  require(above(cleaning_time_s, 0, 1e6), "cleaning_time_s", "must be in (0, 1e6]");
  require(above(reference_mirror_area_m2, 0, kMaxMirrorAreaM2), "reference_mirror_area_m2",
          fmt::format("must be in (0, {:g}]", kMaxMirrorAreaM2));
  require(in(speed_m_s, 0.01, 100), "speed_m_s", fmt::format("{} must be in [0.01, 100]", speed_m_s));
  require(in(takeoff_s, 0, 3600) && in(landing_s, 0, 3600), "takeoff_s",
          "take-off and landing times must be in [0, 3600]");
  require(in(pickup_s, 0, 3600) && in(place_s, 0, 3600) && in(refill_s, 0, 36000), "pickup_s",
          "handling times must be in [0, 3600] (refill_s [0, 36000])");
  require(in(buffer_s, 0, 36000), "buffer_s", "must be in [0, 36000]");
  require(in(cart_offset_m, 0, 1000), "cart_offset_m", "must be in [0, 1000]");
  if (station) {
    require(in(station->x_m, -kMaxCoordinateM, kMaxCoordinateM) && in(station->y_m, -kMaxCoordinateM, kMaxCoordinateM),
            "station_x_m", fmt::format("must be in [-{:g}, {:g}]", kMaxCoordinateM, kMaxCoordinateM));
  }
  require(cleaning_period_days >= 1 && cleaning_period_days <= 366, "cleaning_period_days", "must be in [1, 366]");
  require(above(working_hours_per_day, 0, 24), "working_hours_per_day", "must be in (0, 24]");
  require(above(energy.hover_power_loaded_w, 0, 1e6) && above(energy.hover_power_empty_w, 0, 1e6), "hover_power_w",
          "must be in (0, 1e6]");
  require(above(energy.battery_energy_j, 0, 3.6e9), "battery_energy_wh", "must be in (0, 1e6] Wh");
  require(above(energy.charge_rate_c, 0, 100), "charge_rate_c", "must be in (0, 100]");
  for (double f : {energy.climb_factor_loaded, energy.climb_factor_empty, energy.cruise_factor_loaded,
                   energy.cruise_factor_empty}) {
    require(above(f, 0, 100), "energy", "leg power factors must be in (0, 100]");
  }
  require(station_count >= 1 && station_count <= 1000, "stations",
          fmt::format("{} must be in [1, 1000]", station_count));
  require(chargers_per_station >= 1 && chargers_per_station <= 1000, "chargers_per_station",
          fmt::format("{} must be in [1, 1000]", chargers_per_station));
  require(in(balance_tolerance, 0, 10), "balance_tolerance", "must be in [0, 10]");
  require(balance_iterations >= 1 && balance_iterations <= 100, "balance_iterations", "must be in [1, 100]");
  for (const auto& s : station_sites) {
    require(in(s.x_m, -kMaxCoordinateM, kMaxCoordinateM) && in(s.y_m, -kMaxCoordinateM, kMaxCoordinateM),
            "station_sites", fmt::format("must be in [-{:g}, {:g}]", kMaxCoordinateM, kMaxCoordinateM));
  }
  for (const auto& s : stations) {
    require(in(s.x_m, -kMaxCoordinateM, kMaxCoordinateM) && in(s.y_m, -kMaxCoordinateM, kMaxCoordinateM), "stations",
            fmt::format("must be in [-{:g}, {:g}]", kMaxCoordinateM, kMaxCoordinateM));
  }
}

PathResult simulate_best_path(const Field& field, const PathParams& params) {
  PathParams p = params;
  if (p.stations.empty()) p.stations = choose_stations(field, params);
  VisitOrder best = params.order;
  PathResult r;
  if (params.order != VisitOrder::kBest) {
    r = simulate_path(field, p, params.order);
  } else {
    PathParams quiet = p;
    quiet.record_timeline = false;
    double best_total = 1e300, best_air = 1e300;
    for (auto order : {VisitOrder::kRowByRow, VisitOrder::kZigZag, VisitOrder::kOptimised}) {
      auto run = simulate_path(field, quiet, order);
      if (run.total_s < best_total - 1e-6 ||
          (std::abs(run.total_s - best_total) <= 1e-6 && run.airborne_s < best_air)) {
        best_total = run.total_s;
        best_air = run.airborne_s;
        best = order;
      }
    }
    r = simulate_path(field, p, best);
  }
  if (params.find_drones_needed) {
    if (r.fits_period && params.drones == 1) {
      r.drones_needed = 1;
    } else {
      PathParams search = p;
      search.order = best;
      const FleetSizing sizing = size_fleet(field, search, 1000);
      if (sizing.drones_needed == 0) {
        infeasible(fmt::format("no fleet of up to {} drones cleans the field in {} days of {:g} h (with {}: {:.0f} h)",
                               sizing.run.drones.size(), params.cleaning_period_days, params.working_hours_per_day,
                               sizing.run.drones.size(), sizing.run.total_s / 3600));
      }
      r.drones_needed = sizing.drones_needed;
    }
  }
  return r;
}

DeviceSweep sweep_devices(const Field& field, const PathParams& params, int from, int to) {
  require(from >= 1 && to >= from && to <= 64, "sweep_devices",
          fmt::format("{}..{} is not a range within 1..64", from, to));
  DeviceSweep sweep;
  PathParams p = params;
  p.record_timeline = false;
  p.find_drones_needed = false;
  if (p.stations.empty()) p.stations = choose_stations(field, params);
  for (int k = from; k <= to; ++k) {
    p.devices = k;
    auto r = simulate_best_path(field, p);
    DeviceSweepRow row{k, r.idle_per_set_s, r.total_s, r.airborne_s, r.keeps_buffer};
    if (row.keeps_buffer) sweep.best_devices = k;
    sweep.rows.push_back(row);
  }
  return sweep;
}

CyclePlan plan_cycles(double airborne_per_day_s, double max_flight_time_s, double margin_s) {
  require(std::isfinite(max_flight_time_s) && max_flight_time_s > 0, "max_flight_time_s", "must be greater than 0");
  require(std::isfinite(airborne_per_day_s) && airborne_per_day_s >= 0, "airborne_per_day_s",
          "must be a finite time >= 0");
  require(std::isfinite(margin_s), "margin_s", "must be finite");
  CyclePlan plan;
  // The count in doubles first: a 0.6 ms flight over a 1 h day is 6e6 cycles, and a tinier one
  // or a longer day is past any integer.
  const double cycles = std::max(1.0, std::ceil(airborne_per_day_s / max_flight_time_s - 1e-12));
  if (cycles > kMaxCyclesPerDay) {
    infeasible(
        fmt::format("{:.0f} s airborne a day on {:.3g} s flights needs {:.3g} battery cycles a day, more than {} "
                    "(one a minute: a cycle takes a landing, a battery change or charge and a take-off)",
                    airborne_per_day_s, max_flight_time_s, cycles, kMaxCyclesPerDay));
  }
  plan.cycles_per_day = static_cast<int>(cycles);
  plan.flight_time_per_cycle_s = airborne_per_day_s / plan.cycles_per_day;
  plan.required_flight_time_s = plan.flight_time_per_cycle_s + margin_s;
  return plan;
}

const char* to_string(Scenario s) { return s == Scenario::kCart ? "cart" : "central"; }

Scenario scenario_from_string(std::string_view text) {
  if (text == "central") return Scenario::kCentralStation;
  if (text == "cart") return Scenario::kCart;
  throw_input_error(SourcePos{"", 0, 0, "scenario"},
                    fmt::format("'{}' is not a scenario; expected central or cart", text));
}

const char* to_string(VisitOrder o) {
  switch (o) {
    case VisitOrder::kBest:
      return "best";
    case VisitOrder::kRowByRow:
      return "row-by-row";
    case VisitOrder::kZigZag:
      return "zig-zag";
    case VisitOrder::kOptimised:
      return "optimised";
  }
  return "best";
}

VisitOrder visit_order_from_string(std::string_view text) {
  for (auto o : {VisitOrder::kBest, VisitOrder::kRowByRow, VisitOrder::kZigZag, VisitOrder::kOptimised}) {
    if (text == to_string(o)) return o;
  }
  throw_input_error(SourcePos{"", 0, 0, "order"},
                    fmt::format("'{}' is not a visiting order; expected best, row-by-row, zig-zag or optimised", text));
}

const char* to_string(DayEnd e) { return e == DayEnd::kDevicesDone ? "devices-done" : "drone-home"; }

DayEnd day_end_from_string(std::string_view text) {
  if (text == "drone-home") return DayEnd::kDroneHome;
  if (text == "devices-done") return DayEnd::kDevicesDone;
  throw_input_error(SourcePos{"", 0, 0, "day_end"},
                    fmt::format("'{}' is not a day end; expected drone-home or devices-done", text));
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kTakeOff:
      return "take-off";
    case EventKind::kFlight:
      return "flight";
    case EventKind::kLanding:
      return "landing";
    case EventKind::kPickUp:
      return "pick-up";
    case EventKind::kPlace:
      return "place";
    case EventKind::kCleanStart:
      return "clean-start";
    case EventKind::kCleanEnd:
      return "clean-end";
    case EventKind::kRefill:
      return "refill";
    case EventKind::kIdle:
      return "idle";
    case EventKind::kCharge:
      return "charge";
    case EventKind::kDayStart:
      return "day-start";
    case EventKind::kDayEnd:
      return "day-end";
    case EventKind::kQueue:
      return "charger-queue";
  }
  return "?";
}

const char* to_string(LegKind k) {
  switch (k) {
    case LegKind::kNone:
      return "";
    case LegKind::kTransport:
      return "transport";
    case LegKind::kReposition:
      return "reposition";
    case LegKind::kDocking:
      return "docking";
    case LegKind::kRefill:
      return "refill";
    case LegKind::kCharging:
      return "charging";
    case LegKind::kHome:
      return "home";
  }
  return "?";
}

}  // namespace heliodrone
