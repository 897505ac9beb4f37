#include "design/coupled_loop.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/units.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone {
namespace {

long long key_of(double v) { return std::llround(v * 1e6); }

[[noreturn]] void infeasible(const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInfeasible, message, SourcePos{}});
}

std::string hm(double seconds) {
  const long long s = std::llround(seconds);
  if (s >= 3600) return fmt::format("{} h {:02} min", s / 3600, (s % 3600) / 60);
  return fmt::format("{} min {:02} s", s / 60, s % 60);
}

}  // namespace

const char* to_string(PointFailure f) {
  switch (f) {
    case PointFailure::kNone:
      return "none";
    case PointFailure::kWater:
      return "water";
    case PointFailure::kNoDrone:
      return "no-drone";
    case PointFailure::kPath:
      return "path";
    case PointFailure::kCycles:
      return "cycles";
    case PointFailure::kDrones:
      return "drones";
    case PointFailure::kBuffer:
      return "buffer";
    case PointFailure::kLegs:
      return "legs";
  }
  return "?";
}

CoupledEvaluator::CoupledEvaluator(const Field& field, PathParams path, CoupledSpec spec, DroneSizer& sizer)
    : field_(field), path_(std::move(path)), spec_(std::move(spec)), sizer_(sizer) {
  path_.record_timeline = false;
  path_.find_drones_needed = false;
  path_.validate();
  one_fill_l_ = one_fill_water_l(field_, path_.water_l_per_m2, spec_.max_water_per_device_l);
  balance_ = path_.balance_iterations;
}

void CoupledEvaluator::set_balance_iterations(int runs) { balance_ = std::max(1, runs); }

const std::vector<Point2>& CoupledEvaluator::stations(int count) {
  count = std::max(1, count);
  if (count == 1 && !path_.stations.empty()) {
    auto& s = stations_[1];
    if (s.empty()) s = {path_.stations.front()};
    return s;
  }
  auto it = stations_.find(count);
  if (it != stations_.end()) return it->second;
  PathParams p = path_;
  p.stations.clear();
  p.station_count = count;
  return stations_.emplace(count, choose_stations(field_, p)).first->second;
}

VisitOrder CoupledEvaluator::order_for(int devices, double water_l, int stations) {
  if (path_.order != VisitOrder::kBest) return path_.order;
  const auto key = std::make_tuple(devices, key_of(water_l), stations);
  if (auto it = orders_.find(key); it != orders_.end()) return it->second;
  PathParams p = path_;
  p.devices = devices;
  p.water_per_device_l = water_l;
  p.drones = 1;
  p.charging = false;
  p.stations = this->stations(stations);
  VisitOrder best = VisitOrder::kRowByRow;
  double best_total = 1e300, best_air = 1e300;
  for (auto order : {VisitOrder::kRowByRow, VisitOrder::kZigZag, VisitOrder::kOptimised}) {
    ++path_runs_;
    const auto r = simulate_path(field_, p, order);
    if (r.total_s < best_total - 1e-6 || (std::abs(r.total_s - best_total) <= 1e-6 && r.airborne_s < best_air)) {
      best_total = r.total_s;
      best_air = r.airborne_s;
      best = order;
    }
  }
  return orders_.emplace(key, best).first->second;
}

CoupledEvaluator::LegFactors CoupledEvaluator::leg_factors(const DroneDesign* drone) const {
  const EnergyModel& e = path_.energy;
  LegFactors f{e.climb_factor_loaded, e.cruise_factor_loaded, e.climb_factor_empty, e.cruise_factor_empty};
  if (e.charge != EnergyCharge::kLegs || !drone || !path_.legs) return f;
  const auto& air = *path_.legs;
  AirframeDrag drag;
  drag.frontal_area_m2 = air.frontal_area_m2;
  drag.drag_coefficient = air.drag_coefficient;
  const double climb_rate = air.cruise_height_m > 0 ? air.cruise_height_m / path_.takeoff_s : 0.0;
  const double loaded_kg = drone->auw_g / 1000.0, empty_kg = drone->mass_without_payload_g / 1000.0;
  // The design states its hover power at its all-up mass; without a device it is taken by
  // momentum theory's m^1.5 (the budget itself keeps the loaded power for empty legs, as
  // EnergyModel::from_flight_time does: conservative).
  const double empty_w = drone->hover_power_w * std::pow(empty_kg / loaded_kg, 1.5);
  auto one = [&](double mass_kg, double hover_w) {
    auto r = leg_power_factors(mass_kg, drone->rotors, units::inch_to_m(drone->diameter_in), air.air_density_kg_m3,
                               hover_w, air.drive_efficiency, drag, path_.speed_m_s, climb_rate);
    if (!r) {
      throw HeliodroneError(
          Error{ErrorCode::kInfeasible,
                fmt::format("{}: its legs at {:g} m/s: {}", drone->label, path_.speed_m_s, r.error().message),
                {}});
    }
    return *r;
  };
  const auto loaded = one(loaded_kg, drone->hover_power_w);
  const auto empty = one(empty_kg, empty_w);
  return {loaded.climb, loaded.cruise, empty.climb, empty.cruise};
}

