// The hover sizing model against values computed by hand (docs/model.md section 1 formulas, done
// independently in a few lines of arithmetic) and its checks at their limits.
#include <cmath>

#include <gtest/gtest.h>

#include "model/constraints.hpp"

#include "core/units.hpp"
#include "physics/battery.hpp"
#include "physics/propulsion.hpp"
#include "physics/rotor.hpp"
#include "physics/sizing.hpp"

namespace heliodrone {
namespace {

constexpr double kD24 = 24 * 0.0254;
constexpr double kP77 = 7.7 * 0.0254;

TEST(Rotor, DiskAreaAndIdealAndShaftPowerMatchHandValues) {
  const PhysicsConstants c;
  const double area = disk_area_m2(kD24);
  EXPECT_NEAR(area, 0.29186350796015864, 1e-15);
  // 20 N: 20 sqrt(20 / (2 1.225 0.29186)) = 105.77 W; over M = 0.6: 176.29 W.
  EXPECT_NEAR(ideal_induced_power_w(20.0, area, c.air_density_kg_m3), 105.7723253745325, 1e-9);
  EXPECT_NEAR(hover_shaft_power_w(20.0, area, c), 176.28720895755418, 1e-9);
}

TEST(Rotor, InflowRatioSolvesItsQuadraticAndMatchesHandValue) {
  const PhysicsConstants c;
  const double theta = tip_pitch_angle_rad(kD24, kP77);
  EXPECT_NEAR(theta, 0.10177159499803987, 1e-14);
  const double lambda = inflow_ratio(theta, c);
  EXPECT_NEAR(lambda, 0.06183846853202198, 1e-14);
  const double k = c.solidity * c.lift_curve_slope_per_rad / 8;
  EXPECT_NEAR(lambda * lambda + k * lambda - k * theta, 0.0, 1e-15);
  // The same lambda is sqrt(C_T / 2) of blade-element C_T = (sigma a / 4)(theta - lambda).
  const double ct = c.solidity * c.lift_curve_slope_per_rad / 4 * (theta - lambda);
  EXPECT_NEAR(std::sqrt(ct / 2), lambda, 1e-14);
}

TEST(Rotor, RpmAndTorqueMatchHandValues) {
  PhysicsConstants c;
  const auto h = blade_element_hover(20.0, kD24, kP77, c);
  EXPECT_NEAR(h.thrust_coefficient, 0.007647992380771746, 1e-15);
  EXPECT_NEAR(h.omega_rad_s, 280.58753160856156, 1e-9);
  EXPECT_NEAR(h.rpm, 2679.4135575273604, 1e-8);
  EXPECT_NEAR(h.torque_nm, 0.5331122741301433, 1e-12);
  c.torque_model = TorqueCoefficientModel::kThesisText;
  EXPECT_NEAR(blade_element_hover(20.0, kD24, kP77, c).torque_nm, 0.37696730417120594, 1e-12);
}

TEST(Rotor, RpmGrowsWithTheSquareRootOfThrust) {
  const PhysicsConstants c;
  const double r1 = hover_omega_rad_s(10.0, kD24, kP77, c);
  const double r4 = hover_omega_rad_s(40.0, kD24, kP77, c);
  EXPECT_NEAR(r4 / r1, 2.0, 1e-12);
}

// A forward-mode dual number: instantiating the templated rotor functions with it checks both
// that they accept autodiff scalars and that their derivatives agree with finite differences.
struct Dual {
  double v = 0, d = 0;
  Dual(double value = 0, double deriv = 0) : v(value), d(deriv) {}
};
Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
Dual operator*(double a, Dual b) { return Dual(a) * b; }
Dual operator*(Dual a, double b) { return a * Dual(b); }
Dual operator/(Dual a, double b) { return a / Dual(b); }
Dual operator+(double a, Dual b) { return Dual(a) + b; }
Dual sqrt(Dual a) {
  const double s = std::sqrt(a.v);
  return {s, a.d / (2 * s)};
}
Dual atan(Dual a) { return {std::atan(a.v), a.d / (1 + a.v * a.v)}; }

template <class F>
void expect_derivative_matches_finite_difference(F f, double x, const char* what) {
  const Dual y = f(Dual(x, 1.0));
  const double h = 1e-6 * std::abs(x);
  const double fd = (f(Dual(x + h)).v - f(Dual(x - h)).v) / (2 * h);
  EXPECT_NEAR(y.d, fd, 1e-6 * std::max(1.0, std::abs(fd))) << what << " at " << x;
  EXPECT_NEAR(y.v, f(Dual(x)).v, 0) << what;
}

TEST(Rotor, TemplatedFunctionsHaveDerivativesThatMatchFiniteDifferences) {
  const PhysicsConstants c;
  const Dual thrust(35.0), diameter(kD24), pitch(kP77);
  expect_derivative_matches_finite_difference([&](Dual t) { return hover_shaft_power_w(t, disk_area_m2(diameter), c); },
                                              35.0, "power(thrust)");
  expect_derivative_matches_finite_difference([&](Dual d) { return hover_shaft_power_w(thrust, disk_area_m2(d), c); },
                                              kD24, "power(diameter)");
  expect_derivative_matches_finite_difference([&](Dual t) { return hover_omega_rad_s(t, diameter, pitch, c); }, 35.0,
                                              "omega(thrust)");
  expect_derivative_matches_finite_difference([&](Dual d) { return hover_omega_rad_s(thrust, d, pitch, c); }, kD24,
                                              "omega(diameter)");
  expect_derivative_matches_finite_difference([&](Dual p) { return hover_omega_rad_s(thrust, diameter, p, c); }, kP77,
                                              "omega(pitch)");
  expect_derivative_matches_finite_difference([&](Dual d) { return hover_torque_nm(thrust, d, pitch, c); }, kD24,
                                              "torque(diameter)");
  expect_derivative_matches_finite_difference([&](Dual p) { return hover_torque_nm(thrust, diameter, p, c); }, kP77,
                                              "torque(pitch)");
}

HoverInput hand_input() {
  HoverInput in;
  in.rotors = 4;
  in.mass_without_battery_kg = 10.0;
  in.battery.cells = 12;
  in.battery.intercept_g = 1000;
  in.battery.slope_g_per_mAh = 0.2;
  in.battery.max_discharge_c = 25;
  in.capacity_mAh = 10000;
  return in;
}

TEST(Sizing, CurrentsAndFlightTimeMatchHandValues) {
  const PhysicsConstants c;
  const MomentumPropulsion prop(kD24, kP77, 44.4, c);
  auto r = evaluate_hover(hand_input(), prop, c);
  ASSERT_TRUE(r.has_value()) << r.error().to_string();
  EXPECT_NEAR(r->battery_mass_kg, 3.0, 1e-12);
  EXPECT_NEAR(r->auw_kg, 13.0, 1e-12);
  EXPECT_NEAR(r->thrust_per_rotor_n, 31.8825, 1e-12);
  EXPECT_NEAR(r->battery_voltage_v, 44.4, 1e-12);
  EXPECT_NEAR(r->rotor.electrical_power_w, 354.81695210165964, 1e-9);
  EXPECT_NEAR(r->rotor.current_a, 7.991372795082425, 1e-11);
  EXPECT_NEAR(r->battery_current_a, 35.51721242258856, 1e-10);  // 4 x 7.99 / 0.9
  EXPECT_NEAR(r->flight_time_s, 1013.5930593782861, 1e-7);      // 10 Ah / 35.5 A
  EXPECT_NEAR(r->battery_max_current_a, 250.0, 1e-12);          // 25 C x 10 Ah
  EXPECT_FALSE(r->thrust_to_weight.has_value());
  EXPECT_TRUE(meets(Constraint::kBatteryCurrent, r->battery_current_margin, ConstraintLimits{}));
}

TEST(Sizing, DepthOfDischargeScalesFlightTime) {
  PhysicsConstants c;
  c.depth_of_discharge = 0.8;
  const MomentumPropulsion prop(kD24, kP77, 44.4, c);
  auto r = evaluate_hover(hand_input(), prop, c);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->flight_time_s, 0.8 * 1013.5930593782861, 1e-7);
}

TEST(Sizing, ThrustCheckFlipsAtTwoToOne) {
  const PhysicsConstants c;
  const double hover_n = 31.8825;
  for (double ratio : {2.0, 1.999}) {
    const MomentumPropulsion prop(kD24, kP77, 44.4, c, ratio * hover_n);
    auto r = evaluate_hover(hand_input(), prop, c);
    ASSERT_TRUE(r.has_value());
    ASSERT_TRUE(r->thrust_to_weight.has_value());
    EXPECT_NEAR(*r->thrust_to_weight, ratio, 1e-12);
    // The constraint table's default 2:1 rule.
    EXPECT_EQ(meets(Constraint::kThrustToWeight, *r->thrust_to_weight, ConstraintLimits{}), ratio >= 2.0) << ratio;
  }
}

TEST(Sizing, CurrentCheckFlipsAtOnePointFiveTimes) {
  const PhysicsConstants c;
  const MomentumPropulsion prop(kD24, kP77, 44.4, c);
  // Drawn 35.517 A from 10 Ah: a C-rating of 1.5 x 35.517 / 10 is exactly at the limit.
  const double at_limit_c = 1.5 * 35.51721242258856 / 10.0;
  for (double scale : {1.0001, 0.9999}) {
    auto in = hand_input();
    in.battery.max_discharge_c = at_limit_c * scale;
    auto r = evaluate_hover(in, prop, c);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->battery_current_margin, 1.5 * scale, 1e-9);
    // The constraint table's default 1.5x rule.
    EXPECT_EQ(meets(Constraint::kBatteryCurrent, r->battery_current_margin, ConstraintLimits{}), scale > 1) << scale;
  }
}

