// Fleets: sectors balanced by work time, drones needed found by
// simulating each n, drones queueing for a shared charger, stations inside the field, and the
// cart scenario moving devices between mirrors exactly as the central one does.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "field/field.hpp"
#include "field/field_io.hpp"
#include "field/station_sites.hpp"
#include "fieldsim/path_model.hpp"
#include "formulation/formulation.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

PathResult run_checked(const Field& field, const PathParams& params, VisitOrder order) {
  PathResult r = simulate_path(field, params, order);
  for (const auto& v : check_path_invariants(field, params, r)) ADD_FAILURE() << to_string(order) << ": " << v;
  return r;
}

// A surround field of real-size heliostats (10.4 m x 11.3 m), radially staggered.
Field plant(int heliostats) {
  RadialStaggerParams rp;
  rp.heliostats = heliostats;
  rp.heliostat_width_m = 10.4;
  rp.heliostat_height_m = 11.3;
  rp.mirror_area_m2 = 117.5;
  rp.min_radius_m = 120;
  rp.radial_spacing_factor = 1.9;
  return generate_radial_stagger_field(rp);
}

double spread(const PathResult& r) { return r.total_s / r.shortest_drone_s - 1; }

TEST(BalancedCuts, SplitsWeightsAsEvenlyAsWholeItemsAllow) {
  std::vector<int> order{0, 1, 2, 3, 4, 5};
  std::vector<double> w{1, 1, 1, 1, 1, 1};
  EXPECT_EQ(balanced_cuts(order, w, 3), (std::vector<std::size_t>{0, 2, 4, 6}));
  w = {5, 1, 1, 1, 1, 1};
  EXPECT_EQ(balanced_cuts(order, w, 2), (std::vector<std::size_t>{0, 1, 6}));
  // Never an empty sector, even when one item outweighs the rest.
  w = {100, 1, 1, 1, 1, 1};
  auto c = balanced_cuts(order, w, 4);
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_GT(c[i], c[i - 1]);
}

TEST(Fleet, SectorsOfATenThousandHeliostatFieldAreBalancedWithinFivePercent) {
  Field f = plant(10000);
  PathParams p;
  p.devices = 6;
  p.water_per_device_l = 3.0;
  p.record_timeline = false;
  p.drones = 24;
  PathResult r = simulate_path(f, p, VisitOrder::kOptimised);
  ASSERT_EQ(r.drones.size(), 24u);
  EXPECT_LE(spread(r), 0.05) << "longest " << r.total_s << " s, shortest " << r.shortest_drone_s << " s";
  // Balanced by time, not by count: the sector heliostat counts differ more than their times.
  int most = 0, least = 1 << 30;
  for (const auto& d : r.drones) most = std::max(most, d.mirrors), least = std::min(least, d.mirrors);
  EXPECT_GT(static_cast<double>(most) / least - 1, spread(r));
  int total = 0;
  for (const auto& d : r.drones) total += d.mirrors;
  EXPECT_EQ(total, 10000);
}

TEST(Fleet, DronesNeededIsTheSmallestFleetWhoseLongestSectorFits) {
  Field f = plant(1500);
  PathParams p;
  p.devices = 4;
  p.water_per_device_l = 3.0;
  p.order = VisitOrder::kOptimised;
  p.cleaning_period_days = 2;
  p.working_hours_per_day = 10;
  p.record_timeline = false;
  FleetSizing s = size_fleet(f, p, 200);
  ASSERT_GT(s.drones_needed, 1);
  EXPECT_TRUE(s.run.fits_period);
  EXPECT_EQ(static_cast<int>(s.run.drones.size()), s.drones_needed);
  // Simulated again from scratch: n fits, n - 1 does not.
  p.drones = s.drones_needed;
  EXPECT_TRUE(simulate_path(f, p, p.order).fits_period);
  p.drones = s.drones_needed - 1;
  PathResult fewer = simulate_path(f, p, p.order);
  EXPECT_FALSE(fewer.fits_period) << fewer.total_s << " s in " << fewer.available_s << " s";
  // Both were among the runs the search made.
  auto tried = [&](int n) {
    return std::any_of(s.tried.begin(), s.tried.end(), [n](const auto& t) { return t.first == n; });
  };
  EXPECT_TRUE(tried(s.drones_needed));
  EXPECT_TRUE(tried(s.drones_needed - 1));
  // simulate_best_path reports the same.
  p.drones = 1;
  EXPECT_EQ(simulate_best_path(f, p).drones_needed, s.drones_needed);
}

