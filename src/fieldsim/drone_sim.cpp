// One drone's work, step by step (see drone_sim.hpp and path_model.hpp for the rules).
#include "fieldsim/drone_sim.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"

namespace heliodrone::detail {
namespace {

constexpr double kEps = 1e-9;

[[noreturn]] void infeasible(const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInfeasible, message, SourcePos{}});
}

}  // namespace

ChargerBank::ChargerBank(int stations, int chargers_per_station)
    : busy_(static_cast<std::size_t>(std::max(stations, 0)),
            std::vector<std::vector<std::pair<double, double>>>(
                static_cast<std::size_t>(std::max(chargers_per_station, 1)))) {}

double ChargerBank::book(int station, double arrive_s, double duration_s) {
  auto& chargers = busy_.at(static_cast<std::size_t>(station));
  double best_start = 1e300;
  std::size_t best_charger = 0, best_at = 0;
  for (std::size_t c = 0; c < chargers.size(); ++c) {
    const auto& iv = chargers[c];
    // First interval ending after the arrival; the charge fits in the first gap from there.
    auto it = std::lower_bound(iv.begin(), iv.end(), arrive_s,
                               [](const std::pair<double, double>& b, double t) { return b.second <= t; });
    double start = arrive_s;
    for (; it != iv.end(); ++it) {
      if (start + duration_s <= it->first + kEps) break;
      start = std::max(start, it->second);
    }
    if (start < best_start - kEps) {
      best_start = start;
      best_charger = c;
      best_at = static_cast<std::size_t>(it - iv.begin());
    }
  }
  auto& iv = chargers[best_charger];
  iv.insert(iv.begin() + static_cast<std::ptrdiff_t>(best_at), {best_start, best_start + duration_s});
  return best_start;
}

DroneSim::DroneSim(const Field& field, const PathParams& p, int drone, const std::vector<Point2>& stations,
                   ChargerBank* bank, PathResult& out, SectorWork work)
    : field_(field), p_(p), drone_(drone), stations_(stations), bank_(bank), out_(out), work_(std::move(work)) {
  const int k = p_.devices;
  for (int j = 0; j < k; ++j) {
    Device d;
    d.id = drone_ * k + j;
    d.pos = stations_[work_.home_station];
    d.water_l = p_.water_per_device_l;
    d.next = j;
    devices_.push_back(d);
  }
  sum_.water_per_device_l.assign(k, 0.0);
  sum_.water_loaded_l = k * p_.water_per_device_l;
  sum_.home_station = work_.home_station;
  const int n = static_cast<int>(work_.mirrors.size());
  sets_ = (n + k - 1) / k;
  days_ = std::max(1, std::min(p_.cleaning_period_days, sets_));
  sum_.sets = sets_;
  sum_.mirrors = n;
  record_of_set_.assign(static_cast<std::size_t>(sets_), -1);
  for (int m : work_.mirrors) {
    const Heliostat& h = field_.heliostats[m];
    sum_.area_m2 += h.area_m2;
    sum_.farthest_station_m =
        std::max(sum_.farthest_station_m, distance_m(h.pos(), stations_[nearest_station(h.pos())]));
  }
  pos_ = stations_[work_.home_station];
}

double DroneSim::power(int carrying) const {
  return carrying >= 0 ? p_.energy.hover_power_loaded_w : p_.energy.hover_power_empty_w;
}

double DroneSim::climb_power(int carrying) const {
  return power(carrying) * (carrying >= 0 ? p_.energy.climb_factor_loaded : p_.energy.climb_factor_empty);
}

double DroneSim::cruise_power(int carrying) const {
  return power(carrying) * (carrying >= 0 ? p_.energy.cruise_factor_loaded : p_.energy.cruise_factor_empty);
}

double DroneSim::hop_time(const Point2& a, const Point2& b) const {
  const double d = distance_m(a, b);
  return d < kEps ? 0.0 : p_.takeoff_s + d / p_.speed_m_s + p_.landing_s;
}

double DroneSim::hop_energy(const Point2& a, const Point2& b, int carrying) const {
  // kHover: the thesis's arithmetic, to the last bit (its shipped figures stay as they were).
  if (p_.energy.charge == EnergyCharge::kHover) return hop_time(a, b) * power(carrying);
  const double d = distance_m(a, b);
  if (d < kEps) return 0.0;
  return p_.takeoff_s * climb_power(carrying) + d / p_.speed_m_s * cruise_power(carrying) +
         p_.landing_s * power(carrying);
}

double DroneSim::need_l(int mirror) const { return p_.water_l_per_m2 * field_.heliostats[mirror].area_m2; }

