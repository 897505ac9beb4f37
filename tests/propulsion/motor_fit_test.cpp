// Fitting the motor model: on tables made by the model itself the fit gives them back; on the
// shipped catalogue, leave-one-combination-out scores meet their targets, and a left-out
// table never informs its own prediction. The data model with the motor model outside its
// table is continuous and monotone, exact under density derating for a momentum-law table, and
// its derivatives are the curve's.
#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "physics/rotor.hpp"
#include "physics/sizing.hpp"
#include "propulsion/data_propulsion.hpp"
#include "propulsion/motor_fit.hpp"
#include "propulsion/propulsion_factory.hpp"
#include "validation/table_validation.hpp"

namespace heliodrone {
namespace {

constexpr double kNPerG = 9.81 / 1000.0;
const std::string kShipped = std::string(HELIODRONE_SOURCE_DIR) + "/catalog";

// A catalogue whose tables are the motor model's own output (known R and I0, Cp = 0.03 + 0.02
// beta, Ct = 0.06 + 0.05 beta for every propeller), so the fit has an exact answer.
Catalog synthetic() {
  Catalog c;
  int id = 0;
  for (double kv : {100.0, 150.0, 250.0, 400.0}) {
    Motor m;
    m.id = fmt::format("m{}", kv);
    m.maker = "Mk";
    m.kv_rpm_per_v = kv;
    m.mass_g = 40000 / kv;
    m.resistance_ohm = 0.02 * 100 / kv;
    m.no_load_current_a = 0.5;
    c.motors.push_back(m);
  }
  for (double d : {14.0, 18.0, 22.0, 26.0, 30.0}) {
    for (double beta : {0.3, 0.36}) {
      Propeller p;
      p.id = fmt::format("p{}-{}", d, beta);
      p.maker = "Pk";
      p.diameter_in = d;
      p.pitch_in = beta * d;
      c.propellers.push_back(p);
    }
  }
  for (const auto& m : c.motors) {
    for (const auto& p : c.propellers) {
      MotorPropellerModel mp;
      mp.motor.kv_rpm_per_v = m.kv_rpm_per_v;
      mp.motor.resistance_ohm = *m.resistance_ohm;
      mp.motor.no_load_current_a = *m.no_load_current_a;
      const double beta = p.pitch_in / p.diameter_in;
      mp.propeller = {p.diameter_in * 0.0254, 0.06 + 0.05 * beta, 0.03 + 0.02 * beta};
      // Full throttle near 6000 rpm at 14 in, 2800 rpm at 30 in: a sensible voltage for the pair.
      const double volts = 6000.0 * 14.0 / p.diameter_in / m.kv_rpm_per_v;
      const double tmax = motor_max_thrust(mp, {1.225, volts}).thrust_n;
      Combination k;
      k.id = fmt::format("c{}", id++);
      k.motor_id = m.id;
      k.propeller_id = p.id;
      k.voltage_v = volts;
      k.cells = 6;
      k.max_thrust_g = tmax / kNPerG;
      for (double f : {0.2, 0.35, 0.5, 0.65, 0.8, 1.0}) {
        const auto pw = motor_rotor_power(mp, f * tmax, {1.225, volts});
        k.points.push_back({f * 100, f * tmax / kNPerG, pw.battery_power_w, std::nullopt, pw.rpm, std::nullopt});
      }
      c.combinations.push_back(k);
    }
  }
  return c;
}

TEST(MotorFit, RecoversTheModelThatMadeTheTables) {
  const Catalog c = synthetic();
  auto fit = fit_propulsion(c, {}, PropulsionFitOptions{});
  ASSERT_TRUE(fit) << fit.error().to_string();
  for (const auto& k : c.combinations) {
    auto m = fit->model_for(*c.find_motor(k.motor_id), *c.find_propeller(k.propeller_id));
    ASSERT_TRUE(m) << m.error().to_string();
    for (const auto& q : k.points) {
      if (q.throttle_pct < 30 || q.throttle_pct > 80) continue;
      const auto p = motor_rotor_power(*m, q.thrust_g * kNPerG, {1.225, k.voltage_v});
      EXPECT_NEAR(p.battery_power_w, q.power_w, 1e-6 * q.power_w) << k.id;
      EXPECT_NEAR(p.rpm, *q.rpm, 1e-6 * *q.rpm) << k.id;
    }
  }
}

TEST(MotorFit, ALeftOutTableDoesNotInformItsOwnPrediction) {
  Catalog c = synthetic();
  // A pair whose motor and propeller have no other table: no calibration effect exists for them.
  Motor lonely = c.motors[0];
  lonely.id = "lonely-motor";
  Propeller odd = c.propellers[3];
  odd.id = "odd-prop";
  c.motors.push_back(lonely);
  c.propellers.push_back(odd);
  Combination k = c.combinations[3];
  k.id = "lonely";
  k.motor_id = lonely.id;
  k.propeller_id = odd.id;
  for (auto& q : k.points) q.power_w *= 1.3;  // a table far off the model
  c.combinations.push_back(k);
  PropulsionFitOptions with, without;
  without.exclude_combinations = {"lonely"};
  auto a = fit_propulsion(c, {}, with);
  auto b = fit_propulsion(c, {}, without);
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(a->motor_effect.count("lonely-motor"));
  EXPECT_FALSE(b->motor_effect.count("lonely-motor"));
  EXPECT_FALSE(b->propeller_effect.count("odd-prop"));
  auto m = b->model_for(lonely, odd);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->power_factor, 1.0);
}

TEST(MotorFit, ShippedCatalogueMeetsThePowerTargetsLeavingOneCombinationOut) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c) << c.error().to_string();
  TableValidationOptions o;
  o.leave_motor_out = false;
  auto r = validate_tables(*c, {}, o);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->models.size(), 3u);
  const auto& thesis = r->models[0];
  const auto& data = r->models[1];
  const auto& motor = r->models[2];
  EXPECT_EQ(thesis.name, "thesis");
  EXPECT_EQ(r->points, 1268);
  // The starting point: the thesis misses by about 10 % (p90 about 20 %).
  EXPECT_NEAR(thesis.all.median_abs_power_error, 0.10, 0.01);
  EXPECT_NEAR(thesis.all.p90_abs_power_error, 0.20, 0.015);
  // The data model between table points: within 5 % of leave-one-point-out truth.
  EXPECT_LE(data.all.median_abs_power_error, 0.05);
  EXPECT_LE(data.all.p90_abs_power_error, 0.05);
  // The motor model, leave-one-combination-out: median <= 5 %, p90 <= 10 %.
  EXPECT_LE(motor.all.median_abs_power_error, 0.05);
  EXPECT_LE(motor.all.p90_abs_power_error, 0.10);
  EXPECT_EQ(motor.skipped_points, 0);
  ASSERT_TRUE(motor.all.median_abs_rpm_error.has_value());
  EXPECT_LE(*motor.all.median_abs_rpm_error, 0.03);
}