std::string CoupledEvaluator::legs_note() const {
  if (path_.energy.charge != EnergyCharge::kLegs || !path_.legs) return "";
  const auto& a = *path_.legs;
  return fmt::format(
      "energy = \"legs\": each designed drone's take-offs, flights and landings are charged at its own "
      "climb and forward-flight power (its masses, rotors, propeller and hover power; [path.legs] "
      "airframe {:g} m^2 at C_D {:g}, {:g} m cruise height, air {:g} kg/m^3, drive efficiency {:g}); "
      "its hover power without a device by m^1.5; the battery is sized on airborne time (F = A / c "
      "+ margin) and the charging run checks it",
      a.frontal_area_m2, a.drag_coefficient, a.cruise_height_m, a.air_density_kg_m3, a.drive_efficiency);
}

CoupledEvaluator::LegKey CoupledEvaluator::leg_key(double flight_time_min, const DroneDesign* drone) const {
  if (!(flight_time_min > 0) || path_.energy.charge != EnergyCharge::kLegs) return {0, 0, 0, 0};
  const LegFactors f = leg_factors(drone);
  auto k = [](double v) { return std::llround(v * 1e12); };
  return {k(f.climb_loaded), k(f.cruise_loaded), k(f.climb_empty), k(f.cruise_empty)};
}

PathParams CoupledEvaluator::path_params(int devices, double water_l, int drones, double flight_time_min, int stations,
                                         const DroneDesign* drone) {
  PathParams p = path_;
  p.devices = devices;
  p.water_per_device_l = water_l;
  p.drones = drones;
  p.charging = flight_time_min > 0;
  if (p.charging) {
    p.energy = EnergyModel::from_flight_time(flight_time_min, path_.energy.charge_rate_c);
    // [path] energy = "legs": the phases at the drone's own multiples of hover power.
    p.energy.charge = path_.energy.charge;
    const LegFactors f = leg_factors(drone);
    p.energy.climb_factor_loaded = f.climb_loaded;
    p.energy.climb_factor_empty = f.climb_empty;
    p.energy.cruise_factor_loaded = f.cruise_loaded;
    p.energy.cruise_factor_empty = f.cruise_empty;
  }
  p.stations = this->stations(stations);
  p.station_count = static_cast<int>(p.stations.size());
  p.order = order_for(devices, water_l, stations);
  p.record_timeline = false;
  p.find_drones_needed = false;
  p.balance_iterations = balance_;
  return p;
}

PathParams CoupledEvaluator::path_params(int devices, double water_l, int drones, double flight_time_min,
                                         const DroneDesign* drone) {
  const auto key = std::make_tuple(devices, key_of(water_l), drones, key_of(std::max(0.0, flight_time_min)));
  const auto it = remembered_.find(key);
  return path_params(devices, water_l, drones, flight_time_min,
                     it != remembered_.end() ? it->second : path_.station_count, drone);
}

void CoupledEvaluator::remember(const PointEvaluation& p) {
  remembered_[std::make_tuple(p.devices, key_of(p.water_l), p.drones,
                              key_of(std::max(0.0, p.design_flight_time_min)))] = p.stations;
}

SectorState& CoupledEvaluator::state_for(int devices, double water_l, double flight_time_min, int stations) {
  SectorState& st =
      states_[std::make_tuple(devices, key_of(water_l), key_of(std::max(0.0, flight_time_min)), stations, balance_)];
  if (st.route.empty()) {
    const auto it = routes_.find(stations);
    if (it != routes_.end() && it->second.order == order_for(devices, water_l, stations)) {
      st.order = it->second.order;
      st.origin = it->second.origin;
      st.route = it->second.route;
    }
  }
  return st;
}