int DroneSim::nearest_station(const Point2& at) const {
  int best = 0;
  double best_d = 1e300;
  for (int s = 0; s < static_cast<int>(stations_.size()); ++s) {
    const double d = distance_m(at, stations_[s]);
    if (d < best_d - kEps) best_d = d, best = s;
  }
  return best;
}

int DroneSim::via_station(const Point2& from, const Point2& to) const {
  int best = 0;
  double best_d = 1e300;
  for (int s = 0; s < static_cast<int>(stations_.size()); ++s) {
    const double d = distance_m(from, stations_[s]) + distance_m(stations_[s], to);
    if (d < best_d - kEps) best_d = d, best = s;
  }
  return best;
}

Point2 DroneSim::charge_point(const Point2& at) const {
  return p_.scenario == Scenario::kCart ? cart_ : stations_[nearest_station(at)];
}

Point2 DroneSim::home() const { return p_.scenario == Scenario::kCart ? cart_ : stations_[work_.home_station]; }

// The cart parks beside the working set, on the side facing the central station.
Point2 DroneSim::cart_position(int first, int count) const {
  double x = 0, y = 0;
  for (int j = 0; j < count; ++j) {
    x += field_.heliostats[work_.mirrors[first + j]].x_m;
    y += field_.heliostats[work_.mirrors[first + j]].y_m;
  }
  Point2 c{x / count, y / count};
  const Point2& station = stations_[0];
  const double d = distance_m(c, station);
  if (d < kEps) return c;
  return {c.x_m + (station.x_m - c.x_m) / d * p_.cart_offset_m, c.y_m + (station.y_m - c.y_m) / d * p_.cart_offset_m};
}

void DroneSim::record(PathEvent e) {
  e.drone = drone_;
  e.set = set_;
  e.day = day_;
  if (p_.record_timeline) out_.timeline.push_back(e);
}

void DroneSim::start_day() {
  day_start_ = t_;
  // The cart scenario's drone spends the night docked on its cart; else it starts at home.
  if (!(p_.scenario == Scenario::kCart && day_ > 0)) pos_ = stations_[work_.home_station];
  used_j_ = 0;  // charged overnight, outside the working time
  sum_.airborne_per_day_s.push_back(0);
  sum_.total_per_day_s.push_back(0);
  sum_.charges_per_day.push_back(0);
  record({t_, 0, 0, EventKind::kDayStart, LegKind::kNone, -1, -1, pos_, pos_});
  // Days share the sets as evenly as whole sets allow.
  const long long end_set = static_cast<long long>(sets_) * (day_ + 1) / days_;
  day_end_mirror_ =
      static_cast<int>(std::min<long long>(end_set * p_.devices, static_cast<long long>(work_.mirrors.size())));
}

void DroneSim::end_day() {
  if (p_.day_end == DayEnd::kDevicesDone) {
    // The day's working time includes its devices' last fills (hours on large heliostats).
    double last = t_;
    int device = -1;
    for (const auto& d : devices_) {
      if (d.ready_s > last) last = d.ready_s, device = d.id;
    }
    wait_until(last, device);
  }
  if (p_.scenario == Scenario::kCentralStation) {
    hop(stations_[work_.home_station], LegKind::kHome, -1);
  } else {
    hop(cart_, LegKind::kDocking, -1);
  }
  sum_.total_per_day_s[day_] = t_ - day_start_;
  sum_.total_s += t_ - day_start_;
  record({t_, 0, 0, EventKind::kDayEnd, LegKind::kNone, -1, -1, pos_, pos_});
}

// Makes `set` the set of the coming action: its record (created on its first relocation) and
// its cart.
void DroneSim::enter_set(int set) {
  set_ = set;
  if (record_of_set_[set] < 0) {
    SetRecord r;
    r.drone = drone_;
    r.set = set;
    r.day = day_;
    r.start_s = t_;
    out_.sets.push_back(r);
    record_of_set_[set] = static_cast<int>(out_.sets.size() - 1);
  }
  set_record_ = static_cast<std::size_t>(record_of_set_[set]);
  if (p_.scenario == Scenario::kCart) {
    const int first = set * p_.devices;
    cart_ = cart_position(first, std::min(p_.devices, static_cast<int>(work_.mirrors.size()) - first));
  }
}

