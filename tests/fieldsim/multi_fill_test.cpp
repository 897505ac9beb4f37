// Heliostats larger than one tank: cleaned in several fills, the drone taking
// the device to water and back mid-mirror; water delivered equals water needed over the
// timeline; small mirrors behave as before.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "field/field.hpp"
#include "fieldsim/path_model.hpp"

namespace heliodrone {
namespace {

PathResult run_checked(const Field& field, const PathParams& params, VisitOrder order) {
  PathResult r = simulate_path(field, params, order);
  for (const auto& v : check_path_invariants(field, params, r)) ADD_FAILURE() << to_string(order) << ": " << v;
  return r;
}

// `n` heliostats of `area` m^2 on a line `spacing` apart along +y from `start`.
Field big_line(int n, double area, double spacing, double start) {
  Field f;
  for (int i = 0; i < n; ++i) {
    Heliostat h;
    h.id = "H" + std::to_string(i + 1);
    h.y_m = start + i * spacing;
    h.area_m2 = area;
    h.row = 0;
    h.along = h.y_m;
    f.heliostats.push_back(h);
  }
  return f;
}

TEST(FillsFor, CountsTheTanksAHeliostatNeeds) {
  EXPECT_EQ(fills_for(0.0669, 1.0), 1);
  EXPECT_EQ(fills_for(1.0, 1.0), 1);
  EXPECT_EQ(fills_for(3.0, 1.0), 3);
  EXPECT_EQ(fills_for(3.0000001, 1.0), 4);
  EXPECT_EQ(fills_for(3.471, 3.0), 2);
  // One fill must hold: a 116 m^2 heliostat (3.47 L) with tanks of at most 3 L takes 2 fills of
  // 1.74 L; without a limit, the whole 3.47 L.
  Field f = big_line(3, 115.7, 20, 100);
  f.heliostats[0].area_m2 = 37;
  EXPECT_NEAR(one_fill_water_l(f, 0.03, 3.0), 0.03 * 115.7 / 2, 1e-12);
  EXPECT_NEAR(one_fill_water_l(f, 0.03, 0), 0.03 * 115.7, 1e-12);
}

TEST(MultiFill, AHeliostatNeedingThreeFillsGetsThreeAndItsWaterExactly) {
  // 100 m^2 at 0.03 L/m^2 = 3 L per heliostat; a 1 L tank: three fills each, the drone taking the
  // device to the station and back twice per heliostat.
  Field f = big_line(4, 100, 20, 60);
  PathParams p;
  p.devices = 1;
  p.water_per_device_l = 1.0;
  p.cleaning_period_days = 1;
  PathResult r = run_checked(f, p, VisitOrder::kRowByRow);
  std::map<int, int> fills;
  std::map<int, double> water;
  for (const auto& e : r.timeline) {
    if (e.kind != EventKind::kCleanStart) continue;
    fills[e.heliostat] += 1;
    water[e.heliostat] += e.water_delta_l;
    EXPECT_NEAR(e.water_delta_l, 1.0, 1e-12);               // each fill a full tank
    EXPECT_NEAR(e.duration_s, 216 * 100 / 2.23 / 3, 1e-9);  // a third of the heliostat
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(fills[i], 3) << i;
    EXPECT_NEAR(water[i], 3.0, 1e-12) << i;
  }
  EXPECT_EQ(r.fills, 12);
  EXPECT_EQ(r.max_fills, 3);
  EXPECT_EQ(r.multi_fill_heliostats, 4);
  EXPECT_EQ(r.fill_trips, 8);             // two mid-mirror trips per heliostat
  EXPECT_EQ(r.drones[0].refills, 8 + 3);  // + a refill on the way to heliostats 2, 3, 4 (tank empty)
  // Water delivered = water needed: loaded (1 L tank + refills) = used + left.
  double refilled = 0;
  for (const auto& e : r.timeline) refilled += e.kind == EventKind::kRefill ? e.water_delta_l : 0.0;
  EXPECT_NEAR(1.0 + refilled - r.water_left_l, 12.0, 1e-9);
  EXPECT_NEAR(r.water_total_l, 12.0, 1e-9);
  EXPECT_NEAR(r.water_loaded_l, 1.0 + refilled, 1e-9);
}

TEST(MultiFill, APartFullDeviceUsesItsWaterFirstWhenThatSavesATrip) {
  // 2.5 L heliostats after a 0.5 L one, 1 L tank: the device reaches the second heliostat with
  // 0.5 L. Refilling first would need 0.5 + ... no: 1 + 1 + 0.5 (2 mid trips plus the detour);
  // using the 0.5 L first needs 0.5 + 1 + 1 (2 mid trips, no detour): it uses it.
  Field f = big_line(2, 0.5 / 0.03, 20, 60);
  f.heliostats[1].area_m2 = 2.5 / 0.03;
  PathParams p;
  p.devices = 1;
  p.cleaning_period_days = 1;
  PathResult r = run_checked(f, p, VisitOrder::kRowByRow);
  std::vector<double> fills;
  for (const auto& e : r.timeline) {
    if (e.kind == EventKind::kCleanStart && e.heliostat == 1) fills.push_back(e.water_delta_l);
  }
  ASSERT_EQ(fills.size(), 3u);
  EXPECT_NEAR(fills[0], 0.5, 1e-12);
  EXPECT_NEAR(fills[1], 1.0, 1e-12);
  EXPECT_NEAR(fills[2], 1.0, 1e-12);
  EXPECT_EQ(r.drones[0].refills, 2);  // no detour on the way
}

TEST(MultiFill, ThesisFieldWithATankSmallerThanAMirrorTakesTwoFillsEach) {
  HeliopodParams hp;
  hp.heliostats = 120;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  p.devices = 3;
  p.water_per_device_l = 0.05;  // a 2.23 m^2 mirror needs 0.0669 L
  for (bool charging : {false, true}) {
    p.charging = charging;
    p.energy = EnergyModel::from_flight_time(20);
    PathResult r = run_checked(f, p, VisitOrder::kZigZag);
    EXPECT_EQ(r.fills, 240);
    EXPECT_EQ(r.multi_fill_heliostats, 120);
    EXPECT_NEAR(r.water_total_l, 0.03 * f.total_area_m2(), 1e-9);
  }
}

TEST(MultiFill, SmallMirrorsAreCleanedInOneFillAsBefore) {
  HeliopodParams hp;
  hp.heliostats = 120;
  Field f = generate_heliopod_field(hp);
  PathParams p;
  p.water_per_device_l = 0.3;
  PathResult r = run_checked(f, p, VisitOrder::kZigZag);
  EXPECT_EQ(r.fills, 120);
  EXPECT_EQ(r.fill_trips, 0);
  EXPECT_EQ(r.multi_fill_heliostats, 0);
  EXPECT_GT(r.drones[0].refills, 0);  // refills still go via the station between mirrors
}

TEST(MultiFill, CartRefillsMidMirrorAtTheCart) {
  Field f = big_line(8, 100, 20, 300);
  PathParams p;
  p.devices = 2;
  p.scenario = Scenario::kCart;
  PathResult cart = run_checked(f, p, VisitOrder::kRowByRow);
  p.scenario = Scenario::kCentralStation;
  PathResult central = run_checked(f, p, VisitOrder::kRowByRow);
  EXPECT_EQ(cart.fills, central.fills);
  EXPECT_EQ(cart.fill_trips, central.fill_trips);
  EXPECT_LT(cart.airborne_s, 0.5 * central.airborne_s);  // 3 m to the cart against 300 m to the tower
}

}  // namespace
}  // namespace heliodrone
