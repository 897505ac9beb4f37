// The flight-path model charging each leg with its own energy ([path] energy = "legs"): the
// forward-flight energy of a leg tends to hover energy as speed tends to 0 (physics and path
// level), the invariants hold, a one-heliostat field by hand, and "hover" is the thesis's
// arithmetic to the last bit.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "field/field.hpp"
#include "fieldsim/path_model.hpp"
#include "formulation/formulation.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone {
namespace {

// A 12 kg quadrotor on 26 in propellers taking 1200 W at hover (about the thesis's design).
constexpr double kMass = 12, kDiameter = 26 * 0.0254, kHoverW = 1200;
const AirframeDrag kDrag{0.3, 0.8};

LegPowerFactors factors(double speed, double climb, double mass = kMass, double hover_w = kHoverW) {
  auto f = leg_power_factors(mass, 4, kDiameter, 1.225, hover_w, kAssumedDriveEfficiency, kDrag, speed, climb);
  EXPECT_TRUE(f) << f.error().message;
  return f ? *f : LegPowerFactors{};
}

TEST(LegEnergy, FactorsTendToHoverAsSpeedAndClimbRateTendToZero) {
  EXPECT_NEAR(factors(0, 0).cruise, 1.0, 1e-12);
  EXPECT_NEAR(factors(0, 0).climb, 1.0, 1e-12);
  double prev = 1.0;
  for (double v : {1.0, 0.1, 0.01, 0.001}) {
    const double gap = std::abs(factors(v, v).cruise - 1.0);
    EXPECT_LT(gap, prev) << v;
    EXPECT_LT(std::abs(factors(v, v).climb - 1.0), 0.2 * v + 1e-12) << v;
    prev = gap;
  }
  EXPECT_LT(prev, 1e-4);
  // Translational lift below the minimum-power speed, parasitic power beyond it; climbing costs.
  EXPECT_LT(factors(5, 0).cruise, 0.95);
  EXPECT_GT(factors(25, 0).cruise, factors(15, 0).cruise);
  EXPECT_GT(factors(0, 1).climb, 1.0);
}

PathParams legs_params(double speed, double height) {
  PathParams p;
  p.devices = 1;
  p.speed_m_s = speed;
  p.takeoff_s = 10;
  p.landing_s = 10;
  p.charging = true;
  p.energy = EnergyModel::from_power(kHoverW, 1000, 900, 1.0);
  p.energy.charge = EnergyCharge::kLegs;
  const auto loaded = factors(speed, height / p.takeoff_s);
  const auto empty = factors(speed, height / p.takeoff_s, 10.0, 1000);
  p.energy.climb_factor_loaded = loaded.climb;
  p.energy.cruise_factor_loaded = loaded.cruise;
  p.energy.climb_factor_empty = empty.climb;
  p.energy.cruise_factor_empty = empty.cruise;
  return p;
}

Field one_heliostat(double north_m) {
  Field f;
  Heliostat h;
  h.id = "1";
  h.y_m = north_m;
  f.heliostats.push_back(h);
  assign_rows_by_bands(f);
  return f;
}

// One heliostat 60 m north of the tower, one device: the drone carries it out (loaded) and flies
// home (empty), two hops of 60 m at 3 m/s, each 10 s climbing to 5 m and 10 s landing.
TEST(LegEnergy, OneHeliostatFieldByHand) {
  const Field f = one_heliostat(60);
  const PathParams p = legs_params(3.0, 5.0);
  const PathResult r = simulate_path(f, p, VisitOrder::kRowByRow);
  for (const auto& bad : check_path_invariants(f, p, r)) ADD_FAILURE() << bad;
  ASSERT_EQ(r.legs, 2);
  ASSERT_NEAR(r.distance_m, 120, 1e-9);
  const auto& e = p.energy;
  const double loaded_j = 10 * 1200 * e.climb_factor_loaded + 20 * 1200 * e.cruise_factor_loaded + 10 * 1200;
  const double empty_j = 10 * 1000 * e.climb_factor_empty + 20 * 1000 * e.cruise_factor_empty + 10 * 1000;
  double drawn = 0;
  for (const auto& ev : r.timeline) drawn += ev.kind == EventKind::kCharge ? 0.0 : ev.energy_j;
  EXPECT_NEAR(drawn, loaded_j + empty_j, 1e-6);
  // The climb by hand (forward_flight.hpp): T = 29.43 N, A = 0.3425 m^2, v_h = 5.92 m/s, shaft
  // power 0.8 x 1200 / 4 = 240 W, tip speed sqrt(T / (0.0104 rho A)) = 82.1 m/s, profile
  // 0.1344 x 0.012 / 8 x rho A x 82.1^3 = 46.9 W (phi 0.195); r = 0.5 / 5.92, x = 0.9586:
  // (T V_c + (240 - 46.9) x + 46.9) / 240 = 0.0613 + 0.8048 x 0.9586 + 0.1952 = 1.0280.
  EXPECT_NEAR(e.climb_factor_loaded, 1.0280, 5e-4);
  // 3 m/s of forward flight is below the minimum-power speed (translational lift): the legs
  // draw less than hover power would.
  EXPECT_LT(e.cruise_factor_loaded, 0.97);
  EXPECT_LT(drawn, 40 * 1200 + 40 * 1000);
  std::printf(
      "[ legs ] climb %.4f, cruise %.4f (loaded); climb %.4f, cruise %.4f (empty); %.0f J against %.0f J at hover\n",
      e.climb_factor_loaded, e.cruise_factor_loaded, e.climb_factor_empty, e.cruise_factor_empty, drawn,
      40.0 * 1200 + 40.0 * 1000);
}

// At the path level too: a leg's energy tends to the hover energy as the speed tends to 0.
TEST(LegEnergy, PathLegEnergyTendsToHoverEnergyAsSpeedTendsToZero) {
  const Field f = one_heliostat(2);
  double prev = 1e300;
  for (double v : {1.0, 0.1, 0.01}) {
    const PathParams p = legs_params(v, 0.0);
    const PathResult r = simulate_path(f, p, VisitOrder::kRowByRow);
    for (const auto& bad : check_path_invariants(f, p, r)) ADD_FAILURE() << bad;
    double gap = 0;
    for (const auto& ev : r.timeline) {
      if (ev.kind != EventKind::kFlight) continue;
      const double hover_j = ev.duration_s * (ev.device >= 0 ? 1200.0 : 1000.0);
      gap = std::max(gap, std::abs(ev.energy_j / hover_j - 1.0));
    }
    EXPECT_LT(gap, prev) << v;
    prev = gap;
  }
  EXPECT_LT(prev, 1e-3);
}

TEST(LegEnergy, InvariantsHoldWithLegEnergyAcrossScenariosAndCharging) {
  HeliopodParams hp;
  hp.heliostats = 120;
  hp.pods_per_row = 6;
  Field f = generate_heliopod_field(hp);
  for (auto scenario : {Scenario::kCentralStation, Scenario::kCart}) {
    for (int k : {1, 4}) {
      PathParams p = legs_params(3.0, 5.0);
      p.scenario = scenario;
      p.devices = k;
      p.water_per_device_l = 0.5;
      p.energy.battery_energy_j = 80 * 3600.0;  // 80 Wh: several charges
      PathResult r = simulate_path(f, p, VisitOrder::kZigZag);
      for (const auto& bad : check_path_invariants(f, p, r)) ADD_FAILURE() << bad;
      EXPECT_GT(r.drones[0].charges, 0);
      // The same run charged at hover power draws more (3 m/s is below the minimum-power speed).
      PathParams hover = p;
      hover.energy.charge = EnergyCharge::kHover;
      PathResult rh = simulate_path(f, hover, VisitOrder::kZigZag);
      EXPECT_GE(rh.drones[0].charges, r.drones[0].charges);
    }
  }
}

// "hover" ignores the factors (the thesis's arithmetic), so shipped figures do not move.
TEST(LegEnergy, HoverChargingIgnoresTheLegFactors) {
  HeliopodParams hp;
  hp.heliostats = 60;
  Field f = generate_heliopod_field(hp);
  PathParams a = legs_params(3.0, 5.0);
  a.energy.battery_energy_j = 60 * 3600.0;
  a.energy.charge = EnergyCharge::kHover;
  PathParams b = a;
  b.energy.climb_factor_loaded = b.energy.climb_factor_empty = 1;
  b.energy.cruise_factor_loaded = b.energy.cruise_factor_empty = 1;
  const PathResult ra = simulate_path(f, a, VisitOrder::kRowByRow);
  const PathResult rb = simulate_path(f, b, VisitOrder::kRowByRow);
  EXPECT_EQ(ra.total_s, rb.total_s);
  EXPECT_EQ(ra.charging_s, rb.charging_s);
  ASSERT_EQ(ra.timeline.size(), rb.timeline.size());
  for (std::size_t i = 0; i < ra.timeline.size(); ++i) EXPECT_EQ(ra.timeline[i].energy_j, rb.timeline[i].energy_j);
}

// The reader: "legs" needs the drone and a battery in watts; "hover" refuses [path.legs].
TEST(LegEnergy, FormulationKeysAreCheckedByName) {
  const std::string head = "[field]\nkind = \"heliopod\"\nheliostats = 20\n[path]\n";
  const std::string legs =
      "[path.legs]\nmass_kg = 12\nrotors = 4\npropeller_diameter_in = 26\n"
      "frontal_area_m2 = 0.3\ndrag_coefficient = 0.8\ncruise_height_m = 5\n";
  auto ok = parse_formulation(head + "energy = \"legs\"\nhover_power_w = 1200\nbattery_wh = 900\n" + legs, "f.toml");
  ASSERT_TRUE(ok) << ok.error().to_string();
  ASSERT_TRUE(ok->field);
  const auto& e = ok->field->path.energy;
  EXPECT_EQ(e.charge, EnergyCharge::kLegs);
  EXPECT_NEAR(e.cruise_factor_loaded, factors(3.0, 0.5).cruise, 1e-12);
  EXPECT_NEAR(e.climb_factor_loaded, factors(3.0, 0.5).climb, 1e-12);
  auto by_time = parse_formulation(head + "energy = \"legs\"\nflight_time_min = 40\n" + legs, "f.toml");
  ASSERT_FALSE(by_time);
  EXPECT_NE(by_time.error().message.find("hover_power_w"), std::string::npos) << by_time.error().message;
  auto stray = parse_formulation(head + "hover_power_w = 1200\nbattery_wh = 900\n" + legs, "f.toml");
  ASSERT_FALSE(stray);
  EXPECT_NE(stray.error().message.find("energy = \"legs\""), std::string::npos) << stray.error().message;
}

}  // namespace
}  // namespace heliodrone
