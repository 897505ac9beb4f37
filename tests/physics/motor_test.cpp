// The first-order DC motor on a propeller: identities of the model (Kt Kv = 1, zero load,
// energy balance, forward/inverse round trip), monotonicity, and exact derivatives against
// finite differences.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/dual.hpp"
#include "physics/motor.hpp"
#include "propulsion/motor_propulsion.hpp"

namespace heliodrone {
namespace {

// A U13-class motor on a 30 in propeller.
MotorConstants motor() {
  MotorConstants m;
  m.kv_rpm_per_v = 100;
  m.resistance_ohm = 0.08;
  m.no_load_current_a = 0.6;
  m.no_load_current_a_per_rad_s = 0.002;
  return m;
}
PropellerCoefficients prop() { return {0.762, 0.075, 0.028}; }

TEST(Motor, TorqueConstantIsTheInverseOfTheSpeedConstant) {
  const MotorConstants m = motor();
  EXPECT_NEAR(m.kt_nm_per_a() * m.kv_rpm_per_v * std::numbers::pi / 30.0, 1.0, 1e-15);
  EXPECT_NEAR(m.kt_nm_per_a(), 0.0954929658551372, 1e-15);  // 9.549 / Kv
}

TEST(Motor, ZeroLoadDrawsTheNoLoadCurrent) {
  PropellerCoefficients p = prop();
  p.cp = 1e-15;  // no torque
  MotorConstants m = motor();
  m.no_load_current_a_per_rad_s = 0;
  const auto s = motor_point_at_thrust(20.0, 1.225, p, m);
  EXPECT_NEAR(s.motor_current_a, m.no_load_current_a, 1e-9);
  EXPECT_NEAR(s.motor_voltage_v, s.omega_rad_s * m.kt_nm_per_a() + m.no_load_current_a * m.resistance_ohm, 1e-9);
}

TEST(Motor, EnergyBalancesAtEveryPoint) {
  const MotorConstants m = motor();
  for (double t : {5.0, 40.0, 120.0}) {
    const auto s = motor_point_at_thrust(t, 1.225, prop(), m);
    const double i0 = m.no_load_current_a + m.no_load_current_a_per_rad_s * s.omega_rad_s;
    // V I = Q w + I^2 R + I0 (V - I R)
    const double rhs = s.torque_nm * s.omega_rad_s + s.motor_current_a * s.motor_current_a * m.resistance_ohm +
                       i0 * (s.motor_voltage_v - s.motor_current_a * m.resistance_ohm);
    EXPECT_NEAR(s.motor_power_w, rhs, 1e-9 * rhs);
    EXPECT_NEAR(s.shaft_power_w, s.torque_nm * s.omega_rad_s, 1e-9 * s.shaft_power_w);
  }
}

TEST(Motor, FullThrottleSpeedAndTheInverseSolveAgree) {
  const MotorConstants m = motor();
  for (double v : {20.0, 44.4, 50.4}) {
    for (double rho : {1.0, 1.225}) {
      const double t = full_throttle_thrust_n(v, rho, prop(), m);
      const auto s = motor_point_at_thrust(t, rho, prop(), m);
      EXPECT_NEAR(s.motor_voltage_v, v, 1e-9 * v);  // T -> u -> T round trip
    }
  }
  EXPECT_EQ(full_throttle_omega_rad_s(0.01, 1.225, prop(), m), 0.0);  // cannot push I0 through R
}

TEST(Motor, PowerRisesWithThrustAndFullThrottleThrustWithVoltage) {
  const MotorConstants m = motor();
  double last_p = 0, last_t = 0;
  for (int k = 1; k <= 200; ++k) {
    const auto s = motor_point_at_thrust(k * 0.75, 1.225, prop(), m);
    EXPECT_GT(s.motor_power_w, last_p);
    last_p = s.motor_power_w;
    const double t = full_throttle_thrust_n(k * 0.3, 1.225, prop(), m);
    EXPECT_GE(t, last_t);
    last_t = t;
  }
}

TEST(Motor, PropellerFigureOfMeritUsesTheRotorConvention) {
  // Ct 0.0839, Cp 0.0284 (APC 18x5.5MR static): sqrt(2/pi) 0.0839^1.5 / 0.0284 = 0.68275.
  EXPECT_NEAR(propeller_figure_of_merit(0.0839, 0.0284), 0.682755, 1e-5);
}

TEST(MotorPropulsion, DerivativesMatchFiniteDifferences) {
  MotorPropellerModel mp;
  mp.motor = motor();
  mp.propeller = prop();
  mp.power_factor = 1.07;
  const AirAndSupply w{1.1, 46.0};
  for (double t : {8.0, 30.0, 90.0}) {
    const double h = 1e-4 * t;
    const auto p = motor_rotor_power(mp, t, w);
    const auto a = motor_rotor_power(mp, t + h, w);
    const auto b = motor_rotor_power(mp, t - h, w);
    EXPECT_NEAR(p.dpower_w_per_n, (a.battery_power_w - b.battery_power_w) / (2 * h), 1e-6 * p.dpower_w_per_n);
    EXPECT_NEAR(p.d2power_w_per_n2, (a.dpower_w_per_n - b.dpower_w_per_n) / (2 * h),
                1e-5 * std::abs(p.d2power_w_per_n2));
    EXPECT_GT(p.dpower_w_per_n, 0);
    // Same value as the templated state, through the ESC and the calibration.
    const auto s = motor_point_at_thrust(t, 1.1, mp.propeller, mp.motor);
    EXPECT_NEAR(p.battery_power_w, 1.07 * s.motor_power_w / 0.95, 1e-9 * p.battery_power_w);
    // Dual numbers give the same first derivative.
    const auto d = motor_point_at_thrust(Dual<1>::variable(t, 0), Dual<1>(1.1), mp.propeller, mp.motor);
    EXPECT_NEAR(1.07 / 0.95 * d.motor_power_w.d[0], p.dpower_w_per_n, 1e-9 * p.dpower_w_per_n);
  }
  const auto m0 = motor_max_thrust(mp, w);
  const double hv = 1e-3, hr = 1e-6;
  EXPECT_NEAR(
      m0.dthrust_n_per_v,
      (motor_max_thrust(mp, {1.1, 46.0 + hv}).thrust_n - motor_max_thrust(mp, {1.1, 46.0 - hv}).thrust_n) / (2 * hv),
      1e-6 * m0.dthrust_n_per_v);
  EXPECT_NEAR(
      m0.dthrust_n_per_kg_m3,
      (motor_max_thrust(mp, {1.1 + hr, 46.0}).thrust_n - motor_max_thrust(mp, {1.1 - hr, 46.0}).thrust_n) / (2 * hr),
      1e-5 * std::abs(m0.dthrust_n_per_kg_m3));
  EXPECT_GT(m0.dthrust_n_per_v, 0);
}

TEST(MotorPropulsion, RefusesThrustBeyondFullThrottle) {
  MotorPropellerModel mp;
  mp.motor = motor();
  mp.propeller = prop();
  mp.motor_id = "m";
  mp.propeller_id = "p";
  const MotorPropulsion model(mp, 44.4);
  const double max = *model.max_thrust_n();
  EXPECT_TRUE(model.at_thrust(0.99 * max).has_value());
  auto beyond = model.at_thrust(1.01 * max);
  ASSERT_FALSE(beyond.has_value());
  EXPECT_EQ(beyond.error().code, ErrorCode::kInfeasible);
  EXPECT_TRUE(model.power_includes_esc());
}

}  // namespace
}  // namespace heliodrone
