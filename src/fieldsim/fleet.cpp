// Fleets: the visiting order cut into contiguous sectors balanced by work time, one drone each,
// simulated together in time order so they queue for the stations' chargers; and the search
// for the drones the cleaning period needs.
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <queue>

#include <fmt/format.h>

#include "core/error.hpp"
#include "fieldsim/drone_sim.hpp"
#include "fieldsim/path_model.hpp"

namespace heliodrone {
namespace {

constexpr double kEps = 1e-9;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A count computed wider (long long or double) as an int; past int it is a bug in the bounds.
int narrow_count(double v, const char* what) {
  if (!(v >= 0 && v <= 2147483647.0)) {
    throw HeliodroneError(
        Error{ErrorCode::kInternal, fmt::format("{} = {} does not fit an int", what, v), SourcePos{}});
  }
  return static_cast<int>(v);
}

int nearest(const std::vector<Point2>& stations, const Point2& at) {
  int best = 0;
  double best_d = 1e300;
  for (int s = 0; s < static_cast<int>(stations.size()); ++s) {
    const double d = distance_m(at, stations[s]);
    if (d < best_d - kEps) best_d = d, best = s;
  }
  return best;
}

// Field-level figures from the drones' summaries (docs/model.md outputs).
void aggregate(const Field& field, const PathParams& params, PathResult& r) {
  std::stable_sort(r.timeline.begin(), r.timeline.end(),
                   [](const PathEvent& x, const PathEvent& y) { return x.t_s < y.t_s; });
  std::vector<double> idles;
  for (const auto& s : r.sets) idles.push_back(s.idle_s);
  r.shortest_drone_s = r.drones.empty() ? 0 : 1e300;
  for (const auto& d : r.drones) {
    r.airborne_s += d.airborne_s;
    r.idle_s += d.idle_s;
    r.charging_s += d.charging_s;
    r.queue_s += d.queue_s;
    r.total_s = std::max(r.total_s, d.total_s);
    r.shortest_drone_s = std::min(r.shortest_drone_s, d.total_s);
    r.distance_m += d.distance_m;
    r.legs += d.legs;
    r.sets_count += d.sets;
    r.fill_trips += d.fill_trips;
    r.water_loaded_l += d.water_loaded_l;
    r.water_left_l += d.water_left_l;
    r.longest_task_s = std::max(r.longest_task_s, d.longest_task_s);
    r.farthest_station_m = std::max(r.farthest_station_m, d.farthest_station_m);
    for (double w : d.water_per_device_l) {
      r.water_per_device_l = std::max(r.water_per_device_l, w);
      r.water_total_l += w;
    }
    for (double a : d.airborne_per_day_s) r.airborne_per_day_s = std::max(r.airborne_per_day_s, a);
  }
  for (const auto& h : field.heliostats) {
    const int f = fills_for(params.water_l_per_m2 * h.area_m2, params.water_per_device_l);
    r.fills += f;
    r.max_fills = std::max(r.max_fills, f);
    if (f > 1) ++r.multi_fill_heliostats;
  }
  r.idle_per_set_s = median(idles);
  r.mean_idle_per_set_s = idles.empty() ? 0 : r.idle_s / static_cast<double>(idles.size());
  const int drones = static_cast<int>(r.drones.size());
  r.tank_l = params.water_per_device_l;
  r.period_days = params.cleaning_period_days;
  r.chargers_per_station = params.chargers_per_station;
  r.available_s = params.cleaning_period_days * params.working_hours_per_day * 3600.0;
  r.fits_period = r.total_s <= r.available_s * (1 + 1e-12);
  // Counts summed in 64 bits and narrowed with a check. Within the validated ranges (at most
  // kMaxCyclesPerDay a day, 366 days, 1000 drones) they fit an int with room to spare.
  long long cycles_total = 0;
  if (params.charging) {
    for (const auto& d : r.drones) {
      for (int c : d.charges_per_day) r.cycles = std::max(r.cycles, c + 1);
      cycles_total += static_cast<long long>(d.charges_per_day.size()) + d.charges;
    }
  } else if (r.fits_period) {
    // No battery limit in the run: cycles from the flight-time budget, as the thesis did
    // (more than kMaxCyclesPerDay is infeasible).
    auto plan = plan_cycles(r.airborne_per_day_s, params.energy.flight_time_s(), 0);
    r.cycles = plan.cycles_per_day;
    cycles_total = static_cast<long long>(plan.cycles_per_day) * params.cleaning_period_days * drones;
  } else {
    // A fleet too small for the period has "days" longer than a day: its cycle count is no
    // plan, only what the run flew (the fleet search moves on to more drones).
    const double c = std::max(1.0, std::ceil(r.airborne_per_day_s / params.energy.flight_time_s() - 1e-12));
    r.cycles = narrow_count(std::min(c, 1e9), "cycles");
    cycles_total = static_cast<long long>(r.cycles) * params.cleaning_period_days * drones;
  }
  r.cycles_total = narrow_count(static_cast<double>(cycles_total), "cycles_total");
  r.required_flight_time_s = r.cycles > 0 ? r.airborne_per_day_s / r.cycles : 0;
  r.keeps_buffer = r.idle_per_set_s >= params.buffer_s;
}

// The drones of one partition, run together: the drone furthest behind in time steps next, so
// the chargers are booked roughly first come, first served.
PathResult run_fleet(const Field& field, const PathParams& params, const std::vector<Point2>& stations,
                     VisitOrder order, const std::vector<int>& route, const std::vector<std::size_t>& cuts) {
  PathResult r;
  r.order = order;
  r.scenario = params.scenario;
  r.devices = params.devices;
  r.stations = stations;
  r.station = stations.front();
  r.sector_of.assign(field.heliostats.size(), -1);
  const int n = static_cast<int>(cuts.size()) - 1;
  detail::ChargerBank bank(static_cast<int>(stations.size()), params.chargers_per_station);
  std::vector<detail::DroneSim> sims;
  sims.reserve(n);
  for (int d = 0; d < n; ++d) {
    detail::SectorWork work;
    work.mirrors.assign(route.begin() + static_cast<std::ptrdiff_t>(cuts[d]),
                        route.begin() + static_cast<std::ptrdiff_t>(cuts[d + 1]));
    double x = 0, y = 0;
    for (int m : work.mirrors) {
      x += field.heliostats[m].x_m;
      y += field.heliostats[m].y_m;
      r.sector_of[m] = d;
    }
    const double count = std::max<std::size_t>(work.mirrors.size(), 1);
    work.home_station = nearest(stations, {x / count, y / count});
    sims.emplace_back(field, params, d, stations, &bank, r, std::move(work));
  }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> ready;
  for (int d = 0; d < n; ++d) ready.push({sims[d].now(), d});
  while (!ready.empty()) {
    const int d = ready.top().second;
    ready.pop();
    sims[d].step();
    if (!sims[d].done()) ready.push({sims[d].now(), d});
  }
  for (auto& s : sims) r.drones.push_back(s.summary());
  aggregate(field, params, r);
  return r;
}

}  // namespace

int fills_for(double need_l, double tank_l) {
  if (!(tank_l > 0) || need_l <= tank_l * (1 + 1e-12)) return 1;
  return std::max(1, static_cast<int>(std::ceil(need_l / tank_l - 1e-9)));
}

double one_fill_water_l(const Field& field, double water_l_per_m2, double max_tank_l) {
  double most = 0;
  for (const auto& h : field.heliostats) {
    const double need = water_l_per_m2 * h.area_m2;
    const int fills = max_tank_l > 0 ? fills_for(need, max_tank_l) : 1;
    most = std::max(most, need / fills);
  }
  return most;
}

std::vector<std::size_t> balanced_cuts(const std::vector<int>& order, const std::vector<double>& weight, int n) {
  const std::size_t m = order.size();
  n = std::max(1, std::min<int>(n, static_cast<int>(m)));
  std::vector<double> prefix(m + 1, 0.0);
  for (std::size_t i = 0; i < m; ++i) prefix[i + 1] = prefix[i] + weight[order[i]];
  std::vector<std::size_t> cuts{0};
  for (int s = 1; s < n; ++s) {
    const double target = prefix[m] * s / n;
    // The cut nearest the target, at least one heliostat after the previous cut and leaving
    // one for each sector still to come.
    auto it = std::lower_bound(prefix.begin(), prefix.end(), target);
    std::size_t c = static_cast<std::size_t>(it - prefix.begin());
    if (c > 0 && target - prefix[c - 1] < prefix[std::min(c, m)] - target) --c;
    c = std::clamp(c, cuts.back() + 1, m - static_cast<std::size_t>(n - s));
    cuts.push_back(c);
  }
  cuts.push_back(m);
  return cuts;
}

PathResult simulate_path(const Field& field, const PathParams& params, VisitOrder order) {
  return simulate_path(field, params, order, nullptr);
}

PathResult simulate_path(const Field& field, const PathParams& params, VisitOrder order, SectorState* state) {
  params.validate();
  if (field.heliostats.empty()) throw_input_error(SourcePos{"", 0, 0, "field"}, "the field has no heliostats");
  check_field_ranges(field);
  const std::vector<Point2> stations = params.stations.empty() ? choose_stations(field, params) : params.stations;
  SectorState local;
  SectorState& st = state ? *state : local;
  if (st.route.empty() || st.order != order || distance_m(st.origin, stations.front()) > 1e-9 ||
      st.route.size() != field.heliostats.size()) {
    st.order = order;
    st.origin = stations.front();
    st.route = visiting_order(field, order, stations.front());
    st.probe.clear();
    st.cuts.clear();
  }
  const auto& route = st.route;
  const int n = std::min<int>(params.drones, static_cast<int>(route.size()));
  // The probe: each stretch of the route timed by one drone doing the whole field (per set: the
  // time from its first relocation to the next set's).
  auto set_probe = [&](const PathResult& one) {
    st.probe.assign(field.heliostats.size(), 1e-6);
    const std::size_t k = static_cast<std::size_t>(params.devices);
    for (std::size_t i = 0; i < one.sets.size(); ++i) {
      const double end = i + 1 < one.sets.size() ? one.sets[i + 1].start_s : one.drones[0].total_s;
      const double duration = std::max(end - one.sets[i].start_s, 1e-6);
      const std::size_t a = static_cast<std::size_t>(one.sets[i].set) * k, b = std::min(route.size(), a + k);
      for (std::size_t j = a; j < b; ++j) st.probe[route[j]] = duration / static_cast<double>(b - a);
    }
  };
  if (n == 1) {
    PathResult r = run_fleet(field, params, stations, order, route, {0, route.size()});
    if (st.probe.size() != field.heliostats.size()) set_probe(r);
    return r;
  }
  // A fleet size this state has balanced before: the same partition (the runs are deterministic).
  if (auto it = st.cuts.find(n); it != st.cuts.end()) {
    PathResult r = run_fleet(field, params, stations, order, route, it->second);
    r.balance_runs = 1;
    return r;
  }

  // Balance: cut by weight, simulate, set each stretch's weights to its simulated time, cut
  // again; then polish the longest sector's boundary towards its shorter neighbour. The weights
  // are time estimates per heliostat that the state carries to the next fleet size.
  PathParams quiet = params;
  quiet.record_timeline = false;
  // Starting weights: each stretch of the route timed by one drone doing the whole field (per
  // set: the time from its first relocation to the next set's), the same whatever was run
  // before, so a fleet size gives the same partition alone or inside a search.
  if (st.probe.size() != field.heliostats.size()) {
    PathParams one = quiet;
    one.drones = 1;
    set_probe(run_fleet(field, one, stations, order, route, {0, route.size()}));
  }
  std::vector<double> weight = st.probe;
  std::vector<std::size_t> best_cuts;
  PathResult best;
  // Runs are compared on the longest sector (the field time), with half the spread added so a
  // partition as long but more even wins.
  auto score = [](const PathResult& r) { return r.total_s + 0.5 * (r.total_s - r.shortest_drone_s); };
  double best_score = 1e300;
  int runs = 0;
  const int budget = std::max(1, params.balance_iterations);
  auto balanced = [&](const PathResult& r) { return r.total_s <= r.shortest_drone_s * (1 + params.balance_tolerance); };
  auto consider = [&](PathResult&& r, const std::vector<std::size_t>& cuts) {
    ++runs;
    if (score(r) < best_score - kEps) {
      best_score = score(r);
      best_cuts = cuts;
      best = std::move(r);
      return true;
    }
    return false;
  };
  int stale = 0;
  while (runs < budget && stale < 2) {
    const auto cuts = balanced_cuts(route, weight, n);
    PathResult r = run_fleet(field, quiet, stations, order, route, cuts);
    // Each day of a drone covers a known stretch of its sector (whole sets, spread evenly):
    // scale that stretch's weights so they sum to the day's simulated time.
    for (int d = 0; d < n; ++d) {
      const auto& drone = r.drones[d];
      const long long m = static_cast<long long>(cuts[d + 1] - cuts[d]);
      const long long k = params.devices;
      const long long sets = (m + k - 1) / k;
      const long long days = static_cast<long long>(drone.total_per_day_s.size());
      for (long long day = 0; day < days; ++day) {
        const std::size_t a = cuts[d] + static_cast<std::size_t>(std::min(m, k * (sets * day / days)));
        const std::size_t b = cuts[d] + static_cast<std::size_t>(std::min(m, k * (sets * (day + 1) / days)));
        double estimate = 0;
        for (std::size_t i = a; i < b; ++i) estimate += weight[route[i]];
        if (!(estimate > 0)) continue;
        const double ratio = std::max(drone.total_per_day_s[day] / estimate, 1e-9);
        for (std::size_t i = a; i < b; ++i) weight[route[i]] *= ratio;
      }
    }
    const bool done = balanced(r);
    stale = consider(std::move(r), cuts) ? 0 : stale + 1;
    if (done) break;
  }
  // Polish: move heliostats across one boundary, from the longest sector to its shorter
  // neighbour or to the shortest from its longer one (whichever end is further from the mean),
  // halving the move when it does not help.
  long long move = -1;
  int last_from = -1, last_to = -1;
  while (runs < budget && !balanced(best)) {
    int lo = 0, hi = 0;
    double mean = 0;
    for (int d = 0; d < n; ++d) {
      mean += best.drones[d].total_s / n;
      if (best.drones[d].total_s > best.drones[hi].total_s) hi = d;
      if (best.drones[d].total_s < best.drones[lo].total_s) lo = d;
    }
    auto t = [&](int d) { return best.drones[d].total_s; };
    int from, to;
    if (t(hi) - mean >= mean - t(lo)) {
      from = hi;
      to = hi == 0 ? 1 : hi == n - 1 ? n - 2 : (t(hi - 1) < t(hi + 1) ? hi - 1 : hi + 1);
    } else {
      to = lo;
      from = lo == 0 ? 1 : lo == n - 1 ? n - 2 : (t(lo - 1) > t(lo + 1) ? lo - 1 : lo + 1);
    }
    if (from != last_from || to != last_to) move = -1;
    last_from = from, last_to = to;
    const long long len = static_cast<long long>(best_cuts[from + 1] - best_cuts[from]);
    if (move < 0) move = std::llround((t(from) - t(to)) / 2 / (t(from) / std::max<long long>(len, 1)));
    move = std::min(move, len - 1);
    if (move < 1) break;
    std::vector<std::size_t> cuts = best_cuts;
    if (to < from) {
      cuts[from] += static_cast<std::size_t>(move);  // its first heliostats to the sector before
    } else {
      cuts[from + 1] -= static_cast<std::size_t>(move);  // its last heliostats to the sector after
    }
    if (consider(run_fleet(field, quiet, stations, order, route, cuts), cuts)) {
      move = -1;
    } else {
      move /= 2;
    }
  }
  st.cuts[n] = best_cuts;
  if (params.record_timeline) best = run_fleet(field, params, stations, order, route, best_cuts), ++runs;
  best.balance_runs = runs;
  return best;
}

FleetSizing size_fleet(const Field& field, const PathParams& params, int max_drones, SectorState* shared) {
  if (params.order == VisitOrder::kBest) {
    throw_input_error(SourcePos{"", 0, 0, "order"}, "size_fleet needs an order, not 'best'");
  }
  max_drones = std::max(1, std::min<int>(max_drones, static_cast<int>(field.heliostats.size())));
  PathParams p = params;
  p.record_timeline = false;
  p.find_drones_needed = false;
  if (p.stations.empty()) p.stations = choose_stations(field, params);
  FleetSizing out;
  SectorState local;  // the route and the starting weights, shared by every n
  SectorState& state = shared ? *shared : local;
  std::deque<std::pair<int, PathResult>> runs;  // references stay valid as it grows
  auto run = [&](int n) -> const PathResult& {
    for (const auto& [m, r] : runs) {
      if (m == n) return r;
    }
    p.drones = n;
    runs.emplace_back(n, simulate_path(field, p, params.order, &state));
    out.tried.emplace_back(n, runs.back().second.total_s);
    return runs.back().second;
  };
  int lo = 0;   // largest n known not to fit (0: none)
  int hi = -1;  // smallest n known to fit
  int n = 1;
  while (hi < 0) {
    const PathResult& r = run(n);
    if (r.fits_period) {
      hi = n;
      break;
    }
    lo = n;
    if (n == max_drones) break;
    // The longest sector shrinks about as 1 / n: aim just past the period.
    const double total_work = std::accumulate(r.drones.begin(), r.drones.end(), 0.0,
                                              [](double a, const DroneSummary& d) { return a + d.total_s; });
    const int guess = static_cast<int>(std::ceil(std::max(total_work, r.total_s * n) / r.available_s - 1e-12));
    n = std::min(max_drones, std::max(n + 1, n == 1 ? guess : std::max(guess, n + (n + 3) / 4)));
  }
  if (hi < 0) {
    out.drones_needed = 0;
    out.run = run(max_drones);
    return out;
  }
  // The guess is usually right or one short: try one fewer before bisecting.
  if (hi - lo > 1) {
    if (run(hi - 1).fits_period) {
      hi = hi - 1;
    } else {
      lo = hi - 1;
    }
  }
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    if (run(mid).fits_period) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  out.drones_needed = hi;
  out.run = run(hi);
  return out;
}

}  // namespace heliodrone