const PathResult& CoupledEvaluator::path_run(int devices, double water_l, int drones, double flight_time_min,
                                             int stations, const DroneDesign* drone) {
  auto key = std::make_tuple(devices, key_of(water_l), drones, key_of(std::max(0.0, flight_time_min)), stations,
                             balance_, leg_key(flight_time_min, drone));
  if (auto it = runs_.find(key); it != runs_.end()) return it->second;
  ++path_runs_;
  const PathParams p = path_params(devices, water_l, drones, flight_time_min, stations, drone);
  SectorState& st = state_for(devices, water_l, flight_time_min, stations);
  auto r = simulate_path(field_, p, p.order, &st);
  if (!routes_.count(stations) && !st.route.empty())
    routes_[stations] = SectorState{st.order, st.origin, st.route, {}, {}};
  return runs_.emplace(key, std::move(r)).first->second;
}

const FleetSizing& CoupledEvaluator::fleet(int devices, double water_l, double flight_time_min, int stations,
                                           const DroneDesign* drone) {
  const LegKey legs = leg_key(flight_time_min, drone);
  auto key =
      std::make_tuple(devices, key_of(water_l), key_of(std::max(0.0, flight_time_min)), stations, balance_, legs);
  if (auto it = fleets_.find(key); it != fleets_.end()) return it->second;
  const PathParams p = path_params(devices, water_l, 1, flight_time_min, stations, drone);
  SectorState& st = state_for(devices, water_l, flight_time_min, stations);
  FleetSizing f = size_fleet(field_, p, spec_.max_drones, &st);
  if (!routes_.count(stations) && !st.route.empty())
    routes_[stations] = SectorState{st.order, st.origin, st.route, {}, {}};
  path_runs_ += static_cast<long>(f.tried.size());
  // Every run of the search is the same as path_run's for its n: keep the one it settled on.
  if (f.drones_needed > 0) {
    runs_.emplace(std::make_tuple(devices, key_of(water_l), f.drones_needed, key_of(std::max(0.0, flight_time_min)),
                                  stations, balance_, legs),
                  f.run);
  }
  return fleets_.emplace(key, std::move(f)).first->second;
}

double CoupledEvaluator::airborne_per_day_s(const PathResult& r) const {
  if (spec_.day_rule == DayRule::kWorstDay) return r.airborne_per_day_s;
  double most = 0;
  for (const auto& d : r.drones) {
    const double days = std::max<std::size_t>(1, d.airborne_per_day_s.size());
    most = std::max(most, d.airborne_s / days);
  }
  return most;
}

double CoupledEvaluator::water_per_device_day_l(const PathResult& r) const {
  double most = 0;
  for (const auto& d : r.drones) {
    const double days = std::max<std::size_t>(1, d.airborne_per_day_s.size());
    for (double w : d.water_per_device_l) most = std::max(most, w / days);
  }
  return most;
}

double CoupledEvaluator::design_flight_time_min(double airborne_per_day_s, int cycles) const {
  return round_to(airborne_per_day_s / 60.0 / cycles + spec_.takeoff_margin_min, spec_.flight_time_step_min);
}

double CoupledEvaluator::tank_needed_l(double water_per_day_l, int cycles) const {
  double w = std::max(water_per_day_l / cycles + spec_.water_margin_l, one_fill_l_);
  if (max_tank_l() > 0) w = std::min(w, max_tank_l());
  return w;
}

double CoupledEvaluator::water_for_cycles_l(double water_per_day_l, int cycles) const {
  double w = round_up_to(tank_needed_l(water_per_day_l, cycles), spec_.water_step_l);
  if (max_tank_l() > 0) w = std::min(w, max_tank_l());
  return w;
}