void DroneSim::hop(const Point2& to, LegKind leg, int carrying) {
  const double d = distance_m(pos_, to);
  if (d < kEps) return;
  const double pw = power(carrying);
  const double fly = d / p_.speed_m_s;
  // kHover: hover power on every airborne second (the thesis); kLegs: each phase at its own.
  const bool legs = p_.energy.charge == EnergyCharge::kLegs;
  const double takeoff_j = p_.takeoff_s * (legs ? climb_power(carrying) : pw),
               fly_j = fly * (legs ? cruise_power(carrying) : pw), landing_j = p_.landing_s * pw;
  if (p_.record_timeline) {
    PathEvent e{t_, p_.takeoff_s, 0, EventKind::kTakeOff, leg, carrying, -1, pos_, pos_};
    e.energy_j = takeoff_j;
    record(e);
    e = PathEvent{t_ + p_.takeoff_s, fly, 0, EventKind::kFlight, leg, carrying, -1, pos_, to};
    e.energy_j = fly_j;
    record(e);
    e = PathEvent{t_ + p_.takeoff_s + fly, p_.landing_s, 0, EventKind::kLanding, leg, carrying, -1, to, to};
    e.energy_j = landing_j;
    record(e);
  }
  const double dt = p_.takeoff_s + fly + p_.landing_s;
  t_ += dt;
  used_j_ += p_.energy.charge == EnergyCharge::kHover ? dt * pw : takeoff_j + fly_j + landing_j;
  sum_.airborne_s += dt;
  sum_.airborne_per_day_s[day_] += dt;
  sum_.distance_m += d;
  sum_.legs += 1;
  pos_ = to;
}

void DroneSim::wait_until(double when, int device) {
  if (when <= t_ + kEps) return;
  record({t_, when - t_, 0, EventKind::kIdle, LegKind::kNone, device, -1, pos_, pos_});
  sum_.idle_s += when - t_;
  out_.sets[set_record_].idle_s += when - t_;
  t_ = when;
}

void DroneSim::handle(EventKind kind, double duration, Device& dev, int heliostat) {
  if (p_.record_timeline) {
    PathEvent e{t_, duration, 0, kind, LegKind::kNone, dev.id, heliostat, pos_, pos_};
    e.water_l = dev.water_l;
    record(e);
  }
  t_ += duration;
  sum_.handling_s += duration;
}

void DroneSim::charge() {
  const double cap = p_.energy.battery_energy_j;
  const double dt = used_j_ / cap / p_.energy.charge_rate_c * 3600.0;
  const int station = p_.scenario == Scenario::kCart ? -1 : nearest_station(pos_);
  if (bank_ && station >= 0) {
    const double start = bank_->book(station, t_, dt);
    if (start > t_ + kEps) {
      PathEvent q{t_, start - t_, 0, EventKind::kQueue, LegKind::kNone, -1, -1, pos_, pos_};
      q.station = station;
      record(q);
      sum_.queue_s += start - t_;
      t_ = start;
    }
  }
  PathEvent e{t_, dt, 0, EventKind::kCharge, LegKind::kNone, -1, -1, pos_, pos_};
  e.energy_j = used_j_;
  e.station = station;
  record(e);
  t_ += dt;
  used_j_ = 0;
  sum_.charging_s += dt;
  sum_.charges += 1;
  sum_.charges_per_day[day_] += 1;
  out_.sets[set_record_].charge = true;
}

// Energy of a task made of hops, then the reserve to reach a charger from its end.
double DroneSim::task_energy(const Stops& stops) const {
  double e = 0;
  Point2 at = pos_;
  for (const auto& [to, carrying] : stops) {
    e += hop_energy(at, to, carrying);
    at = to;
  }
  return e + hop_energy(at, charge_point(at), -1);
}

// Before a task: if it and the way to a charger do not fit the battery, charge first.
void DroneSim::ensure_energy(const Stops& stops, int mirror) {
  const double cap = p_.energy.battery_energy_j;
  double task = task_energy(stops);
  if (p_.charging && used_j_ + task > cap + kEps) {
    hop(charge_point(pos_), LegKind::kCharging, -1);
    charge();
    task = task_energy(stops);
    if (task > cap + kEps) {
      const Heliostat& h = field_.heliostats[mirror];
      infeasible(fmt::format(
          "a relocation to heliostat {} ({:.0f} m from the nearest station) needs {:.0f} s of flight from the charger "
          "and back, more than the battery's {:.4g} s (a station inside the field shortens it)",
          h.id, distance_m(h.pos(), stations_[nearest_station(h.pos())]), task_energy(stops) / power(0),
          p_.energy.flight_time_s()));
    }
  }
  sum_.longest_task_s = std::max(sum_.longest_task_s, task / power(0));
}

