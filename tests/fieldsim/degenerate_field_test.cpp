// Degenerate and extreme fields: one heliostat, a line, a line through the tower, a
// Heliopod field of one heliostat per pod and one pod per row, clusters far apart. Each ran for
// 40-90 s or more in the optimised order (and so in "best") before the k-d tree; here every
// order completes, visits each heliostat once, keeps the invariants, and the optimised order
// along a line is the line itself. Their time is measured in benchmarks/ (degenerate_benchmark),
// not here. Also the cycle counts, which overflowed an int on tiny flight times.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "field/field.hpp"
#include "fieldsim/path_model.hpp"

namespace heliodrone {
namespace {

Field field_of(const std::vector<Point2>& pts) {
  Field f;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Heliostat h;
    h.id = std::to_string(i + 1);
    h.x_m = pts[i].x_m;
    h.y_m = pts[i].y_m;
    f.heliostats.push_back(h);
  }
  assign_rows_by_bands(f);
  return f;
}

void expect_every_order_works(const Field& f, const std::string& what) {
  SCOPED_TRACE(what);
  for (auto order : {VisitOrder::kRowByRow, VisitOrder::kZigZag, VisitOrder::kOptimised}) {
    auto v = visiting_order(f, order, f.tower);
    std::vector<int> seen(f.heliostats.size(), 0);
    for (int i : v) seen.at(i) += 1;
    for (int s : seen) ASSERT_EQ(s, 1) << to_string(order);
  }
  PathParams p;
  p.devices = 2;
  PathResult r = simulate_best_path(f, p);
  for (const auto& bad : check_path_invariants(f, p, r)) ADD_FAILURE() << bad;
  EXPECT_GT(r.total_s, 0);
}

TEST(DegenerateFields, OneHeliostatDueNorthOfTheTower) {
  expect_every_order_works(field_of({{0, 50}}), "one heliostat");
}

TEST(DegenerateFields, LinesNorthSouthAndThroughTheTower) {
  std::vector<Point2> north;
  for (int i = 0; i < 3; ++i) north.push_back({0, 50.0 + 50 * i});
  expect_every_order_works(field_of(north), "three in a north-south line");
  std::vector<Point2> through;
  for (int i = -200; i <= 200; ++i) {
    if (i != 0) through.push_back({3.0 * i, 4.0 * i});
  }
  Field f = field_of(through);
  expect_every_order_works(f, "a line through the tower");
  // Nearest neighbour from the tower along a line, then 2-opt: a tour that never doubles back
  // more than once (out along one side, back and out along the other).
  auto v = visiting_order(f, VisitOrder::kOptimised, f.tower);
  int turns = 0;
  for (std::size_t i = 2; i < v.size(); ++i) {
    const double a = f.heliostats[v[i - 1]].x_m - f.heliostats[v[i - 2]].x_m;
    const double b = f.heliostats[v[i]].x_m - f.heliostats[v[i - 1]].x_m;
    turns += (a > 0) != (b > 0);
  }
  EXPECT_LE(turns, 1);
}

TEST(DegenerateFields, HeliopodFieldOfOneHeliostatPerPodAndOnePodPerRow) {
  HeliopodParams hp;
  hp.heliostats = 540;
  hp.heliostats_per_pod = 1;
  hp.pods_per_row = 1;
  expect_every_order_works(generate_heliopod_field(hp), "540 pods in a line");
}

TEST(DegenerateFields, ClustersFarApart) {
  std::vector<Point2> pts;
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < 60; ++i) pts.push_back({c * 2e5 + (i % 8) * 4.0, c * 1e5 + (i / 8) * 4.0});
  }
  expect_every_order_works(field_of(pts), "four clusters 200 km apart");
}