PointEvaluation CoupledEvaluator::evaluate(int devices, int cycles, double water_l, int drones, int stations,
                                           DesignObjective objective) {
  PointEvaluation pe;
  pe.devices = devices;
  pe.cycles = cycles;
  pe.water_l = water_l;
  pe.drones = drones;
  pe.stations = stations;
  pe.station_sites = this->stations(stations);
  auto fail = [&](PointFailure f, std::string why) {
    pe.failure = f;
    pe.why = std::move(why);
    return pe;
  };
  try {
    pe.work = path_run(devices, water_l, drones, 0, stations);
  } catch (const HeliodroneError& e) {
    if (e.error().code != ErrorCode::kInfeasible) throw;
    return fail(PointFailure::kPath, e.error().message);
  }
  pe.airborne_per_day_s = airborne_per_day_s(pe.work);
  pe.water_per_device_day_l = water_per_device_day_l(pe.work);
  pe.min_water_l = pe.water_per_device_day_l / cycles + spec_.water_margin_l;
  pe.tank_needed_l = tank_needed_l(pe.water_per_device_day_l, cycles);
  pe.design_flight_time_min = design_flight_time_min(pe.airborne_per_day_s, cycles);
  if (water_l < pe.tank_needed_l - 1e-9) {
    std::string why;
    if (pe.tank_needed_l <= one_fill_l_ + 1e-12 && one_fill_l_ > pe.min_water_l) {
      why = fmt::format("{:.3f} L per device is less than one fill must hold ({:.3f} L)", water_l, one_fill_l_);
    } else if (max_tank_l() > 0 && pe.tank_needed_l >= max_tank_l() - 1e-12) {
      why = fmt::format(
          "{:.3f} L per device is less than a cycle needs ({:.3f} L per day / {} cycles + {:.2f} L "
          "margin = {:.3f} L), and the largest tank ({:.3f} L) is what it gets",
          water_l, pe.water_per_device_day_l, cycles, spec_.water_margin_l, pe.min_water_l, max_tank_l());
    } else {
      why = fmt::format(
          "{:.3f} L per device is less than one cycle needs ({:.3f} L per day / {} cycles + {:.2f} L margin)", water_l,
          pe.water_per_device_day_l, cycles, spec_.water_margin_l);
    }
    return fail(PointFailure::kWater, why);
  }
  pe.drone = sizer_.design_for(water_l, pe.design_flight_time_min, objective);
  if (!pe.drone) {
    return fail(PointFailure::kNoDrone, fmt::format("no drone hovers {:.1f} min with one device and {:.3f} L of water",
                                                    pe.design_flight_time_min, water_l));
  }
  pe.flight_time_min = pe.drone->flight_time_min;
  try {
    (void)leg_factors(&*pe.drone);
  } catch (const HeliodroneError& e) {
    if (e.error().code != ErrorCode::kInfeasible) throw;
    return fail(PointFailure::kLegs, e.error().message);
  }
  try {
    pe.run = path_run(devices, water_l, drones, pe.design_flight_time_min, stations, &*pe.drone);
  } catch (const HeliodroneError& e) {
    if (e.error().code != ErrorCode::kInfeasible) throw;
    return fail(PointFailure::kPath, e.error().message);
  }
  pe.cycles_needed = pe.run.cycles;
  pe.drones_needed = pe.run.fits_period ? drones : 0;
  pe.field_time_s = pe.run.total_s;
  pe.fleet_cost_usd =
      drones * (pe.drone->price_usd + devices * spec_.prices.device_usd) + (stations - 1) * spec_.prices.station_usd;
  // The period first: a fleet too small has "days" longer than a day, whose cycle counts mean
  // nothing until there are enough drones.
  if (!pe.run.fits_period) {
    return fail(PointFailure::kDrones,
                fmt::format("{} drone(s): the longest sector takes {} of the {} days of {:g} h ({})", drones,
                            hm(pe.run.total_s), path_.cleaning_period_days, path_.working_hours_per_day,
                            hm(pe.run.available_s)));
  }
  // The plan's c sized the battery (F = A / c + margin); the charging run may charge more often
  // (before relocations it could not finish and fly back from, or on the way to a far charger).
  // That drone still works: the limit is on the cycles a day a battery is put through.
  if (pe.cycles_needed > spec_.max_cycles_per_day) {
    return fail(PointFailure::kCycles,
                fmt::format("the charging run needs {} cycles a day on a {:.0f} min battery (planned {}), more than "
                            "max_cycles_per_day = {}",
                            pe.cycles_needed, pe.design_flight_time_min, cycles, spec_.max_cycles_per_day));
  }
  if (!pe.run.keeps_buffer) {
    return fail(PointFailure::kBuffer, fmt::format("{} devices leave {:.0f} s idle per set, below the {:.0f} s buffer",
                                                   devices, pe.run.idle_per_set_s, path_.buffer_s));
  }
  pe.feasible = true;
  return pe;
}

