#pragma once
// Internals of the flight-path simulation (path_model.hpp has the rules): one drone's work as a
// state machine that advances one relocation or refill trip per step, so a fleet can be run in
// time order (the drone furthest behind steps next) and share the stations' chargers.

#include <cstddef>
#include <utility>
#include <vector>

#include "path_model.hpp"

namespace heliodrone::detail {

// The chargers of every station. A charge is booked at the earliest time at or after the
// drone's arrival when one of the station's chargers is free for the whole charge.
class ChargerBank {
 public:
  ChargerBank(int stations, int chargers_per_station);
  // Books a charge of `duration_s` at `station` for a drone arriving at `arrive_s`; returns its start.
  double book(int station, double arrive_s, double duration_s);

 private:
  // station -> charger -> busy intervals, sorted by start
  std::vector<std::vector<std::vector<std::pair<double, double>>>> busy_;
};

// What one drone is given: its sector of the visiting order and its home station.
struct SectorWork {
  std::vector<int> mirrors;
  int home_station = 0;
};

class DroneSim {
 public:
  // `stations` and `bank` (may be null: no queueing) must outlive the simulation.
  DroneSim(const Field& field, const PathParams& p, int drone, const std::vector<Point2>& stations, ChargerBank* bank,
           PathResult& out, SectorWork work);
  bool done() const { return phase_ == Phase::kDone; }
  double now() const { return t_; }
  // One relocation, one refill trip, a day's start or its end. Throws kInfeasible when a
  // relocation needs more energy than a full battery.
  void step();
  const DroneSummary& summary() const { return sum_; }

 private:
  enum class Phase { kDayStart, kWork, kReturn, kDayEnd, kDone };
  struct Device {
    int id = 0;
    Point2 pos;
    bool at_station = true;  // at a station (or on the cart) rather than on a mirror
    double water_l = 0;
    double ready_s = 0;  // when its current fill is done
    double used_l = 0;
    double left_l = 0;   // water its heliostat still needs after the running fill
    int fill = 0;        // fills done or running on its heliostat
    int heliostat = -1;  // the mirror it is on (-1 at a station)
    int next = 0;        // index in the sector's order of its next mirror (j, j + k, ...)
    int set = -1;        // set of the mirror it is on
  };
  using Stops = std::vector<std::pair<Point2, int>>;  // where to, carrying which device (-1 none)

  double power(int carrying) const;         // hover
  double climb_power(int carrying) const;   // take-off
  double cruise_power(int carrying) const;  // level flight
  double hop_time(const Point2& a, const Point2& b) const;
  double hop_energy(const Point2& a, const Point2& b, int carrying) const;
  double need_l(int mirror) const;
  int nearest_station(const Point2& at) const;
  int via_station(const Point2& from, const Point2& to) const;  // least detour from `from` to `to`
  Point2 charge_point(const Point2& at) const;
  Point2 home() const;
  Point2 cart_position(int first, int count) const;

  void record(PathEvent e);
  void start_day();
  void end_day();
  void enter_set(int set);
  void hop(const Point2& to, LegKind leg, int carrying);
  void wait_until(double when, int device);
  void handle(EventKind kind, double duration, Device& dev, int heliostat);
  void charge();
  double task_energy(const Stops& stops) const;
  void ensure_energy(const Stops& stops, int mirror);
  void start_fill(Device& dev, int mirror, double water_l);
  void relocate(Device& dev);
  void refill_trip(Device& dev);
  void return_device(Device& dev);
  int next_action() const;

  const Field& field_;
  const PathParams& p_;
  int drone_;
  const std::vector<Point2>& stations_;
  ChargerBank* bank_;
  PathResult& out_;
  SectorWork work_;
  std::vector<Device> devices_;
  DroneSummary sum_;
  Phase phase_ = Phase::kDayStart;
  Point2 pos_;
  Point2 cart_;
  double t_ = 0;
  double day_start_ = 0;
  double used_j_ = 0;
  int day_ = 0;
  int days_ = 1;
  int sets_ = 0;
  int set_ = -1;                    // set of the current action
  int day_end_mirror_ = 0;          // index of the first mirror of the next day
  std::vector<int> record_of_set_;  // set -> index into PathResult::sets (-1 none yet)
  std::size_t set_record_ = 0;
};

}  // namespace heliodrone::detail
