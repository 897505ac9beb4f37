// The optimiser's flight beyond hover (model/flight_model.hpp): the take-off climb and the wind
// hold are the physics of physics/forward_flight.hpp and propulsion/flight_energy.hpp, in the
// mass-monotone form the branch-and-bound needs; checked against those functions.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "model/constraints.hpp"
#include "model/flight_model.hpp"
#include "physics/forward_flight.hpp"
#include "physics/propulsion.hpp"
#include "physics/rotor.hpp"
#include "propulsion/flight_energy.hpp"

namespace heliodrone {
namespace {

constexpr double kDiameter = 0.7112;  // 28 in
constexpr double kVolts = 44.4;

struct ThesisLeaf {
  PhysicsConstants c;
  MomentumPropulsion prop{kDiameter, 0.2337, kVolts, c, 60.0};
  FlightLeaf leaf;
  ThesisLeaf() {
    auto& p = leaf.props;
    p.mass_fixed_kg = 10.0;
    p.rotors = 4;
    p.disk_area_m2 = disk_area_m2(kDiameter);
    p.voltage_v = kVolts;
    p.max_thrust_per_rotor_n = 60.0;
    p.battery_intercept_kg = 1.2564;
    p.battery_slope_kg_per_mAh = 0.2183e-3;
    p.battery_max_discharge_c = 25;
    p.battery_burst_discharge_c = 50;
    leaf.propulsion = &prop;
    leaf.depth_of_discharge = c.depth_of_discharge;
    leaf.motor_current_share = c.motor_current_share;
    leaf.fixed_max_thrust_n = 60.0;
    leaf.profile_share = hover_profile_share(c.figure_of_merit);
    leaf.drive_efficiency = c.motor_current_share;
  }
  double mass_kg(double cap_mAh) const {
    return leaf.props.mass_fixed_kg + leaf.props.battery_intercept_kg + leaf.props.battery_slope_kg_per_mAh * cap_mAh;
  }
};

// P0 / P_h of a momentum rotor at C_T 0.0104 is sqrt(2) M sigma Cd0 / (8 C_T^1.5): by hand
// 1.41421 x 0.6 x 0.1344 x 0.012 / (8 x 0.0010606) = 0.1613.
TEST(FlightBeyondHover, ProfileShareIsTheMomentumRotorsProfilePower) {
  EXPECT_NEAR(hover_profile_share(0.6), 0.1613, 2e-4);
  const double rho = 1.225, area = disk_area_m2(kDiameter);
  for (double t : {10.0, 30.0, 80.0}) {
    const double tip = std::sqrt(t / (kHoverThrustCoefficient * rho * area));
    const double p0 = hover_profile_power_w(tip, area, rho, RotorProfile{});
    const double ph = t * hover_induced_velocity_m_s(t, area, rho) / 0.6;
    EXPECT_NEAR(p0 / ph, hover_profile_share(0.6), 1e-12) << t;
  }
}

// The take-off climb: with the profile share of the rotor's own rpm, the optimiser's climb power
// is flight_energy's climb_energy exactly under the momentum model (whose battery power goes as
// T^1.5, so the equivalent-thrust step is exact); at zero climb rate it is the hover power.
TEST(FlightBeyondHover, TakeoffClimbIsFlightEnergysClimbUnderMomentum) {
  ThesisLeaf t;
  const double cap = 10000, m = t.mass_kg(cap);
  const double thrust = 9.81 * m / 4;
  FlightConditions cond;
  cond.where = {1.225, kVolts};
  auto hover = t.prop.power_at(thrust, cond.where);
  ASSERT_TRUE(hover);
  const double tip = hover->rpm * std::numbers::pi / 30.0 * kDiameter / 2;
  const double area = disk_area_m2(kDiameter);
  t.leaf.profile_share = hover_profile_power_w(tip, area, 1.225, RotorProfile{}) / hover->shaft_power_w;
  t.leaf.takeoff = true;
  for (double vc : {0.0, 1.0, 2.5, 5.0}) {
    t.leaf.climb_rate_m_s = vc;
    const auto pt = flight_point<double>(t.leaf, cap, 0.0);
    ASSERT_TRUE(pt.ok) << pt.why;
    const double mine_w = pt.state.takeoff_battery_current_a * kVolts;
    if (vc == 0) {
      EXPECT_NEAR(mine_w, pt.power_w, 1e-9 * pt.power_w);
      EXPECT_NEAR(pt.state.takeoff_motor_current_a, pt.state.motor_current_a, 1e-12);
      continue;
    }
    auto climb = climb_energy(t.prop, FlightDrone{m, 4, kDiameter}, cond, 10.0, vc);
    ASSERT_TRUE(climb);
    EXPECT_NEAR(mine_w, climb->battery_power_w, 1e-9 * mine_w) << vc;
    // The motor current is the thesis's: shaft power over the pack voltage.
    EXPECT_NEAR(pt.state.takeoff_motor_current_a, 0.9 * mine_w / 4 / kVolts, 1e-9);
  }
}

// Holding position in a wind: hover power at 0 m/s, and within 2 % of flight_energy's level
// flight (Glauert with the disk tilt, profile growing as 1 + 4.65 mu^2) up to 12 m/s, never
// below it by more than the profile growth the optimiser leaves out (file comment of
// model/flight_model.hpp).
TEST(FlightBeyondHover, WindHoldTendsToHoverAndFollowsForwardFlightPower) {
  ThesisLeaf t;
  const double cap = 10000, m = t.mass_kg(cap);
  FlightConditions cond;
  cond.where = {1.225, kVolts};
  cond.drag = AirframeDrag{0.2, 0.8};
  // The profile share of the rotor's own rpm, as the problem gives it (bnb::Problem::profile_share).
  auto hover = t.prop.power_at(9.81 * m / 4, cond.where);
  ASSERT_TRUE(hover);
  const double tip = hover->rpm * std::numbers::pi / 30.0 * kDiameter / 2;
  t.leaf.profile_share =
      hover_profile_power_w(tip, disk_area_m2(kDiameter), 1.225, RotorProfile{}) / hover->shaft_power_w;
  t.leaf.wind = true;
  const auto calm = flight_point<double>(t.leaf, cap, 0.0);
  ASSERT_TRUE(calm.ok);
  for (double v : {1e-6, 3.0, 6.0, 9.0, 12.0}) {
    t.leaf.wind_m_s = v;
    t.leaf.wind_drag_n = airframe_drag_n(cond.drag, 1.225, v);
    const auto pt = flight_point<double>(t.leaf, cap, 0.0);
    ASSERT_TRUE(pt.ok) << pt.why;
    // Thesis battery: t = DoD C V / P, so the wind power is DoD C V / t.
    const double wind_w = t.leaf.depth_of_discharge * cap * 1e-3 * kVolts * 3600.0 / pt.state.wind_flight_time_s;
    auto full = level_flight_power(t.prop, FlightDrone{m, 4, kDiameter}, cond, v);
    ASSERT_TRUE(full);
    if (v < 1e-3) {
      EXPECT_NEAR(wind_w, calm.power_w, 1e-5 * calm.power_w);
      EXPECT_NEAR(pt.state.wind_flight_time_s, calm.state.flight_time_s, 1e-5 * calm.state.flight_time_s);
      continue;
    }
    EXPECT_NEAR(wind_w / full->battery_power_w, 1.0, 0.02)
        << v << " m/s: " << wind_w << " W against " << full->battery_power_w;
  }
}

// The state's new fields rise with the mass (what optimistic_point's lightest corner needs), and
// the optimistic point over a capacity box bounds every point of it.
TEST(FlightBeyondHover, BeyondHoverValuesAreMonotoneInMassAndBoundedByTheOptimisticPoint) {
  ThesisLeaf t;
  t.leaf.takeoff = true;
  t.leaf.climb_rate_m_s = 3.0;
  t.leaf.wind = true;
  t.leaf.wind_m_s = 8.0;
  t.leaf.wind_drag_n = 0.5 * 1.225 * 64 * 0.16;
  t.leaf.props.gust_drag_n = 0.5 * 1.225 * 196 * 0.16;
  const auto best = optimistic_point(t.leaf, 4000, 20000, 0, 0);
  ASSERT_TRUE(best.ok);
  double prev_motor = 0, prev_batt = 0, prev_per_ah = 1e300, prev_gust = 0;
  for (double cap = 4000; cap <= 20000; cap += 1000) {
    const auto pt = flight_point<double>(t.leaf, cap, 0.0);
    ASSERT_TRUE(pt.ok);
    const auto& s = pt.state;
    EXPECT_GT(s.takeoff_motor_current_a, prev_motor);
    EXPECT_GT(s.takeoff_battery_current_a, prev_batt);
    EXPECT_GT(s.gust_thrust_n, prev_gust);
    EXPECT_LT(pt.wind_time_s_per_ah, prev_per_ah);
    EXPECT_GT(s.takeoff_motor_current_a, s.motor_current_a);  // a climb costs more than hover
    prev_motor = s.takeoff_motor_current_a;
    prev_batt = s.takeoff_battery_current_a;
    prev_gust = s.gust_thrust_n;
    prev_per_ah = pt.wind_time_s_per_ah;
    EXPECT_LE(best.state.takeoff_motor_current_a, s.takeoff_motor_current_a);
    EXPECT_LE(best.state.gust_thrust_n, s.gust_thrust_n);
    EXPECT_GE(best.state.wind_flight_time_s, s.wind_flight_time_s);
    EXPECT_GE(best.state.battery_burst_current_a, s.battery_burst_current_a);
  }
}

}  // namespace
}  // namespace heliodrone