Combination momentum_table(double d_m) {
  // Power exactly T^1.5 / sqrt(2 rho A) / 0.6 at 1.225 kg/m^3.
  Combination c;
  c.id = "momentum";
  c.voltage_v = 44.4;
  c.cells = 12;
  PhysicsConstants k;
  for (double g : {2000.0, 4000.0, 6000.0, 8000.0, 10000.0}) {
    c.points.push_back(
        {g / 100, g, hover_shaft_power_w(g * kNPerG, disk_area_m2(d_m), k), std::nullopt, std::nullopt, std::nullopt});
  }
  c.max_thrust_g = 10000;
  return c;
}

TEST(DataPropulsion, DensityDeratingIsExactForAMomentumLawTable) {
  const double d = 0.7112;
  auto model = DataPropulsion::from_combination(momentum_table(d), 44.4, PhysicsConstants{});
  ASSERT_TRUE(model);
  for (double rho : {0.95, 1.1, 1.225}) {
    PhysicsConstants site;
    site.air_density_kg_m3 = rho;
    const double t = 5000 * kNPerG * rho / 1.225;
    auto p = model->power_at(t, {rho, 44.4});
    ASSERT_TRUE(p) << p.error().to_string();
    EXPECT_NEAR(p->battery_power_w, hover_shaft_power_w(t, disk_area_m2(d), site), 1e-9 * p->battery_power_w);
    EXPECT_NEAR(model->max_thrust_at({rho, 44.4})->thrust_n, 10000 * kNPerG * rho / 1.225, 1e-9);
  }
}

TEST(DataPropulsion, PowerAtHasTheCurvesDerivativesAndCountsTheEscOnce) {
  auto model = DataPropulsion::from_combination(momentum_table(0.7112), 44.4, PhysicsConstants{});
  ASSERT_TRUE(model);
  EXPECT_TRUE(model->power_includes_esc());
  for (double g : {2500.0, 4800.0, 9100.0}) {
    const double t = g * kNPerG, h = 1e-5 * t;
    auto p = model->power_at(t, {1.225, 44.4});
    const double fd = (model->power_at(t + h, {1.225, 44.4})->battery_power_w -
                       model->power_at(t - h, {1.225, 44.4})->battery_power_w) /
                      (2 * h);
    const double fd2 = (model->power_at(t + h, {1.225, 44.4})->dpower_w_per_n -
                        model->power_at(t - h, {1.225, 44.4})->dpower_w_per_n) /
                       (2 * h);
    EXPECT_NEAR(p->dpower_w_per_n, fd, 1e-6 * fd);
    EXPECT_NEAR(p->d2power_w_per_n2, fd2, 1e-4 * std::abs(fd2));
    EXPECT_TRUE(p->from_table);
  }
  // The sizing model takes table power as battery-side: no 0.9 share on it.
  HoverInput in;
  in.rotors = 4;
  in.mass_without_battery_kg = 10;
  in.battery = thesis_12s_family();
  in.capacity_mAh = 10000;
  auto r = evaluate_hover(in, *model, PhysicsConstants{});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->battery_current_a, 4 * r->rotor.current_a, 1e-12);
}