PointEvaluation CoupledEvaluator::evaluate_fleet(int devices, int cycles, double water_l, int stations,
                                                 DesignObjective objective, int drones_hint, int drones_guess) {
  int n = drones_guess > 0 ? drones_guess : drones_hint;
  if (n <= 0) {
    const FleetSizing* work = nullptr;
    try {
      work = &fleet(devices, water_l, 0, stations);
    } catch (const HeliodroneError& e) {
      if (e.error().code != ErrorCode::kInfeasible) throw;
      PointEvaluation pe;
      pe.devices = devices, pe.cycles = cycles, pe.water_l = water_l, pe.stations = stations;
      pe.failure = PointFailure::kPath;
      pe.why = e.error().message;
      return pe;
    }
    if (work->drones_needed == 0) {
      PointEvaluation pe;
      pe.devices = devices, pe.cycles = cycles, pe.water_l = water_l, pe.stations = stations;
      pe.drones = spec_.max_drones;
      pe.failure = PointFailure::kDrones;
      pe.why = fmt::format("even without a battery limit {} drone(s) leave a sector of {} ({} days of {:g} h: {})",
                           spec_.max_drones, hm(work->run.total_s), path_.cleaning_period_days,
                           path_.working_hours_per_day, hm(work->run.available_s));
      return pe;
    }
    n = work->drones_needed;
  }
  n = std::min(std::max(n, 1), spec_.max_drones);
  // The fewest drones whose point meets the period: up from the start while it does not (by the
  // longest sector's share of the period), then down while one fewer still does.
  std::map<int, PointEvaluation> tried;
  auto at = [&](int m) -> const PointEvaluation& {
    auto it = tried.find(m);
    if (it == tried.end()) it = tried.emplace(m, evaluate(devices, cycles, water_l, m, stations, objective)).first;
    return it->second;
  };
  // Too few drones show as a period not met, too many cycles a day, a flight time no drone
  // reaches or more water a day than the tank holds: more drones fix each of these.
  auto short_of_drones = [](const PointEvaluation& pe) {
    return pe.failure == PointFailure::kDrones || pe.failure == PointFailure::kCycles ||
           pe.failure == PointFailure::kNoDrone || pe.failure == PointFailure::kWater;
  };
  int lo = 0;  // largest n known short of drones
  for (int step = 0; step < 12; ++step) {
    const PointEvaluation& pe = at(n);
    if (!short_of_drones(pe)) break;
    lo = std::max(lo, n);
    if (n >= spec_.max_drones) return pe;
    const double over = pe.run.available_s > 0 ? pe.run.total_s / pe.run.available_s : 2.0;
    n = std::min(spec_.max_drones, std::max(n + 1, static_cast<int>(std::ceil(n * std::max(over, 1.0) * 1.02))));
  }
  if (!at(n).feasible) return at(n);
  // n holds; down to the fewest that hold (n - 1 simulated and not holding).
  int hi = n;
  // One fewer first: the start is a guess from a neighbouring point or a bound, usually close.
  bool first = true;
  while (hi - lo > 1) {
    const int mid = first || hi - 1 == lo + 1 ? hi - 1 : std::max(lo + 1, hi - std::max(1, (hi - lo) / 4));
    first = false;
    if (at(mid).feasible) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  PointEvaluation pe = at(hi);
  if (pe.failure == PointFailure::kNone || pe.feasible) pe.drones_needed = hi;
  return pe;
}

namespace {

// The loop's fixed point with `drones` fixed: the water and cycles iterated from `water_l` until
// they agree (a few passes), and the point evaluated there; nullopt when it does not settle or
// does not hold.
std::optional<PointEvaluation> settle_drones(CoupledEvaluator& ev, int devices, int drones, double water_l,
                                             int stations) {
  const CoupledSpec& spec = ev.spec();
  double w = water_l;
  for (int pass = 0; pass < 4; ++pass) {
    const PathResult* work = nullptr;
    try {
      work = &ev.path_run(devices, w, drones, 0, stations);
    } catch (const HeliodroneError& e) {
      if (e.error().code != ErrorCode::kInfeasible) throw;
      return std::nullopt;
    }
    if (!work->fits_period) return std::nullopt;
    const auto longest = ev.sizer().longest_flight(w);
    if (!longest) return std::nullopt;
    const double step = spec.flight_time_step_min;
    const double longest_min =
        step > 0 ? std::floor(longest->flight_time_min / step + 1e-9) * step : longest->flight_time_min;
    const double usable_s = (longest_min - spec.takeoff_margin_min) * 60;
    if (!(usable_s > 0)) return std::nullopt;
    const double airborne = ev.airborne_per_day_s(*work);
    const int c = static_cast<int>(std::ceil(airborne / usable_s - 1e-9));
    if (c < 1 || c > spec.max_cycles_per_day) return std::nullopt;
    const double w_next = ev.water_for_cycles_l(ev.water_per_device_day_l(*work), c);
    if (std::abs(w_next - w) <= spec.water_tolerance_l) {
      PointEvaluation pe = ev.evaluate(devices, c, w, drones, stations, spec.design_objective);
      if (!pe.feasible) return std::nullopt;
      return pe;
    }
    w = w_next;
  }
  return std::nullopt;
}

}  // namespace

LoopResult run_coupled_loop(CoupledEvaluator& ev) {
  const CoupledSpec& spec = ev.spec();
  const PathParams& base = ev.base_path();
  LoopResult out;
  if (const auto legs = ev.legs_note(); !legs.empty()) out.notes.push_back(legs);
  // The first pass's tank: [path] water_per_device_l, within [one fill, largest tank].
  double w = base.water_per_device_l;
  if (w < ev.one_fill_l() - 1e-12) {
    out.notes.push_back(fmt::format("the first pass's {:.3f} L is less than one fill must hold: raised to {:.3f} L", w,
                                    ev.one_fill_l()));
    w = round_up_to(ev.one_fill_l(), spec.water_step_l);
  }
  if (ev.max_tank_l() > 0 && w > ev.max_tank_l()) {
    out.notes.push_back(fmt::format("the first pass's {:.3f} L is more than the largest tank: lowered to {:.3f} L", w,
                                    ev.max_tank_l()));
    w = ev.max_tank_l();
  }
  int n = base.drones;
  int stations = std::min(std::max(1, base.station_count), std::max(spec.max_stations, base.station_count));
  const int max_stations = std::max(spec.max_stations, base.station_count);
  if (spec.devices > 0) {
    out.devices = spec.devices;
  } else {
    out.device_sweep = sweep_devices(ev.field(), ev.path_params(1, w, 1, 0, stations), 1, spec.devices_max);
    out.devices = out.device_sweep.best_devices;
    if (out.devices == 0) {
      infeasible(fmt::format(
          "no device count from 1 to {} keeps the {:.0f} s buffer per set (1 device leaves {:.0f} s)", spec.devices_max,
          base.buffer_s, out.device_sweep.rows.empty() ? 0.0 : out.device_sweep.rows.front().idle_per_set_s));
    }
  }
  const int k = out.devices;
  int prev_c = -1;
  std::vector<std::string> trace;
  // One more station, when there is one to add: shorter water trips and relocations, and more
  // chargers to share.
  auto add_station = [&](const std::string& why, LoopIteration& rec) {
    if (stations >= max_stations) return false;
    ++stations;
    rec.change = fmt::format("{} station(s): {}", stations, why);
    return true;
  };
  for (int it = 1; it <= spec.max_iterations; ++it) {
    LoopIteration rec;
    rec.iteration = it;
    rec.water_in_l = w;
    rec.stations = stations;
    // The fewest drones that meet the period without a battery limit (charging only adds time).
    const FleetSizing* work_fleet = nullptr;
    try {
      work_fleet = &ev.fleet(k, w, 0, stations);
    } catch (const HeliodroneError& e) {
      if (e.error().code != ErrorCode::kInfeasible) throw;
      infeasible(fmt::format("flight path with {} devices and {:.3f} L per device: {}", k, w, e.error().message));
    }
    if (work_fleet->drones_needed == 0) {
      const std::string why = fmt::format(
          "even without a battery limit, {} drone(s) leave a sector of {} for the "
          "{} days of {:g} h",
          spec.max_drones, hm(work_fleet->run.total_s), base.cleaning_period_days, base.working_hours_per_day);
      if (add_station(why, rec)) {
        out.iterations.push_back(rec);
        trace.push_back(fmt::format("{} station(s)", stations));
        continue;
      }
      infeasible(fmt::format("the cleaning period cannot be met: {} (max_drones = {}, max_stations = {})", why,
                             spec.max_drones, max_stations));
    }
    n = std::max(n, work_fleet->drones_needed);
    rec.drones = n;
    const PathResult& work = ev.path_run(k, w, n, 0, stations);
    rec.airborne_per_day_s = ev.airborne_per_day_s(work);
    rec.water_per_device_day_l = ev.water_per_device_day_l(work);
    auto longest = ev.sizer().longest_flight(w);
    if (!longest) {
      infeasible(fmt::format("no drone of the {} can carry one device and {:.3f} L of water within the constraints",
                             ev.sizer().describe(), w));
    }
    rec.longest_flight_min = longest->flight_time_min;
    // The design flight time is rounded to flight_time_step_min: plan against the longest flight
    // rounded down to that step, so that A / c + margin, rounded, is one a drone reaches.
    const double step = spec.flight_time_step_min;
    const double longest_min =
        step > 0 ? std::floor(longest->flight_time_min / step + 1e-9) * step : longest->flight_time_min;
    const double usable_min = longest_min - spec.takeoff_margin_min;
    if (!(usable_min > 0)) {
      infeasible(fmt::format("the longest flight ({:.1f} min) does not exceed the {:.1f} min take-off margin",
                             longest->flight_time_min, spec.takeoff_margin_min));
    }
    const auto plan = plan_cycles(rec.airborne_per_day_s, usable_min * 60, spec.takeoff_margin_min * 60);
    rec.cycles_by_flight = plan.cycles_per_day;
    const int c = plan.cycles_per_day;
    rec.cycles = c;
    if (c > spec.max_cycles_per_day && n < spec.max_drones) {
      // Each drone flies too long a day for its battery: more drones, so each flies less.
      const int more =
          std::min(spec.max_drones,
                   std::max(n + 1, static_cast<int>(std::ceil(n * static_cast<double>(c) / spec.max_cycles_per_day))));
      rec.change = fmt::format(
          "{} drones: {} a day per drone in flights of at most {:.1f} min is {} cycles, more than "
          "max_cycles_per_day = {}",
          more, hm(rec.airborne_per_day_s), usable_min, plan.cycles_per_day, spec.max_cycles_per_day);
      n = more;
      out.iterations.push_back(rec);
      trace.push_back(fmt::format("{:.3f} L/{} cycles/{} drone(s)/{} station(s)", w, c, n, stations));
      continue;
    }
    if (c > spec.max_cycles_per_day) {
      // The arithmetic the message shows adds up: cycles = ceil(daily flight / usable flight).
      std::string msg = fmt::format(
          "the period cannot be met: {} drone(s), each flying {} a day in flights of at most "
          "{:.1f} min ({:.1f} min less the {:.0f} min take-off margin), need {} cycles a day",
          n, hm(rec.airborne_per_day_s), usable_min, longest_min, spec.takeoff_margin_min, plan.cycles_per_day);
      infeasible(msg + fmt::format("; max_cycles_per_day = {}", spec.max_cycles_per_day));
    }
    const double w_next = ev.water_for_cycles_l(rec.water_per_device_day_l, c);
    rec.water_out_l = w_next;
    PointEvaluation pe = ev.evaluate(k, c, w, n, stations, spec.design_objective);
    rec.design_flight_time_min = pe.design_flight_time_min;
    if (pe.drone) {
      rec.drone = pe.drone->label;
      rec.drone_flight_time_min = pe.drone->flight_time_min;
    }
    rec.cycles_run = pe.cycles_needed;
    rec.drones_needed = pe.drones_needed;
    rec.field_time_s = pe.field_time_s;
    const std::string state = fmt::format("{:.3f} L/{} cycles/{} drone(s)/{} station(s)", w, c, n, stations);
    const bool revisited = std::find(trace.begin(), trace.end(), state) != trace.end();
    trace.push_back(state);
    bool changed = false;
    // When the charging run fails (cycles or period), is it the stations? Drones waiting for a
    // charger, or flights to the charger longer than the take-off margin covers, are what a
    // station inside the field fixes; more cycles or drones would not.
    if (pe.failure == PointFailure::kCycles || pe.failure == PointFailure::kDrones) {
      double fleet_work = 0;
      for (const auto& d : pe.run.drones) fleet_work += d.total_s;
      const double charging_air_per_cycle = (ev.airborne_per_day_s(pe.run) - rec.airborne_per_day_s) / c;
      std::string why;
      if (pe.run.queue_s > 0.1 * fleet_work) {
        why = fmt::format("the drones wait {} for a charger ({:.0f} % of their time; {} charger(s) a station)",
                          hm(pe.run.queue_s), 100 * pe.run.queue_s / fleet_work, base.chargers_per_station);
      } else if (charging_air_per_cycle > spec.takeoff_margin_min * 60) {
        why =
            fmt::format("the flights to the charger take {:.1f} min a cycle, more than the {:.0f} min take-off margin",
                        charging_air_per_cycle / 60, spec.takeoff_margin_min);
      }
      if (!why.empty() && add_station(why, rec)) {
        changed = true;
        pe.failure = PointFailure::kWater;  // handled: skip the switch below
      }
    }
    switch (pe.failure) {
      case PointFailure::kNone:
      case PointFailure::kWater:
        break;  // the next water fixes it
      case PointFailure::kNoDrone:
      case PointFailure::kBuffer:
      case PointFailure::kLegs:
        infeasible(pe.why);
      case PointFailure::kPath:
        // A relocation longer than a battery allows: a station inside the field fixes it.
        if (!add_station(pe.why, rec)) {
          infeasible(fmt::format("{} (max_stations = {} tried)", pe.why, max_stations));
        }
        changed = true;
        break;
      case PointFailure::kCycles:
        // More cycles a day than allowed: more drones, each flying less a day.
        if (n >= spec.max_drones) {
          infeasible(fmt::format("the period cannot be met: {} (max_drones = {})", pe.why, spec.max_drones));
        }
        n = std::min(spec.max_drones,
                     std::max(n + 1, static_cast<int>(std::ceil(n * static_cast<double>(pe.cycles_needed) /
                                                                spec.max_cycles_per_day))));
        rec.change = fmt::format("{} drones: {}", n, pe.why);
        changed = true;
        break;
      case PointFailure::kDrones: {
        const FleetSizing* charged = nullptr;
        try {
          charged = &ev.fleet(k, w, pe.design_flight_time_min, stations, pe.drone ? &*pe.drone : nullptr);
        } catch (const HeliodroneError& e) {
          if (e.error().code != ErrorCode::kInfeasible) throw;
          if (!add_station(e.error().message, rec)) infeasible(e.error().message);
          changed = true;
          break;
        }
        if (charged->drones_needed == 0) {
          const std::string why = fmt::format(
              "{}; with charging on a {:.0f} min battery no fleet of up to max_drones = {} meets the "
              "period ({}: {})",
              pe.why, pe.design_flight_time_min, spec.max_drones, spec.max_drones, hm(charged->run.total_s));
          if (!add_station(why, rec)) {
            infeasible(fmt::format("the cleaning period cannot be met: {} (max_stations = {})", why, max_stations));
          }
        } else {
          n = std::min(spec.max_drones, std::max(n + 1, charged->drones_needed));
          rec.change = fmt::format("{} drones (the charging run's sectors)", n);
        }
        changed = true;
        break;
      }
    }
    out.iterations.push_back(rec);
    const bool same_water = std::abs(w_next - w) <= spec.water_tolerance_l;
    // The loop can alternate between two points (a smaller tank lets the drone fly long enough
    // for one cycle fewer, whose cycles need the larger tank): the feasible one of the two is
    // kept, its tank holding more than a cycle needs.
    const bool alternating = revisited && !changed && pe.feasible && w >= w_next - spec.water_tolerance_l;
    if (alternating) {
      out.notes.push_back(
          fmt::format("the loop alternated between {:.3f} L and {:.3f} L per device; kept {:.3f} L with "
                      "{} cycles a day (it meets the period; a cycle needs {:.3f} L)",
                      w, w_next, w, c, w_next));
    }
    if (alternating || (!changed && pe.feasible && same_water && (c == prev_c || w_next == w))) {
      // The loop only ever adds drones (and stations that shorten each drone's work): fewer may
      // now meet the period. Bisection between 0 and n over points with a fixed point of their own
      // that holds (one fewer first: usually the answer is close). Not from the drones needed
      // without a battery limit: that count is at this tank, and fewer drones' fixed point may
      // have a larger one (fewer water trips); a fleet too small fails its first simulation.
      // Never below [path] drones: the loop's first fleet is also the least the user asked for.
      int lo = std::max(0, base.drones - 1), hi = n;
      const int reached = n;
      bool first = true;
      while (hi - lo > 1) {
        const int mid = first ? hi - 1 : lo + (hi - lo) / 2;
        first = false;
        if (auto fewer = settle_drones(ev, k, mid, w, stations)) {
          pe = std::move(*fewer);
          hi = mid;
        } else {
          lo = mid;
        }
      }
      const int shrunk = reached - hi;
      if (shrunk > 0) {
        n = hi;
        w = pe.water_l;
        out.notes.push_back(
            fmt::format("{} drone(s) fewer than the loop reached also meet the period, each at its "
                        "own fixed point: {} drones, {:.3f} L, {} cycles a day",
                        shrunk, n, w, pe.cycles));
        longest = ev.sizer().longest_flight(w);
      }
      pe.drones_needed = n;
      out.design = std::move(pe);
      out.longest = longest;
      ev.remember(out.design);
      return out;
    }
    prev_c = c;
    w = w_next;
  }
  throw HeliodroneError(Error{ErrorCode::kSolverFailure,
                              fmt::format("the coupled loop did not converge in {} iterations (water per device, "
                                          "cycles a day, drones, stations: {})",
                                          spec.max_iterations, fmt::join(trace, " -> ")),
                              SourcePos{}});
}

}  // namespace heliodrone