TEST(Fleet, ThesisFieldNeedsOneDrone) {
  auto fm = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml");
  ASSERT_TRUE(fm);
  Field f = build_field(*fm->field);
  PathResult r = simulate_best_path(f, fm->field->path);
  EXPECT_EQ(r.drones_needed, 1);
  EXPECT_TRUE(r.fits_period);
}

TEST(Fleet, DronesSharingOneChargerQueueForIt) {
  HeliopodParams hp;
  hp.heliostats = 360;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  p.drones = 3;
  p.charging = true;
  p.energy = EnergyModel::from_flight_time(15);
  p.cleaning_period_days = 2;
  p.chargers_per_station = 1;
  PathResult one = run_checked(f, p, VisitOrder::kZigZag);
  p.chargers_per_station = 3;
  PathResult three = run_checked(f, p, VisitOrder::kZigZag);
  EXPECT_GT(one.queue_s, 0);
  EXPECT_DOUBLE_EQ(three.queue_s, 0);
  EXPECT_GT(one.total_s, three.total_s);
  int queued = 0;
  for (const auto& e : one.timeline) queued += e.kind == EventKind::kQueue;
  EXPECT_GT(queued, 0);
}

TEST(Fleet, TwoDronesSplitTheThesisFieldIntoBalancedHalves) {
  HeliopodParams hp;
  hp.heliostats = 540;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  PathResult one = run_checked(f, p, VisitOrder::kZigZag);
  p.drones = 2;
  PathResult two = run_checked(f, p, VisitOrder::kZigZag);
  EXPECT_LE(spread(two), 0.03);
  EXPECT_NEAR(two.total_s, one.total_s / 2, 0.05 * one.total_s / 2);
  std::vector<int> count(2, 0);
  for (int s : two.sector_of) count[s] += 1;
  EXPECT_EQ(count[0] + count[1], 540);
}

TEST(Stations, CandidateSitesAreTheTowerGapsAndEdgesClearOfHeliostats) {
  Field f = plant(2000);
  auto sites = candidate_station_sites(f);
  ASSERT_GT(sites.size(), 20u);
  EXPECT_EQ(sites.front().kind, SiteKind::kTower);
  int gaps = 0, edges = 0;
  const double clearance = std::max(0.4 * median_nearest_spacing_m(f), std::sqrt(117.5) / 2 + 1);
  for (const auto& s : sites) {
    gaps += s.kind == SiteKind::kGap;
    edges += s.kind == SiteKind::kEdge;
    if (s.kind == SiteKind::kTower) continue;
    double nearest = 1e300;
    for (const auto& h : f.heliostats) nearest = std::min(nearest, distance_m(s.pos, h.pos()));
    EXPECT_GE(nearest, clearance - 1e-9);
  }
  EXPECT_GT(gaps, 0);
  EXPECT_GT(edges, 0);
}

TEST(Stations, GreedyPlacementMatchesEnumerationOnASmallField) {
  // Two clusters of heliostats, the tower beside the first: the best second station of all the
  // candidates (by enumeration of the water-weighted distance) is the one chosen.
  Field f;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 30; ++i) {
      Heliostat h;
      h.id = std::to_string(c * 30 + i);
      h.x_m = (c == 0 ? 50 : 900) + 15.0 * (i % 6);
      h.y_m = 100 + 15.0 * (i / 6);
      h.area_m2 = c == 0 ? 40 : 120;
      f.heliostats.push_back(h);
    }
  }
  PathParams p;
  p.station_count = 2;
  auto chosen = choose_stations(f, p);
  ASSERT_EQ(chosen.size(), 2u);
  auto cost = [&](const Point2& s) {
    double c = 0;
    for (const auto& h : f.heliostats) {
      c += h.area_m2 * std::min(distance_m(h.pos(), f.tower), distance_m(h.pos(), s));
    }
    return c;
  };
  double best = 1e300;
  for (const auto& s : candidate_station_sites(f)) best = std::min(best, cost(s.pos));
  // The choice is made on cell-aggregated demand: within 1 % of the exact enumeration.
  EXPECT_LE(cost(chosen[1]), best * 1.01);
  EXPECT_GT(chosen[1].x_m, 500);  // in the far cluster
}

