// The constraint table: one entry per constraint with a unique key, defaults the thesis's, and
// for every entry the NLP row is <= 0 exactly where the value meets the limit, the closed-form
// reduction keeps exactly the capacities that meet it, and the row's derivatives are exact.
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "core/dual.hpp"
#include "model/constraints.hpp"
#include "model/objectives.hpp"

namespace heliodrone {
namespace {

DesignProperties<double> some_properties(std::mt19937_64& rng) {
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  DesignProperties<double> p;
  p.mass_fixed_kg = u(3, 12);
  p.rotors = 4;
  p.disk_area_m2 = u(0.2, 0.5);
  p.voltage_v = 44.4;
  p.max_thrust_per_rotor_n = u(40, 150);
  p.motor_max_current_a = u(10, 60);
  p.esc_max_current_a = u(20, 80);
  p.battery_intercept_kg = u(0.5, 1.3);
  p.battery_slope_kg_per_mAh = u(0.15e-3, 0.25e-3);
  p.battery_max_discharge_c = u(5, 30);
  p.device_payload_kg = u(1, 4);
  p.cost_fixed_usd = u(500, 2000);
  p.battery_usd_per_mAh = u(0.01, 0.05);
  p.gust_drag_n = u(0, 40);
  return p;
}

TEST(ConstraintTable, KeysAreUniqueAndFoundByKey) {
  std::set<std::string> keys;
  int i = 0;
  for (const auto& d : constraint_table()) {
    EXPECT_EQ(static_cast<int>(d.id), i++);
    EXPECT_TRUE(keys.insert(d.key).second) << d.key;
    EXPECT_EQ(constraint_by_key(d.key), d.id);
    EXPECT_EQ(std::string(to_string(d.id)), d.key);
    if (d.has_limit && d.default_on) {
      EXPECT_TRUE(d.limit_range.contains(d.default_limit)) << d.key;
    }
  }
  EXPECT_EQ(i, kNumConstraints);
  EXPECT_FALSE(constraint_by_key("thrust_to_weigth"));
  // The thesis's card: 2:1 thrust and 1.5x current on by default; limits off unless given.
  const ConstraintLimits l;
  EXPECT_TRUE(l.on(Constraint::kThrustToWeight));
  EXPECT_EQ(l.limit(Constraint::kThrustToWeight), 2.0);
  EXPECT_EQ(l.limit(Constraint::kBatteryCurrent), 1.5);
  EXPECT_FALSE(l.on(Constraint::kMaxAuw));
  EXPECT_FALSE(l.on(Constraint::kMaxCost));
  EXPECT_EQ(l.thrust_factor_2to1(), 2.0);
  ConstraintLimits m;
  EXPECT_NE(m.enable(Constraint::kThrustToWeight, 0.5), "");  // below the allowed range
  EXPECT_EQ(m.limit(Constraint::kThrustToWeight), 2.0);       // unchanged
}

TEST(ConstraintTable, RowSignValueAndReductionAgreeForEveryConstraint) {
  std::mt19937_64 rng(5);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const PhysicsConstants c;
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto p = some_properties(rng);
    const double cap = u(2000, 40000), pay = u(0, 3);
    const auto s = design_state<double>(p, cap, pay, c, 2.0);
    for (const auto& d : constraint_table()) {
      // The take-off and wind constraints need the flight model's state (design_state has none):
      // tests/model/flight_beyond_hover_test.cpp and tests/bnb/beyond_hover_test.cpp.
      if (!d.has_limit || !applies(d.id, p) || needs_flight_state(d.id)) continue;
      const double value = constraint_value(d.id, p, s);
      // A limit on either side of the value.
      for (double f : {0.97, 1.03}) {
        const double limit = value * f;
        ConstraintLimits l;
        for (const auto& e : constraint_table()) l.disable(e.id);
        l.setting(d.id).enabled = true;
        l.setting(d.id).limit = limit;
        const bool ok = meets(d.id, value, l);
        const double row = constraint_row(d.id, p, s, limit, ConstraintScales{});
        EXPECT_EQ(row <= 0, ok) << d.key << " value " << value << " limit " << limit;
        // The reduction at these properties keeps this state exactly when it meets the limit.
        ReducedLimits r;
        ReductionInputs in;
        const double rotor_k = std::sqrt(2.0 * c.air_density_kg_m3 * p.disk_area_m2) * c.figure_of_merit * p.voltage_v;
        in.km = std::pow(c.gravity_m_s2 / p.rotors, 1.5) / rotor_k;
        in.kc = p.rotors * in.km / c.motor_current_share;
        reduce_constraint(d.id, p, limit, in, r);
        finish_reduction(r);
        const double m = s.auw_kg;
        const bool kept = !r.infeasible && m <= r.mass_upper_kg * (1 + 1e-12) &&
                          m <= r.gamma * std::pow(cap, 2.0 / 3.0) * (1 + 1e-12) &&
                          cap <= r.capacity_upper_mAh * (1 + 1e-12) && pay >= r.payload_lower_kg - 1e-12;
        EXPECT_EQ(kept, ok) << d.key;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 5000);
}

TEST(ConstraintTable, RowDerivativesAreExact) {
  std::mt19937_64 rng(9);
  const PhysicsConstants c;
  using D = Dual<2>;
  for (int trial = 0; trial < 20; ++trial) {
    const auto pd = some_properties(rng);
    DesignProperties<D> p;
    static_cast<HoverProperties<D>&>(p) = HoverProperties<D>{pd.mass_fixed_kg,
                                                             pd.rotors,
                                                             pd.disk_area_m2,
                                                             pd.voltage_v,
                                                             pd.max_thrust_per_rotor_n,
                                                             pd.motor_max_current_a,
                                                             pd.esc_max_current_a,
                                                             pd.battery_intercept_kg,
                                                             pd.battery_slope_kg_per_mAh,
                                                             pd.battery_max_discharge_c};
    p.device_payload_kg = pd.device_payload_kg;
    p.cost_fixed_usd = pd.cost_fixed_usd;
    p.battery_usd_per_mAh = pd.battery_usd_per_mAh;
    p.gust_drag_n = pd.gust_drag_n;
    const double cap = 15000, pay = 1.0;
    const auto s = design_state<D>(p, D::variable(cap, 0), D::variable(pay, 1), c, 2.0);
    for (const auto& d : constraint_table()) {
      if (!d.has_limit || needs_flight_state(d.id)) continue;
      const double limit = 1.1;
      const D row = constraint_row<D>(d.id, p, s, limit, ConstraintScales{});
      for (int j = 0; j < 2; ++j) {
        const double h = j == 0 ? 1.0 : 1e-4;
        auto at = [&](double dc, double dp) {
          const auto sd = design_state<double>(pd, cap + dc, pay + dp, c, 2.0);
          return constraint_row<double>(d.id, pd, sd, limit, ConstraintScales{});
        };
        const double fd = j == 0 ? (at(h, 0) - at(-h, 0)) / (2 * h) : (at(0, h) - at(0, -h)) / (2 * h);
        EXPECT_NEAR(row.d[static_cast<std::size_t>(j)], fd, 1e-6 * std::max(1.0, std::abs(fd))) << d.key << " d" << j;
      }
    }
  }
}

TEST(ObjectiveTable, NamesSensesAndUnits) {
  for (const auto& o : objective_table()) {
    EXPECT_EQ(objective_by_name(o.name), o.id);
    EXPECT_EQ(std::string(to_string(o.id)), o.name);
  }
  EXPECT_TRUE(is_maximised(DesignObjective::kMaxPayload));
  EXPECT_FALSE(is_maximised(DesignObjective::kMinCost));
  EXPECT_TRUE(objective_def(DesignObjective::kMinCost).needs_flight_time);
  EXPECT_EQ(std::string(objective_def(DesignObjective::kMinCost).unit), "USD");
  EXPECT_FALSE(objective_by_name("fastest"));
}

}  // namespace
}  // namespace heliodrone
