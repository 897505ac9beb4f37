// Flight beyond hover: Glauert inflow against the closed form, forward-flight power tends to
// hover power as speed tends to 0, the far-field limit, parasitic power ~ V^3, climb at zero
// rate is hover; and the energy of legs, take-off, wind and gusts through a propulsion model.
#include <cmath>

#include <gtest/gtest.h>

#include "physics/forward_flight.hpp"
#include "physics/propulsion.hpp"
#include "physics/rotor.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone {
namespace {

TEST(ForwardFlight, LevelInducedRatioMatchesTheQuarticRoots) {
  EXPECT_NEAR(level_flight_induced_ratio(0.5), 0.9396, 5e-5);
  EXPECT_NEAR(level_flight_induced_ratio(1.0), 0.7862, 5e-5);
  EXPECT_NEAR(level_flight_induced_ratio(2.0), 0.4859, 5e-5);
  EXPECT_NEAR(level_flight_induced_ratio(0.0), 1.0, 1e-15);
}

TEST(ForwardFlight, GlauertInflowReducesToLevelFlightAndToTheFarField) {
  const double t = 30, a = 0.3, rho = 1.225;
  const double vh = hover_induced_velocity_m_s(t, a, rho);
  EXPECT_NEAR(induced_velocity_m_s(t, a, rho, 6.0, 0.0) / vh, level_flight_induced_ratio(6.0 / vh), 1e-10);
  // Far field: v_i -> T / (2 rho A V).
  EXPECT_NEAR(induced_velocity_m_s(t, a, rho, 200.0, 0.0), t / (2 * rho * a * 200.0), 1e-4 * t / (2 * rho * a * 200.0));
  // Axial inflow (tilt 90 deg) is the climb solution.
  const double vc = 3.0;
  EXPECT_NEAR(induced_velocity_m_s(t, a, rho, vc, std::numbers::pi / 2), -vc / 2 + std::sqrt(vc * vc / 4 + vh * vh),
              1e-9);
}

TEST(ForwardFlight, PowerTendsToHoverPowerAsSpeedTendsToZero) {
  const double weight = 12 * 9.81, area = disk_area_m2(0.7112), rho = 1.225;
  const double hover = 320.0, tip = 120.0;
  const AirframeDrag drag;
  const RotorProfile profile;
  EXPECT_NEAR(forward_flight_power(weight, 4, area, rho, hover, tip, 0.0, drag, profile).shaft_power_w, hover, 1e-9);
  double last = 1e9;
  for (double v : {1.0, 0.1, 0.01, 0.001}) {
    const double p = forward_flight_power(weight, 4, area, rho, hover, tip, v, drag, profile).shaft_power_w;
    EXPECT_LT(std::abs(p - hover), last);
    last = std::abs(p - hover);
  }
  EXPECT_LT(last, 1e-3);
  // At 3 m/s a few per cent below hover (research-physics.md section 4: -2 to -8 %).
  const double p3 = forward_flight_power(weight, 4, area, rho, hover, tip, 3.0, drag, profile).shaft_power_w;
  EXPECT_LT(p3, hover);
  EXPECT_GT(p3, 0.9 * hover);
}

TEST(ForwardFlight, ParasiticPowerGrowsAsTheCubeOfSpeed) {
  const AirframeDrag drag{0.2, 0.5};
  const double w = 10 * 9.81;
  auto par = [&](double v) {
    return forward_flight_power(w, 4, 0.3, 1.225, 300, 120, v, drag, RotorProfile{}).parasitic_w;
  };
  EXPECT_NEAR(par(10.0) / par(5.0), 8.0, 1e-9);
  EXPECT_NEAR(par(5.0), 0.5 * 1.225 * 25 * 0.1 * 5 / 4, 1e-12);
}

TEST(ForwardFlight, ClimbAtZeroRateIsHoverAndClimbCostsMore) {
  const double t = 30, a = 0.3, rho = 1.225, hover = 250, p0 = 40;
  EXPECT_NEAR(climb_shaft_power_w(t, a, rho, hover, p0, 0.0), hover, 1e-9);
  EXPECT_GT(climb_shaft_power_w(t, a, rho, hover, p0, 2.0), hover);
  EXPECT_LT(climb_shaft_power_w(t, a, rho, hover, p0, 2.0), hover + t * 2.0);  // less than hover + T Vc
  EXPECT_TRUE(vortex_ring_risk(3.0, 6.0));
  EXPECT_FALSE(vortex_ring_risk(1.0, 6.0));
}

// A thesis-momentum drone: 12 kg quad on 28 in propellers, 12S, max 60 N a rotor.
struct Drone {
  PhysicsConstants c;
  MomentumPropulsion prop{0.7112, 0.2337, 44.4, c, 60.0};
  FlightDrone drone{12.0, 4, 0.7112};
  FlightConditions cond;
  Drone() {
    cond.where = {1.225, 44.4};
    cond.avionics_w = 20;
  }
};

TEST(FlightEnergy, ZeroSpeedLegIsHoverPowerAndLegsChargeTheirEnergy) {
  Drone d;
  auto hover = d.prop.power_at(12.0 * 9.81 / 4, d.cond.where);
  ASSERT_TRUE(hover);
  auto e0 = level_flight_power(d.prop, d.drone, d.cond, 0.0);
  ASSERT_TRUE(e0);
  EXPECT_NEAR(e0->battery_power_w, 4 * hover->battery_power_w + 20, 1e-9);
  auto leg = level_leg_energy(d.prop, d.drone, d.cond, {300.0, 3.0, 0.0, 0.0});
  ASSERT_TRUE(leg);
  EXPECT_NEAR(leg->duration_s, 100.0, 1e-12);
  EXPECT_NEAR(leg->energy_j, leg->battery_power_w * 100.0, 1e-9);
  EXPECT_LT(leg->battery_power_w, e0->battery_power_w);  // translational lift at 3 m/s
  // A 3 m/s tailwind at 3 m/s ground speed is zero airspeed: hover power.
  auto tail = level_leg_energy(d.prop, d.drone, d.cond, {300.0, 3.0, 3.0, 0.0});
  EXPECT_NEAR(tail->battery_power_w, e0->battery_power_w, 1e-9);
  // Holding position in a 8 m/s wind is forward flight at 8 m/s.
  auto windy = hover_energy(d.prop, d.drone, d.cond, 60.0, 8.0);
  EXPECT_NEAR(windy->battery_power_w, level_flight_power(d.prop, d.drone, d.cond, 8.0)->battery_power_w, 1e-9);
}

TEST(FlightEnergy, TakeOffChecksPeakCurrentsAgainstRatings) {
  Drone d;
  TakeoffRatings ok{60.0, 80.0, 500.0};
  auto t = takeoff_check(d.prop, d.drone, d.cond, 10.0, 2.0, 2.0, ok);
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_TRUE(t->thrust_ok && t->motor_ok && t->esc_ok && t->battery_ok);
  EXPECT_NEAR(t->accel_thrust_per_rotor_n, 12.0 * (9.81 + 2.0) / 4, 1e-12);
  EXPECT_GT(t->peak_battery_power_w, t->climb.battery_power_w);
  EXPECT_NEAR(t->climb.duration_s, 5.0, 1e-12);
  TakeoffRatings tight{5.0, 5.0, 10.0};
  auto bad = takeoff_check(d.prop, d.drone, d.cond, 10.0, 2.0, 2.0, tight);
  EXPECT_FALSE(bad->motor_ok);
  EXPECT_FALSE(bad->esc_ok);
  EXPECT_FALSE(bad->battery_ok);
  // An acceleration beyond full-throttle thrust (4 x 60 N for 117.7 N of weight: a < 10.2 m/s^2).
  auto beyond = takeoff_check(d.prop, d.drone, d.cond, 10.0, 2.0, 11.0, ok);
  EXPECT_FALSE(beyond->thrust_ok);
}

TEST(FlightEnergy, GustMarginIsFullThrottleThrustOverWeightAndDrag) {
  Drone d;
  d.cond.drag = {0.2, 0.5};
  auto g = gust_margin(d.prop, d.drone, d.cond, 5.0, 5.0);
  ASSERT_TRUE(g);
  const double drag = 0.5 * 1.225 * 100 * 0.1;
  EXPECT_NEAR(g->required_thrust_n, std::hypot(12 * 9.81, drag), 1e-9);
  EXPECT_NEAR(g->available_thrust_n, 240.0, 1e-9);
  // Thinner air, less thrust at the same rpm.
  d.cond.where.air_density_kg_m3 = 1.0;
  EXPECT_NEAR(gust_margin(d.prop, d.drone, d.cond, 5.0, 5.0)->available_thrust_n, 240.0 / 1.225, 1e-9);
}

}  // namespace
}  // namespace heliodrone
