// Checks on a simulated run, used by the tests on every simulation.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "fieldsim/path_model.hpp"

namespace heliodrone {

std::vector<std::string> check_path_invariants(const Field& field, const PathParams& params, const PathResult& r) {
  std::vector<std::string> bad;
  auto fail = [&](std::string s) {
    if (bad.size() < 20) bad.push_back(std::move(s));
  };
  constexpr double eps = 1e-6;
  const auto& tl = r.timeline;
  if (tl.empty()) {
    fail("no timeline recorded");
    return bad;
  }
  // Each mirror cleaned once: its fills numbered 0, 1, ... exactly as many as a tank needs for
  // its water (one when a tank covers it), their water summing to its need and their time to its
  // cleaning time.
  const std::size_t nh = field.heliostats.size();
  std::vector<int> fills(nh, 0);
  std::vector<double> water(nh, 0.0), time(nh, 0.0);
  for (const auto& e : tl) {
    if (e.kind != EventKind::kCleanStart) continue;
    if (e.heliostat < 0 || e.heliostat >= static_cast<int>(nh)) {
      fail(fmt::format("clean-start at t={} names no heliostat", e.t_s));
      continue;
    }
    if (e.fill != fills[e.heliostat]) {
      fail(fmt::format("heliostat {} gets fill {} after {} fills", field.heliostats[e.heliostat].id, e.fill,
                       fills[e.heliostat]));
    }
    fills[e.heliostat] += 1;
    water[e.heliostat] += e.water_delta_l;
    time[e.heliostat] += e.duration_s;
  }
  double water_used = 0;
  for (std::size_t i = 0; i < nh; ++i) {
    const Heliostat& h = field.heliostats[i];
    const double need = params.water_l_per_m2 * h.area_m2;
    const double clean = params.cleaning_time_s * h.area_m2 / params.reference_mirror_area_m2;
    const int least = fills_for(need, params.water_per_device_l);
    if (fills[i] != least) {
      fail(fmt::format("heliostat {} cleaned in {} fills, its {:.4g} L need {} with a {:.4g} L tank", h.id, fills[i],
                       need, least, params.water_per_device_l));
    }
    if (std::abs(water[i] - need) > eps * std::max(1.0, need)) {
      fail(fmt::format("heliostat {} got {:.6g} L, needs {:.6g} L", h.id, water[i], need));
    }
    if (fills[i] > 0 && std::abs(time[i] - clean) > eps * std::max(1.0, clean)) {
      fail(fmt::format("heliostat {} cleaned for {:.6g} s, needs {:.6g} s", h.id, time[i], clean));
    }
    water_used += water[i];
  }
  // Water is neither lost nor counted twice: what went into the tanks (initial fills and every
  // refill) is what the heliostats got plus what is left in the devices.
  double loaded = 0, refilled = 0;
  for (const auto& e : tl) {
    if (e.kind == EventKind::kRefill) refilled += e.water_delta_l;
  }
  loaded = static_cast<double>(r.drones.size()) * params.devices * params.water_per_device_l + refilled;
  if (std::abs(loaded - (water_used + r.water_left_l)) > eps * std::max(1.0, loaded)) {
    fail(fmt::format("water loaded {:.6g} L, used {:.6g} L, left {:.6g} L", loaded, water_used, r.water_left_l));
  }
  if (std::abs(r.water_loaded_l - loaded) > eps * std::max(1.0, loaded)) {
    fail(fmt::format("water loaded {:.6g} L reported, {:.6g} L in the timeline", r.water_loaded_l, loaded));
  }
  // No station charges more drones at once than it has chargers.
  std::map<int, std::vector<std::pair<double, int>>> charger_use;  // station -> (time, +1/-1)
  for (const auto& e : tl) {
    if (e.kind != EventKind::kCharge || e.station < 0 || e.duration_s <= eps) continue;
    charger_use[e.station].push_back({e.t_s + eps, 1});
    charger_use[e.station].push_back({e.t_s + e.duration_s - eps, -1});
  }
  for (auto& [station, marks] : charger_use) {
    std::sort(marks.begin(), marks.end());
    int busy = 0;
    for (const auto& [t, d] : marks) {
      busy += d;
      if (busy > params.chargers_per_station) {
        fail(fmt::format("station {} charges {} drones at t={} with {} charger(s)", station, busy, t,
                         params.chargers_per_station));
        break;
      }
    }
  }
  // Water never negative.
  for (const auto& e : tl) {
    if ((e.kind == EventKind::kPlace || e.kind == EventKind::kRefill || e.kind == EventKind::kCleanStart) &&
        e.water_l < -eps) {
      fail(fmt::format("device {} has {} L at t={}", e.device, e.water_l, e.t_s));
    }
  }
  // Devices: cleaning intervals, pick-ups only after the mirror is done, one place at a time.
  std::map<int, std::vector<std::tuple<double, double, int>>> cleaning;  // device -> [start, end), day
  std::map<int, int> device_drone;
  for (const auto& e : tl) {
    if (e.kind == EventKind::kCleanStart) cleaning[e.device].push_back({e.t_s, e.t_s + e.duration_s, e.day});
    if (e.device >= 0) device_drone[e.device] = e.drone;
  }
  for (auto& [dev, iv] : cleaning) {
    std::sort(iv.begin(), iv.end());
    for (std::size_t i = 1; i < iv.size(); ++i) {
      if (std::get<0>(iv[i]) < std::get<1>(iv[i - 1]) - eps) {
        fail(fmt::format("device {} cleans two mirrors at t={}", dev, std::get<0>(iv[i])));
      }
    }
  }
  std::map<int, bool> held;     // device -> on the drone
  std::map<int, int> carrying;  // drone -> device (-1)
  std::map<int, double> last_end;
  for (const auto& e : tl) {
    if (e.kind == EventKind::kCleanStart) last_end[e.device] = e.t_s + e.duration_s;
    if (e.kind == EventKind::kPickUp) {
      auto c = carrying.find(e.drone);
      if (c != carrying.end() && c->second >= 0) {
        fail(fmt::format("drone {} picks up device {} while carrying device {} at t={}", e.drone, e.device, c->second,
                         e.t_s));
      }
      if (held[e.device]) fail(fmt::format("device {} picked up twice at t={}", e.device, e.t_s));
      auto le = last_end.find(e.device);
      if (le != last_end.end() && e.t_s < le->second - eps) {
        fail(fmt::format("device {} picked up at t={} before its mirror is done at {}", e.device, e.t_s, le->second));
      }
      carrying[e.drone] = e.device;
      held[e.device] = true;
    }
    if (e.kind == EventKind::kPlace) {
      auto c = carrying.find(e.drone);
      if (c == carrying.end() || c->second != e.device) {
        fail(fmt::format("drone {} places device {} it does not carry at t={}", e.drone, e.device, e.t_s));
      }
      carrying[e.drone] = -1;
      held[e.device] = false;
    }
    if (e.kind == EventKind::kFlight && e.device >= 0 && carrying[e.drone] != e.device) {
      fail(fmt::format("drone {} flies with device {} it does not hold at t={}", e.drone, e.device, e.t_s));
    }
    if (e.kind == EventKind::kCleanStart && held[e.device]) {
      fail(fmt::format("device {} cleans while on the drone at t={}", e.device, e.t_s));
    }
  }
  // When the drone idles, each of its devices that has work left that day is cleaning (the one
  // it waits for finishes at the end of the wait; a device whose next mirror is the next day's
  // may rest at the day's end).
  for (const auto& e : tl) {
    if (e.kind != EventKind::kIdle || e.duration_s <= eps) continue;
    const double a = e.t_s, b = e.t_s + e.duration_s;
    for (const auto& [dev, iv] : cleaning) {
      if (device_drone[dev] != e.drone) continue;
      bool future = false, busy = false;
      for (const auto& [s, f, day] : iv) {
        if (s >= b - eps && day == e.day) future = true;
        if (s <= a + eps && f >= b - eps) busy = true;
      }
      if (future && !busy)
        fail(fmt::format("drone {} idles from t={} to {} while device {} has no work", e.drone, a, b, dev));
    }
  }
  // Airborne time is the sum of legs; energy between charges within the battery; the drone's
  // time is fully accounted (airborne + idle + charging + handling = working time).
  for (std::size_t d = 0; d < r.drones.size(); ++d) {
    double air = 0, used = 0, peak = 0;
    for (const auto& e : tl) {
      if (e.drone != static_cast<int>(d)) continue;
      if (e.kind == EventKind::kTakeOff || e.kind == EventKind::kFlight || e.kind == EventKind::kLanding) {
        air += e.duration_s;
        used += e.energy_j;
        peak = std::max(peak, used);
      }
      if (e.kind == EventKind::kCharge || e.kind == EventKind::kDayStart) used = 0;
    }
    const auto& s = r.drones[d];
    if (std::abs(air - s.airborne_s) > eps * std::max(1.0, air)) {
      fail(fmt::format("drone {}: airborne {} s but its legs sum to {} s", d, s.airborne_s, air));
    }
    if (params.charging && peak > params.energy.battery_energy_j * (1 + 1e-9)) {
      fail(fmt::format("drone {}: {} J drawn between charges, battery holds {} J", d, peak,
                       params.energy.battery_energy_j));
    }
    const double accounted = s.airborne_s + s.idle_s + s.charging_s + s.queue_s + s.handling_s;
    if (std::abs(accounted - s.total_s) > eps * std::max(1.0, s.total_s)) {
      fail(fmt::format("drone {}: working time {} s but its activities sum to {} s", d, s.total_s, accounted));
    }
  }
  return bad;
}

}  // namespace heliodrone
