// The battery model: its limits reduce to the thesis's t = C / I, the constant-power current
// solves its quadratic, time falls with power and resistance, dt/dP is exact, the cut-off and
// the power limit are reported, and integrating legs agrees with the closed quadrature.
#include <cmath>

#include <gtest/gtest.h>

#include "physics/battery_model.hpp"

namespace heliodrone {
namespace {

BatteryModel pack12s(double ah) {
  BatteryModel b;
  b.cells_series = 12;
  b.capacity_ah = ah;
  return b;
}

TEST(BatteryModel, LipoRestingVoltageFollowsTheTable) {
  EXPECT_NEAR(lipo_cell_ocv_v(1.0), 4.173, 1e-12);
  EXPECT_NEAR(lipo_cell_ocv_v(0.5), 3.742, 1e-12);
  EXPECT_NEAR(lipo_cell_ocv_v(0.2), 3.379 + (3.462 - 3.379) / (0.231 - 0.192) * 0.008, 1e-12);
  double last = 0;
  for (int k = 0; k <= 100; ++k) {
    const double v = lipo_cell_ocv_v(k / 100.0);
    EXPECT_GT(v, last);
    last = v;
  }
}

TEST(BatteryModel, ThesisLimitIsCapacityOverCurrent) {
  const BatteryModel b = BatteryModel::thesis(12, 29.0);
  auto d = constant_power_discharge(b, 1500.0);
  ASSERT_TRUE(d) << d.error().to_string();
  const double i = 1500.0 / 44.4;
  EXPECT_NEAR(d->time_s, 29.0 / i * 3600, 1e-9 * d->time_s);
  EXPECT_NEAR(d->dtime_s_per_w, -d->time_s / 1500.0, 1e-9 * d->time_s / 1500.0);
  EXPECT_FALSE(d->stopped_by_voltage);
  EXPECT_NEAR(BatteryModel::thesis(12, 29.0, 0.8).capacity_ah, 29.0, 0);
  EXPECT_NEAR(constant_power_discharge(BatteryModel::thesis(12, 29.0, 0.8), 1500.0)->time_s, 0.8 * d->time_s, 1e-6);
}

TEST(BatteryModel, WithoutResistanceTimeIsTheChargeOverPowerTimesMeanVoltage) {
  BatteryModel b = pack12s(20.0);
  b.cell_resistance_ohm = 0;
  b.cutoff_cell_voltage_v = 0;
  auto d = constant_power_discharge(b, 1200.0);
  ASSERT_TRUE(d);
  // t = Q/P integral_{0.2}^{1} V(s) ds, V piecewise linear: exact by the trapezoid rule on the nodes.
  const double nodes[] = {0.2, 0.231, 0.308, 0.385, 0.5, 0.577, 0.692, 0.808, 0.923, 1.0};
  double integral = 0;
  for (int k = 0; k + 1 < 10; ++k) {
    integral += 0.5 * (lipo_cell_ocv_v(nodes[k]) + lipo_cell_ocv_v(nodes[k + 1])) * (nodes[k + 1] - nodes[k]);
  }
  EXPECT_NEAR(d->time_s, 20.0 * 12 * integral / 1200.0 * 3600, 1e-6 * d->time_s);
  EXPECT_NEAR(d->energy_wh, 1200.0 * d->time_s / 3600, 1e-9);
}

TEST(BatteryModel, CurrentSolvesTheConstantPowerQuadratic) {
  const BatteryModel b = pack12s(16.0);
  double v = 0;
  auto i = pack_current_a(b, 0.6, 2000.0, &v);
  ASSERT_TRUE(i);
  EXPECT_NEAR(v * *i, 2000.0, 1e-9);
  EXPECT_NEAR(v, pack_ocv_v(b, 0.6) - b.pack_resistance_ohm() * *i, 1e-12);
  // Beyond OCV^2 / (4 R): refused, not NaN.
  const double e = pack_ocv_v(b, 0.6);
  auto too_much = pack_current_a(b, 0.6, 1.01 * e * e / (4 * b.pack_resistance_ohm()));
  ASSERT_FALSE(too_much);
  EXPECT_EQ(too_much.error().code, ErrorCode::kInfeasible);
}

TEST(BatteryModel, TimeFallsWithPowerAndResistanceAndItsDerivativeIsExact) {
  BatteryModel b = pack12s(22.0);
  double last = 1e18;
  for (double p : {500.0, 1000.0, 2000.0, 4000.0}) {
    auto d = constant_power_discharge(b, p);
    ASSERT_TRUE(d);
    EXPECT_LT(d->time_s, last);
    last = d->time_s;
    const double h = 1e-3 * p;
    const double fd =
        (constant_power_discharge(b, p + h)->time_s - constant_power_discharge(b, p - h)->time_s) / (2 * h);
    EXPECT_NEAR(d->dtime_s_per_w, fd, 1e-5 * std::abs(fd)) << p;
  }
  auto r1 = constant_power_discharge(b, 2000.0);
  b.cell_resistance_ohm *= 3;
  auto r3 = constant_power_discharge(b, 2000.0);
  EXPECT_LT(r3->time_s, r1->time_s);
}

TEST(BatteryModel, CutOffVoltageEndsTheFlightFirstUnderHeavyLoadWithExactDerivative) {
  BatteryModel b = pack12s(10.0);
  b.cell_resistance_ohm = 0.02;  // a tired pack
  b.cutoff_cell_voltage_v = 3.5;
  auto d = constant_power_discharge(b, 1000.0);
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_TRUE(d->stopped_by_voltage);
  EXPECT_GT(d->end_soc, 0.2);
  EXPECT_NEAR(d->end_voltage_v, 12 * 3.5, 1e-6);
  const double h = 1.0;
  const double fd =
      (constant_power_discharge(b, 1000 + h)->time_s - constant_power_discharge(b, 1000 - h)->time_s) / (2 * h);
  EXPECT_NEAR(d->dtime_s_per_w, fd, 1e-4 * std::abs(fd));
}

// The closed-form time (the OCV is linear between table rows, so the integral of 1/I is exact)
// against a brute-force midpoint sum of Q dsoc / I(soc) on 200 000 steps, with and without the
// cut-off stopping the flight, and the stop where the loaded voltage is the cut-off.
TEST(BatteryModel, ClosedFormTimeEqualsABruteForceIntegralOfTheCurrent) {
  int stops = 0;
  for (double r_cell : {0.0, 0.003, 0.02}) {
    for (double power : {300.0, 1500.0, 3000.0}) {
      BatteryModel b = pack12s(16.0);
      b.cell_resistance_ohm = r_cell;
      b.cutoff_cell_voltage_v = 3.45;
      b.usable_depth_of_discharge = 0.85;
      auto d = constant_power_discharge(b, power);
      if (!d && r_cell == 0.02 && power > 1000) continue;  // the tired pack cannot fly that (said)
      ASSERT_TRUE(d) << d.error().to_string();
      if (d->stopped_by_voltage) ++stops;
      if (d->stopped_by_voltage) {
        double v = 0;
        ASSERT_TRUE(pack_current_a(b, d->end_soc, power, &v));
        EXPECT_NEAR(v, 12 * 3.45, 1e-9) << "r " << r_cell << " P " << power;
      }
      const int n = 200000;
      const double lo = d->end_soc, step = (1.0 - lo) / n;
      double t_h = 0;
      for (int k = 0; k < n; ++k) t_h += step / *pack_current_a(b, lo + (k + 0.5) * step, power);
      EXPECT_NEAR(d->time_s, 3600 * b.capacity_ah * t_h, 1e-8 * d->time_s) << "r " << r_cell << " P " << power;
      const double h = 1e-3 * power;
      const double fd =
          (constant_power_discharge(b, power + h)->time_s - constant_power_discharge(b, power - h)->time_s) / (2 * h);
      EXPECT_NEAR(d->dtime_s_per_w, fd, 1e-5 * std::abs(fd)) << "r " << r_cell << " P " << power;
    }
  }
  EXPECT_GE(stops, 2) << "the cut-off stop is exercised";
}

TEST(BatteryModel, LegIntegrationAgreesWithTheQuadrature) {
  const BatteryModel b = pack12s(22.0);
  auto d = constant_power_discharge(b, 1000.0);
  ASSERT_TRUE(d);
  ASSERT_FALSE(d->stopped_by_voltage);
  auto m = discharge_legs(b, {{1000.0, d->time_s}});
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_NEAR(m->end_soc, 0.2, 2e-4);
  EXPECT_NEAR(m->charge_ah, 0.8 * 22.0, 5e-3);
  EXPECT_NEAR(m->energy_wh, d->energy_wh, 1e-9);
  // Halving the step (two legs of half) changes nothing that matters.
  auto halves = discharge_legs(b, {{1000.0, d->time_s / 2}, {1000.0, d->time_s / 2}});
  // Under a load where the cut-off comes first, the legs end where the quadrature stopped.
  auto heavy = constant_power_discharge(b, 3000.0);
  ASSERT_TRUE(heavy->stopped_by_voltage);
  auto mh = discharge_legs(b, {{3000.0, heavy->time_s}});
  EXPECT_NEAR(mh->end_soc, heavy->end_soc, 2e-4);
  EXPECT_NEAR(halves->end_soc, m->end_soc, 1e-4);
  EXPECT_TRUE(m->above_cutoff);
  EXPECT_NEAR(m->peak_current_a, d->peak_current_a, 1e-3 * d->peak_current_a);
}

TEST(BatteryModel, PeukertOnlyShortensTimeAboveTheRatedCurrent) {
  BatteryModel b = pack12s(10.0);
  b.cell_resistance_ohm = 0;  // never with R (rate losses twice)
  b.cutoff_cell_voltage_v = 0;
  const double at_1c = constant_power_discharge(b, 10.0 * 3.7 * 12)->time_s;
  b.peukert_exponent = 1.05;
  const auto fast = constant_power_discharge(b, 4 * 10.0 * 3.7 * 12);
  b.peukert_exponent = 1.0;
  const auto fast_plain = constant_power_discharge(b, 4 * 10.0 * 3.7 * 12);
  EXPECT_LT(fast->time_s, fast_plain->time_s);
  EXPECT_GT(fast->time_s, 0.9 * fast_plain->time_s);  // about 4^-0.05 = 0.93
  EXPECT_GT(at_1c, 0);
}

TEST(BatteryModel, RefusesNonsense) {
  EXPECT_EQ(constant_power_discharge(pack12s(10.0), -1.0).error().code, ErrorCode::kInvalidInput);
  EXPECT_EQ(constant_power_discharge(pack12s(0.0), 100.0).error().code, ErrorCode::kInvalidInput);
}

}  // namespace
}  // namespace heliodrone

namespace heliodrone {
namespace {

TEST(BatteryModel, UsableEnergyBoundsEveryConstantPowerFlight) {
  for (double r : {0.0, 0.003, 0.01}) {
    BatteryModel b = pack12s(16.0);
    b.cell_resistance_ohm = r;
    const double e = usable_energy_upper_bound_wh(b);
    for (double p : {300.0, 1000.0, 2500.0}) {
      auto d = constant_power_discharge(b, p);
      ASSERT_TRUE(d);
      EXPECT_LE(d->time_s, 3600 * e / p * (1 + 1e-12)) << r << " " << p;
      if (r == 0.0 && !d->stopped_by_voltage) {
        EXPECT_NEAR(d->time_s, 3600 * e / p, 1e-6 * d->time_s);
      }
    }
  }
  EXPECT_NEAR(usable_energy_upper_bound_wh(BatteryModel::thesis(12, 10.0)), 10.0 * 44.4, 1e-9);
}

}  // namespace
}  // namespace heliodrone