TEST(Stations, AStationInsideTheFieldMakesATooLongRelocationFit) {
  // Heliostats 1.2 to 1.5 km out: from the tower one relocation and the way back need more than a
  // 20 min battery; a second station among them fixes it.
  Field f;
  for (int i = 0; i < 40; ++i) {
    Heliostat h;
    h.id = std::to_string(i);
    h.x_m = 1200 + 20.0 * (i % 10);
    h.y_m = 30.0 * (i / 10);
    h.area_m2 = 100;
    f.heliostats.push_back(h);
  }
  PathParams p;
  p.devices = 2;
  p.charging = true;
  p.energy = EnergyModel::from_flight_time(20);
  p.cleaning_period_days = 1;
  std::string message;
  try {
    (void)simulate_path(f, p, VisitOrder::kRowByRow);
    FAIL() << "a relocation longer than the battery was accepted";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInfeasible);
    message = e.error().message;
  }
  EXPECT_NE(message.find("m from the nearest station"), std::string::npos) << message;
  EXPECT_NE(message.find("a station inside the field"), std::string::npos) << message;
  p.station_count = 2;
  PathResult r = run_checked(f, p, VisitOrder::kRowByRow);
  ASSERT_EQ(r.stations.size(), 2u);
  EXPECT_LT(r.farthest_station_m, 300);
  EXPECT_LE(r.longest_task_s, 20 * 60 + 1e-6);
}

TEST(Scenarios, CartIdlePerSetEqualsCentralForTheSameDevicesAndField) {
  // The cart changes where water comes from, not how devices move between mirrors.
  auto fm = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml");
  ASSERT_TRUE(fm);
  Field f = build_field(*fm->field);
  PathParams p = fm->field->path;
  // Tanks for the whole period (9.03 L a device): no refill. Each day's first set differs (the
  // drone fetches its devices from the tower, or from the cart beside the work) and shifts how
  // the wait of later sets is spread over the devices, but the steady state is the same.
  p.water_per_device_l = 10;
  PathResult central = run_checked(f, p, VisitOrder::kZigZag);
  p.scenario = Scenario::kCart;
  PathResult cart = run_checked(f, p, VisitOrder::kZigZag);
  ASSERT_EQ(central.sets.size(), cart.sets.size());
  EXPECT_NEAR(cart.idle_per_set_s, central.idle_per_set_s, 0.1);
  EXPECT_NEAR(cart.idle_per_set_s, 216 - 3 * 43.5, 3);  // the thesis's T_c - (k - 1) t_r
  int same = 0;
  for (std::size_t i = 0; i < central.sets.size(); ++i)
    same += std::abs(central.sets[i].idle_s - cart.sets[i].idle_s) < 1.0;
  EXPECT_GE(same, 0.8 * central.sets.size()) << same << " of " << central.sets.size();
  // With the thesis's 1 L a refill delays its device's next placement by the water trip (short
  // to the cart, long to the tower), which moves a few sets' waits; the steady state is the same.
  p.water_per_device_l = 1;
  cart = run_checked(f, p, VisitOrder::kZigZag);
  p.scenario = Scenario::kCentralStation;
  central = run_checked(f, p, VisitOrder::kZigZag);
  EXPECT_NEAR(cart.idle_per_set_s, central.idle_per_set_s, 0.5);
  EXPECT_LT(cart.airborne_s, central.airborne_s);  // the water trips are what it saves
}

TEST(RealPlants, CrescentDunesSectorsBalanceWithinFivePercent) {
  const fs::path file = fs::path(HELIODRONE_SHARED_DIR) / "field-sources" / "crescent-dunes" / "layout.csv";
  if (!fs::exists(file)) GTEST_SKIP() << "shared field sources absent";
  LayoutImportOptions o;
  o.mirror_area_m2 = 115.7;
  Field f = read_layout_file(file.string(), o);
  PathParams p;
  p.devices = 8;
  p.water_per_device_l = 3.0;
  p.drones = 40;
  p.station_count = 4;
  p.record_timeline = false;
  PathResult r = simulate_path(f, p, VisitOrder::kOptimised);
  EXPECT_LE(spread(r), 0.05) << r.total_s << " vs " << r.shortest_drone_s;
  EXPECT_EQ(r.multi_fill_heliostats, 10301);
  EXPECT_NEAR(r.water_total_l, 0.03 * 115.7 * 10301, 1e-6);
}

}  // namespace
}  // namespace heliodrone