// Places the device's next fill: it cleans with `water_l` of its tank (the whole heliostat's
// need or what is left of it, whichever is less).
void DroneSim::start_fill(Device& dev, int mirror, double water_l) {
  const Heliostat& h = field_.heliostats[mirror];
  const double need = need_l(mirror);
  const double clean = p_.cleaning_time_s * h.area_m2 / p_.reference_mirror_area_m2;
  const double share = need > kEps ? water_l / need : 1.0;
  dev.water_l -= water_l;
  dev.used_l += water_l;
  dev.left_l = std::max(0.0, dev.left_l - water_l);
  if (dev.left_l <= kEps) dev.left_l = 0;
  if (p_.record_timeline) {
    PathEvent start{t_, clean * share, 0, EventKind::kCleanStart, LegKind::kNone, dev.id, mirror, h.pos(), h.pos()};
    start.water_l = dev.water_l;
    start.water_delta_l = water_l;
    start.fill = dev.fill;
    record(start);
    record({t_ + clean * share, 0, 0, EventKind::kCleanEnd, LegKind::kNone, dev.id, mirror, h.pos(), h.pos()});
  }
  dev.ready_s = t_ + clean * share;
  dev.fill += 1;
}

void DroneSim::relocate(Device& dev) {
  const int mirror = work_.mirrors[dev.next];
  enter_set(dev.next / p_.devices);
  const Heliostat& h = field_.heliostats[mirror];
  const Point2 target = h.pos();
  const double need = need_l(mirror);
  const double tank = p_.water_per_device_l;
  const double r = dev.water_l;
  // Refill on the way when the water on board does not cover the mirror and using it first
  // would not save a mid-mirror trip (for a mirror a tank covers: always, as before).
  bool refill = false;
  if (!dev.at_station && r < need - kEps) {
    if (r <= kEps) {
      refill = true;
    } else {
      const int trips_if_refilled = fills_for(need, tank) - 1;
      const int trips_if_used = static_cast<int>(std::ceil((need - r) / tank - kEps));
      refill = trips_if_refilled < trips_if_used;
    }
  }
  const Point2 pickup = dev.at_station && p_.scenario == Scenario::kCart ? cart_ : dev.pos;
  const int via = p_.scenario == Scenario::kCart ? -1 : via_station(pickup, target);
  const Point2 water_at = via >= 0 ? stations_[via] : cart_;
  Stops stops;
  stops.push_back({pickup, -1});
  if (refill) stops.push_back({water_at, dev.id});
  stops.push_back({target, dev.id});
  ensure_energy(stops, mirror);
  // The drone waits where it is (docked) for the device to finish, then goes for it.
  wait_until(dev.ready_s, dev.id);
  hop(pickup, LegKind::kReposition, -1);
  handle(EventKind::kPickUp, p_.pickup_s, dev, dev.at_station ? -1 : dev.heliostat);
  dev.at_station = false;
  if (refill) {
    hop(water_at, LegKind::kRefill, dev.id);
    const double before = dev.water_l;
    dev.water_l = tank;
    sum_.water_loaded_l += tank - before;
    PathEvent e{t_, p_.refill_s, 0, EventKind::kRefill, LegKind::kNone, dev.id, -1, pos_, pos_};
    e.water_l = dev.water_l;
    e.water_delta_l = tank - before;
    e.station = via;
    record(e);
    t_ += p_.refill_s;
    sum_.handling_s += p_.refill_s;
    sum_.refills += 1;
    out_.sets[set_record_].refill = true;
    hop(target, LegKind::kRefill, dev.id);
  } else {
    hop(target, LegKind::kTransport, dev.id);
  }
  dev.pos = target;
  dev.heliostat = mirror;
  dev.set = set_;
  dev.next += p_.devices;
  dev.fill = 0;
  dev.left_l = need;
  handle(EventKind::kPlace, p_.place_s, dev, mirror);
  start_fill(dev, mirror, std::min(dev.water_l, need));
}

