#include "design/joint.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.hpp"

namespace heliodrone {

double joint_value(JointObjective o, const PointEvaluation& p) {
  switch (o) {
    case JointObjective::kMinFleetCost:
      return p.fleet_cost_usd;
    case JointObjective::kMinFieldTime:
      return p.field_time_s;
    case JointObjective::kMaxFlightTime:
      return p.flight_time_min;
  }
  return 0;
}

bool joint_better(JointObjective o, double a, double b) {
  const double tol = 1e-9 * std::max(1.0, std::abs(b));
  return o == JointObjective::kMaxFlightTime ? a > b + tol : a < b - tol;
}

DesignObjective drone_objective_for(JointObjective o, DesignObjective loop_objective) {
  switch (o) {
    case JointObjective::kMinFleetCost:
      return DesignObjective::kMinCost;
    case JointObjective::kMaxFlightTime:
      return DesignObjective::kMaxFlightTime;
    case JointObjective::kMinFieldTime:
      return loop_objective;  // the drone does not change the time
  }
  return loop_objective;
}

JointResult run_joint_search(CoupledEvaluator& ev, const LoopResult* loop,
                             const std::function<void(const JointProgress&)>& progress, const JointObserver* observer) {
  const bool prune_on = !(observer && observer->evaluate_all);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const CoupledSpec& spec = ev.spec();
  const PathParams& base = ev.base_path();
  const long runs0 = ev.path_runs(), solves0 = ev.sizer().solves();
  JointResult out;
  out.objective = spec.joint_objective;
  out.drone_objective = drone_objective_for(spec.joint_objective, spec.design_objective);
  out.loop_value = std::numeric_limits<double>::quiet_NaN();
  const JointObjective obj = spec.joint_objective;
  JointProgress prog;

  auto consider = [&](PointEvaluation pe) {
    ++out.evaluated;
    if (observer && observer->on_point) observer->on_point(pe);
    if (!pe.feasible) {
      ++out.infeasible;
      return;
    }
    const double v = joint_value(obj, pe);
    if (!out.best || joint_better(obj, v, out.value)) {
      out.value = v;
      out.best = std::move(pe);
    }
  };
  auto report = [&]() {
    if (!progress) return;
    prog.evaluated = out.evaluated;
    prog.pruned = out.pruned;
    prog.best = out.best ? out.value : std::numeric_limits<double>::quiet_NaN();
    prog.seconds = std::chrono::duration<double>(clock::now() - t0).count();
    progress(prog);
  };

  // The loop's fixed point first: the incumbent the search must beat.
  if (loop && loop->design.feasible) {
    const auto& d = loop->design;
    out.loop_value = joint_value(obj, d);
    consider(ev.evaluate(d.devices, d.cycles, d.water_l, d.drones, d.stations, out.drone_objective));
  }

  // The search balances its fleets coarsely (see CoupledEvaluator::set_balance_iterations).
  const int fine_balance = ev.balance_iterations();
  ev.set_balance_iterations(std::min(fine_balance, 2));

  // Device counts that keep the buffer (steady-state idle per set depends on k, not on the
  // water or the drones; every point's charging run checks it again).
  double w_first = std::max(base.water_per_device_l, ev.one_fill_l());
  if (ev.max_tank_l() > 0) w_first = std::min(w_first, ev.max_tank_l());
  const int max_stations = std::max(spec.max_stations, base.station_count);
  const auto sweep = sweep_devices(
      ev.field(), ev.path_params(1, w_first, 1, 0, base.station_count), 1,
      std::max(spec.devices_max, spec.joint_devices.empty()
                                     ? 1
                                     : *std::max_element(spec.joint_devices.begin(), spec.joint_devices.end())));
  std::vector<int> ks;
  for (const auto& r : sweep.rows) {
    const bool listed = spec.joint_devices.empty() || std::find(spec.joint_devices.begin(), spec.joint_devices.end(),
                                                                r.devices) != spec.joint_devices.end();
    if (r.keeps_buffer && listed) ks.push_back(r.devices);
  }
  std::vector<int> station_counts = spec.joint_stations;
  if (station_counts.empty()) {
    for (int S = 1; S <= max_stations; ++S) station_counts.push_back(S);
  }
  if (ks.empty()) out.notes.push_back("no device count keeps the buffer");
  const double price_lb = obj == JointObjective::kMinFleetCost ? ev.sizer().price_lower_bound() : 0;
  const double available_s = base.cleaning_period_days * base.working_hours_per_day * 3600.0;

  // Each (stations, devices) group gets a bound from one drone doing the whole field without a
  // battery limit: the fleet's work is at least that run's, plus the charging any battery adds
  // (at charge_rate_c, a flight of t on a battery of at most the longest flight F takes t / F
  // hours of charge per C), so fewer drones than that bound's cannot meet the period.
  struct Group {
    int stations = 1, devices = 1;
    int drones_lb = 1;
    double bound = 0;
    double water_day_l = 0, airborne_day_s = 0;
  };
  std::vector<Group> groups;
  const auto longest_first = ev.sizer().longest_flight(w_first);
  for (int S : station_counts) {
    for (int k : ks) {
      Group g;
      g.stations = S;
      g.devices = k;
      const PathResult* one = nullptr;
      try {
        one = &ev.path_run(k, w_first, 1, 0, S);
      } catch (const HeliodroneError& e) {
        if (e.error().code != ErrorCode::kInfeasible) throw;
      }
      if (!one || !longest_first) {
        ++out.infeasible;
        continue;
      }
      const double charge_s =
          one->airborne_s * 3600.0 / (base.energy.charge_rate_c * longest_first->flight_time_min * 60.0);
      g.drones_lb = std::max(
          1, std::min(spec.max_drones, static_cast<int>(std::ceil((one->total_s + charge_s) / available_s - 1e-9))));
      const double days = base.cleaning_period_days;
      g.water_day_l = one->water_total_l / (g.drones_lb * static_cast<double>(k)) / days;
      g.airborne_day_s = one->airborne_s / g.drones_lb / days;
      switch (obj) {
        case JointObjective::kMinFleetCost:
          g.bound = g.drones_lb * (price_lb + k * spec.prices.device_usd) + (S - 1) * spec.prices.station_usd;
          break;
        case JointObjective::kMinFieldTime: {
          double t = 0;
          try {
            t = ev.path_run(k, w_first, spec.max_drones, 0, S).total_s;
          } catch (const HeliodroneError& e) {
            if (e.error().code != ErrorCode::kInfeasible) throw;
          }
          g.bound = t;
          break;
        }
        case JointObjective::kMaxFlightTime:
          g.bound = longest_first->flight_time_min;
          break;
      }
      groups.push_back(g);
    }
  }
  // Best bound first, so the incumbent tightens early and the rest is pruned in one comparison.
  std::stable_sort(groups.begin(), groups.end(),
                   [&](const Group& a, const Group& b) { return joint_better(obj, a.bound, b.bound); });
  int c_lo_seen = 1 << 30, c_hi_seen = 0;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    const int S = g.stations, k = g.devices;
    prog.devices = k;
    prog.stations = S;
    prog.drones = g.drones_lb;
    if (prune_on && out.best && obj != JointObjective::kMaxFlightTime && !joint_better(obj, g.bound, out.value)) {
      out.pruned += static_cast<long>(groups.size() - gi);
      break;
    }
    int c_min = 1;
    if (longest_first) {
      const double usable_s = (longest_first->flight_time_min - spec.takeoff_margin_min) * 60;
      if (usable_s > 0) c_min = std::max(1, static_cast<int>(std::ceil(g.airborne_day_s / usable_s - 1e-9)));
    }
    c_min = std::min(c_min, spec.max_cycles_per_day);
    const int c_max = spec.joint_cycles_span > 0 ? std::min(spec.max_cycles_per_day, c_min + spec.joint_cycles_span)
                                                 : spec.max_cycles_per_day;
    int guess = 0;  // the previous cycle count's drones: neighbouring points need about as many
    for (int c = c_min; c <= c_max; ++c) {
      c_lo_seen = std::min(c_lo_seen, c);
      c_hi_seen = std::max(c_hi_seen, c);
      const double w_min = ev.tank_needed_l(g.water_day_l, c);
      std::vector<double> waters{w_min};
      if (spec.water_step_l > 0) {
        for (double w = round_up_to(w_min, spec.water_step_l); w <= w_min + spec.joint_water_span_l + 1e-9;
             w += spec.water_step_l) {
          if (ev.max_tank_l() > 0 && w > ev.max_tank_l() + 1e-9) break;
          if (w > w_min + 1e-9) waters.push_back(w);
        }
      }
      for (double w : waters) {
        if (prune_on && out.best && obj == JointObjective::kMaxFlightTime) {
          auto longest = ev.sizer().longest_flight(w);
          if (!longest || !joint_better(obj, longest->flight_time_min, out.value)) {
            ++out.pruned;
            continue;
          }
        }
        if (obj == JointObjective::kMinFieldTime) {
          consider(ev.evaluate(k, c, w, spec.max_drones, S, out.drone_objective));
        } else {
          PointEvaluation pe = ev.evaluate_fleet(k, c, w, S, out.drone_objective, g.drones_lb, guess);
          if (pe.feasible) guess = std::max(g.drones_lb, pe.drones);
          consider(std::move(pe));
        }
        report();
      }
    }
  }
  // The best point again with the loop's balancing: the fewest drones from its coarse count down.
  ev.set_balance_iterations(fine_balance);
  if (out.best && obj != JointObjective::kMinFieldTime) {
    const auto b = *out.best;
    auto fine = ev.evaluate_fleet(b.devices, b.cycles, b.water_l, b.stations, out.drone_objective, 0, b.drones);
    if (fine.feasible && !joint_better(obj, out.value, joint_value(obj, fine))) {
      out.value = joint_value(obj, fine);
      out.best = std::move(fine);
    }
  }
  if (const auto legs = ev.legs_note(); !legs.empty()) out.notes.push_back(legs);
  if (c_hi_seen > 0) {
    out.notes.push_back(fmt::format(
        "searched stations {}, devices {}, cycles {} to {} a day{}", fmt::join(station_counts, ", "),
        ks.empty() ? std::string("none") : fmt::format("{}", fmt::join(ks, ", ")), c_lo_seen, c_hi_seen,
        obj == JointObjective::kMinFieldTime ? fmt::format(", {} drones", spec.max_drones)
                                             : std::string(", the fewest drones that meet the period at each point")));
  }
  out.path_runs = ev.path_runs() - runs0;
  out.drone_solves = ev.sizer().solves() - solves0;
  out.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return out;
}

}  // namespace heliodrone