TEST(Sizing, FrameMassFromPropellerDiameter) {
  FrameMassModel m;
  m.kind = FrameMassModel::Kind::kFromPropellerDiameter;
  m.hub_kg = 0.5;
  m.tube_kg_per_m = 0.045;
  m.tip_clearance = 0.1;
  const double d28 = 28 * 0.0254;
  // Quad: neighbours sqrt(2) L apart must clear 1.1 D: L = 1.1 D / (2 sin 45 deg) = 0.5532 m.
  EXPECT_NEAR(arm_length_m(4, d28, 0.1), 0.55318377705786, 1e-12);
  EXPECT_NEAR(frame_mass_kg(m, 4, d28), 0.5995730798704149, 1e-12);
  // Hexa: neighbours L apart, so L = 1.1 D.
  EXPECT_NEAR(arm_length_m(6, d28, 0.1), 0.78232, 1e-12);
  m.kind = FrameMassModel::Kind::kFixed;
  m.fixed_kg = 2.5;
  EXPECT_DOUBLE_EQ(frame_mass_kg(m, 4, d28), 2.5);
}

TEST(Battery, ThesisLineAndFit) {
  const auto f = thesis_12s_family();
  EXPECT_EQ(f.cells, 12);
  EXPECT_NEAR(f.mass_g(22000), 6059.0, 1e-9);
  auto fit = fit_battery_family("x", 6, {{1000, 200, 30, 0}, {2000, 350, 25, 0}, {3000, 500, 40, 0}}, "t");
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(fit->slope_g_per_mAh, 0.15, 1e-12);
  EXPECT_NEAR(fit->intercept_g, 50, 1e-9);
  EXPECT_DOUBLE_EQ(fit->max_discharge_c, 25);
  EXPECT_FALSE(fit_battery_family("x", 6, {{1000, 200, 30, 0}}, "t").has_value());
  EXPECT_FALSE(fit->burst_discharge_c);  // no pack states a burst rating
}

// A line's burst C-rating is its packs' lowest when every pack states one (take-off checks,
// model/constraints.hpp takeoff_battery_current); one pack without leaves the line without.
TEST(Battery, BurstRatingOfAFittedLine) {
  auto all = fit_battery_family("x", 6, {{1000, 200, 30, 0, 60}, {2000, 350, 25, 0, 50}, {3000, 500, 40, 0, 80}}, "t");
  ASSERT_TRUE(all);
  ASSERT_TRUE(all->burst_discharge_c);
  EXPECT_DOUBLE_EQ(*all->burst_discharge_c, 50);
  auto some = fit_battery_family("x", 6, {{1000, 200, 30, 0, 60}, {2000, 350, 25, 0, 0}}, "t");
  ASSERT_TRUE(some);
  EXPECT_FALSE(some->burst_discharge_c);
}

}  // namespace
}  // namespace heliodrone