TEST(DataPropulsion, MotorModelOutsideTheTableIsContinuousAndMonotone) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c);
  auto fit = fit_propulsion(*c, {}, PropulsionFitOptions{});
  ASSERT_TRUE(fit);
  const Combination* k = c->find_combination("tmotor-u13-kv100_tmotor-g30x10.5_48v");
  ASSERT_NE(k, nullptr);
  auto m = fit->model_for(*c->find_motor(k->motor_id), *c->find_propeller(k->propeller_id));
  ASSERT_TRUE(m);
  auto d = DataPropulsion::from_combination(*k, 48.0, PhysicsConstants{});
  ASSERT_TRUE(d);
  d->set_outside_model(*m);
  const AirAndSupply w{1.225, 48.0};
  // Continuity at both ends (above the top only at a higher bus voltage: at the test voltage the
  // table's last point is full throttle).
  const AirAndSupply higher{1.225, 50.4};
  for (double end : {d->min_data_thrust_n(), d->max_data_thrust_n()}) {
    const double below = d->power_at(end * (1 - 1e-9), higher)->battery_power_w;
    const double above = d->power_at(end * (1 + 1e-9), higher)->battery_power_w;
    EXPECT_NEAR(below, above, 1e-6 * above);
  }
  EXPECT_FALSE(d->power_at(0.5 * d->min_data_thrust_n(), w)->from_table);
  double last = 0;
  const double top = d->max_thrust_at(w)->thrust_n;
  EXPECT_NEAR(top, k->max_thrust_g * kNPerG, 1e-9 * top);  // at the test voltage: the table's maximum
  for (int i = 1; i <= 400; ++i) {
    auto p = d->power_at(top * i / 400.0, w);
    ASSERT_TRUE(p) << p.error().to_string();
    EXPECT_GT(p->battery_power_w, last);
    EXPECT_GT(p->dpower_w_per_n, 0);
    last = p->battery_power_w;
  }
  EXPECT_FALSE(d->power_at(top * 1.01, w).has_value());
  // A higher bus voltage lifts the maximum as the motor model says.
  EXPECT_GT(d->max_thrust_at({1.225, 50.4})->thrust_n, top);
  EXPECT_GT(d->max_thrust_at(w)->dthrust_n_per_v, 0);
}

}  // namespace
}  // namespace heliodrone

namespace heliodrone {
namespace {

TEST(PropulsionFactory, BuildsTheMotorModelAndTheDataModelWithItOutside) {
  auto c = load_catalog(kShipped);
  ASSERT_TRUE(c);
  auto fit = fit_propulsion(*c, {}, PropulsionFitOptions{});
  ASSERT_TRUE(fit);
  const Combination* k = c->find_combination("tmotor-u13-kv100_tmotor-g30x10.5_48v");
  PropulsionRequest r;
  r.kind = PropulsionKind::kMotor;
  r.battery_voltage_v = 48;
  EXPECT_FALSE(make_propulsion(r, PhysicsConstants{}).has_value());  // needs fit, motor, propeller
  r.fit = &*fit;
  r.motor = c->find_motor(k->motor_id);
  r.propeller = c->find_propeller(k->propeller_id);
  auto m = make_propulsion(r, PhysicsConstants{});
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ((*m)->name(), "motor");
  EXPECT_TRUE((*m)->power_includes_esc());
  // Within a few per cent of the table it was calibrated on, at 60 % throttle.
  const auto& q = k->points[2];
  EXPECT_NEAR((*m)->at_thrust(q.thrust_g * kNPerG)->electrical_power_w, q.power_w, 0.08 * q.power_w);
  r.kind = PropulsionKind::kData;
  r.combination = k;
  auto d = make_propulsion(r, PhysicsConstants{});
  ASSERT_TRUE(d);
  EXPECT_FALSE((*d)->power_at(0.2 * k->points.front().thrust_g * kNPerG, {1.225, 48})->from_table);
}

}  // namespace
}  // namespace heliodrone