// A device whose tank ran dry mid-mirror: to water and back to the same heliostat.
void DroneSim::refill_trip(Device& dev) {
  const int mirror = dev.heliostat;
  enter_set(dev.set);
  const Point2 at = dev.pos;
  const int station = p_.scenario == Scenario::kCart ? -1 : nearest_station(at);
  const Point2 water_at = station >= 0 ? stations_[station] : cart_;
  Stops stops{{at, -1}, {water_at, dev.id}, {at, dev.id}};
  ensure_energy(stops, mirror);
  wait_until(dev.ready_s, dev.id);
  hop(at, LegKind::kReposition, -1);
  handle(EventKind::kPickUp, p_.pickup_s, dev, mirror);
  hop(water_at, LegKind::kRefill, dev.id);
  const double before = dev.water_l;
  dev.water_l = p_.water_per_device_l;
  sum_.water_loaded_l += dev.water_l - before;
  PathEvent e{t_, p_.refill_s, 0, EventKind::kRefill, LegKind::kNone, dev.id, -1, pos_, pos_};
  e.water_l = dev.water_l;
  e.water_delta_l = dev.water_l - before;
  e.station = station;
  record(e);
  t_ += p_.refill_s;
  sum_.handling_s += p_.refill_s;
  sum_.refills += 1;
  sum_.fill_trips += 1;
  out_.sets[set_record_].refill = true;
  hop(at, LegKind::kRefill, dev.id);
  handle(EventKind::kPlace, p_.place_s, dev, mirror);
  start_fill(dev, mirror, std::min(dev.water_l, dev.left_l));
}

void DroneSim::return_device(Device& dev) {
  const Point2 to = home();
  Stops stops{{dev.pos, -1}, {to, dev.id}};
  ensure_energy(stops, dev.heliostat);
  wait_until(dev.ready_s, dev.id);
  hop(dev.pos, LegKind::kHome, -1);
  handle(EventKind::kPickUp, p_.pickup_s, dev, dev.heliostat);
  hop(to, LegKind::kHome, dev.id);
  dev.pos = to;
  dev.at_station = true;
  handle(EventKind::kPlace, p_.place_s, dev, -1);
}

// The device the drone serves next: the one free soonest that has something to do today (the
// rest of its heliostat, or its next mirror); ties go to the lowest index, so a field of equal
// mirrors is served 0, 1, ..., k-1 set after set as the thesis describes. -1: the day is done.
// A device parked overnight on a heliostat it has not finished is served first the next day
// (it has been ready since the night).
int DroneSim::next_action() const {
  // The day ends, as with small mirrors, once every device is on its last mirror of the day
  // (the drone goes home and the devices finish their fill); fills still wanting water wait
  // for the next day, except on the last day, which ends with the field clean.
  const bool last_day = day_end_mirror_ >= static_cast<int>(work_.mirrors.size());
  bool relocations = false;
  for (const Device& d : devices_) relocations = relocations || d.next < day_end_mirror_;
  if (!relocations && !last_day) return -1;
  // Served first: the device free soonest; among those already free (after a charge, or at a
  // day's start), the one furthest back in the order, so the thesis's sequence is kept.
  auto key = [&](const Device& d) {
    const int seq = d.left_l > kEps ? d.next - p_.devices : d.next;  // its current, else next mirror
    return std::make_pair(std::max(d.ready_s, t_), seq);
  };
  int best = -1;
  for (int j = 0; j < static_cast<int>(devices_.size()); ++j) {
    const Device& d = devices_[j];
    const bool work = d.left_l > kEps || d.next < day_end_mirror_;
    if (!work) continue;
    if (best < 0) {
      best = j;
      continue;
    }
    const auto a = key(d), b = key(devices_[best]);
    if (a.first < b.first - kEps || (std::abs(a.first - b.first) <= kEps && a.second < b.second)) best = j;
  }
  return best;
}

void DroneSim::step() {
  switch (phase_) {
    case Phase::kDayStart:
      start_day();
      phase_ = Phase::kWork;
      return;
    case Phase::kWork: {
      const int j = next_action();
      if (j < 0) {
        const bool last = day_end_mirror_ >= static_cast<int>(work_.mirrors.size());
        phase_ = last && p_.return_devices_at_end ? Phase::kReturn : Phase::kDayEnd;
        return;
      }
      if (devices_[j].left_l > kEps) {
        refill_trip(devices_[j]);
      } else {
        relocate(devices_[j]);
      }
      return;
    }
    case Phase::kReturn:
      for (auto& dev : devices_) {
        if (!dev.at_station) {
          if (dev.set >= 0) enter_set(dev.set);
          return_device(dev);
          return;
        }
      }
      phase_ = Phase::kDayEnd;
      return;
    case Phase::kDayEnd:
      end_day();
      ++day_;
      if (day_ < days_ && day_end_mirror_ < static_cast<int>(work_.mirrors.size())) {
        phase_ = Phase::kDayStart;
      } else {
        phase_ = Phase::kDone;
        for (std::size_t j = 0; j < devices_.size(); ++j) {
          sum_.water_per_device_l[j] = devices_[j].used_l;
          sum_.water_left_l += devices_[j].water_l;
        }
      }
      return;
    case Phase::kDone:
      return;
  }
}

}  // namespace heliodrone::detail