TEST(DegenerateFields, RowBandsOfALineFollowItsSpacing) {
  // The old grid gave up past 64 cells and returned 1 m for a line of 3 m spacing.
  std::vector<Point2> line;
  for (int i = 0; i < 50; ++i) line.push_back({0, 10.0 + 3 * i});
  EXPECT_DOUBLE_EQ(median_nearest_spacing_m(field_of(line)), 3.0);
  // Rows are numbered over the bands that hold heliostats, so the count stays the heliostats'
  // even for a spread of 2e7 m over 1 mm bands.
  Field wide = field_of({{0, -1e7}, {0, -1e7 + 0.002}, {0, 1e7}});
  EXPECT_EQ(wide.heliostats[0].row, 0);
  EXPECT_EQ(wide.heliostats[1].row, 1);
  EXPECT_EQ(wide.heliostats[2].row, 2);
}

TEST(DegenerateFields, FieldsBeyondTheRangesAreRefusedByTheSimulation) {
  Field f = field_of({{0, 50}});
  f.heliostats[0].x_m = 1e15;
  try {
    (void)simulate_best_path(f, PathParams{});
    FAIL() << "accepted x = 1e15";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInvalidInput);
    EXPECT_NE(e.error().message.find("out of range"), std::string::npos) << e.error().message;
  }
  f.heliostats[0].x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)simulate_best_path(f, PathParams{}), HeliodroneError);
  HeliopodParams hp;
  hp.heliostats = 20000000;
  EXPECT_THROW((void)generate_heliopod_field(hp), HeliodroneError);
  RadialStaggerParams rp;
  rp.min_radius_m = 1e300;  // overflowed the row's int slot count
  EXPECT_THROW((void)generate_radial_stagger_field(rp), HeliodroneError);
}

TEST(CycleCounts, TinyFlightTimesAreInfeasibleNotOverflowed) {
  // In earlier versions flight_time_min = 1e-8 (0.6 ms) exited 0 with "cycles per day 1".
  try {
    (void)plan_cycles(4066, 6e-7, 0);
    FAIL() << "planned 6.8e9 cycles a day";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInfeasible);
  }
  EXPECT_EQ(plan_cycles(86400, 60, 0).cycles_per_day, kMaxCyclesPerDay);  // the limit itself is a plan
  EXPECT_THROW((void)plan_cycles(86400, 59.9, 0), HeliodroneError);
  EXPECT_THROW((void)plan_cycles(std::numeric_limits<double>::infinity(), 60, 0), HeliodroneError);
  HeliopodParams hp;
  hp.heliostats = 60;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  p.energy = EnergyModel::from_flight_time(1e-8);
  try {
    (void)simulate_best_path(f, p);
    FAIL() << "simulated a 0.6 ms flight time";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInfeasible);
  }
  // A field spread over very large distances: the same counts, infeasible rather than overflowed.
  Field far = field_of({{-9e6, -9e6}, {9e6, 9e6}});
  p.energy = EnergyModel::from_flight_time(40);
  EXPECT_THROW((void)simulate_best_path(far, p), HeliodroneError);
}

TEST(CycleCounts, TotalIsCyclesTimesDaysTimesDrones) {
  HeliopodParams hp;
  hp.heliostats = 120;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  p.drones = 2;
  p.energy = EnergyModel::from_flight_time(5);
  PathResult r = simulate_best_path(f, p);
  EXPECT_GE(r.cycles, 1);
  EXPECT_EQ(r.cycles_total, r.cycles * p.cleaning_period_days * 2);
}

TEST(PathParamsRanges, NonFiniteAndMeaninglessValuesAreRefusedByName) {
  auto field_of_error = [](PathParams p) {
    try {
      p.validate();
    } catch (const HeliodroneError& e) {
      return e.error().where.field;
    }
    return std::string();
  };
  PathParams p;
  p.energy.battery_energy_j = std::numeric_limits<double>::infinity();
  EXPECT_EQ(field_of_error(p), "battery_energy_wh");
  p = PathParams{};
  p.speed_m_s = 1e-300;
  EXPECT_EQ(field_of_error(p), "speed_m_s");
  p = PathParams{};
  p.station = Point2{1e300, 0};
  EXPECT_EQ(field_of_error(p), "station_x_m");
  p = PathParams{};
  p.cleaning_period_days = 100000;
  EXPECT_EQ(field_of_error(p), "cleaning_period_days");
  EXPECT_EQ(field_of_error(PathParams{}), "");
}

}  // namespace
}  // namespace heliodrone
