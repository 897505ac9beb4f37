// The exact 1-D/2-D solve of a leaf or node at fixed properties (on the constraint table), the
// node NLP's derivatives, and the safety of node bounds (the optimistic corner bounds every leaf
// below a node). The hover model itself is tested in tests/physics/hover_model_test.cpp.
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "bnb/box.hpp"
#include "bnb/random_instances.hpp"
#include "bnb/relaxation_nlp.hpp"
#include "bnb/relaxed_solve.hpp"
#include "bnb/solver.hpp"
#include "physics/propulsion.hpp"
#include "physics/sizing.hpp"

namespace heliodrone::bnb {
namespace {

// Thesis Table 4.4, 40 min, 28 in: 8.863 kg without battery, 12S line, 29 000 mAh.
DesignProperties<double> thesis_28in() {
  DesignProperties<double> p;
  p.mass_fixed_kg = 8.863;
  p.rotors = 4;
  p.disk_area_m2 = disk_area_m2(28 * 0.0254);
  p.voltage_v = 44.4;
  p.battery_intercept_kg = 1.2564;
  p.battery_slope_kg_per_mAh = 0.2183e-3;
  p.battery_max_discharge_c = 25;
  return p;
}

// The eight continuous constraints of the thesis card, in this order, on with these limits.
ConstraintLimits card(const std::array<double, 8>& v) {
  const Constraint order[] = {
      Constraint::kThrustToWeight,   Constraint::kBatteryCurrent,  Constraint::kMotorCurrentHover,
      Constraint::kMotorCurrent2to1, Constraint::kEscCurrentHover, Constraint::kEscCurrent2to1,
      Constraint::kMaxAuw,           Constraint::kMinFlightTime};
  ConstraintLimits l;
  for (std::size_t i = 0; i < 8; ++i) {
    l.setting(order[i]).enabled = true;
    l.setting(order[i]).limit = v[i];
  }
  l.disable(Constraint::kCellVoltage);
  return l;
}

TEST(RelaxedSolve, ReproducesThesisTable44Row28InchAt40Minutes) {
  const PhysicsConstants c;
  SolveSetup setup;
  setup.objective = DesignObjective::kMinMass;
  for (const auto& d : constraint_table()) setup.limits.disable(d.id);
  ASSERT_EQ(setup.limits.enable(Constraint::kMinFlightTime, 40), "");
  setup.capacity_min_mAh = 1000;
  setup.capacity_max_mAh = 60000;
  setup.capacity_step_mAh = 1000;
  const auto r = relaxed_solve(thesis_28in(), setup, c);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.capacity_mAh, 29000);
  EXPECT_NEAR(r.objective, 16.450, 1e-3);
}

// The exact solve against a fine grid over capacity (and payload) with every constraint checked
// by constraint_values: never worse than the grid, never better than it by more than a step.
TEST(RelaxedSolve, ExactSolveMatchesAFineGridOnRandomProperties) {
  std::mt19937_64 rng(42);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const PhysicsConstants c;
  int feasible = 0, early_exits = 0;
  for (int trial = 0; trial < 150; ++trial) {
    DesignProperties<double> p;
    p.mass_fixed_kg = u(2, 15);
    p.rotors = std::vector<int>{4, 6, 8}[trial % 3];
    p.disk_area_m2 = disk_area_m2(u(10, 32) * 0.0254);
    p.voltage_v = 3.7 * std::vector<int>{6, 12}[trial % 2];
    p.max_thrust_per_rotor_n = u(20, 200);
    p.motor_max_current_a = u(20, 120);
    p.esc_max_current_a = u(30, 120);
    p.battery_intercept_kg = u(0, 1.3);
    p.battery_slope_kg_per_mAh = u(0.1e-3, 0.3e-3);
    p.battery_max_discharge_c = u(5, 30);
    p.cost_fixed_usd = u(500, 2000);
    p.battery_usd_per_mAh = u(0.01, 0.05);
    p.device_payload_kg = u(1, 4);
    SolveSetup setup;
    setup.objective = std::vector<DesignObjective>{DesignObjective::kMaxFlightTime, DesignObjective::kMinMass,
                                                   DesignObjective::kMaxPayload, DesignObjective::kMinCost}[trial % 4];
    setup.limits = card({u(1.5, 2.5), u(1, 2), 1.0, 1.0, 1.0, 1.0, u(8000, 40000), u(5, 40)});
    if (setup.objective == DesignObjective::kMaxFlightTime && trial % 2)
      setup.limits.disable(Constraint::kMinFlightTime);
    // The cost and payload constraints now and then (their reductions: a capacity cap, a payload floor).
    if (trial % 5 == 1) (void)setup.limits.enable(Constraint::kMaxCost, p.cost_fixed_usd + u(0, 1) * 0.05 * 40000);
    if (trial % 7 == 2) (void)setup.limits.enable(Constraint::kMinPayload, p.device_payload_kg * 1000 + u(-500, 4000));
    setup.capacity_min_mAh = u(500, 3000);
    setup.capacity_max_mAh = u(10000, 60000);
    setup.extra_payload_max_kg = setup.objective == DesignObjective::kMaxPayload ? u(1, 20) : 0;
    const auto r = relaxed_solve(p, setup, c);
    if (r.feasible) {
      // The objective is the state's at the solution, to the bit (relaxed_solve shortcuts the
      // mass and cost objectives).
      EXPECT_EQ(r.objective,
                objective_value(setup.objective, p, state_at(p, setup, c, r.capacity_mAh, r.extra_payload_kg)))
          << "trial " << trial;
      // With a threshold above the optimum's score, an early exit must bound the optimum and score
      // below the threshold; with one below it, the solve is the full one.
      const double score = to_score(setup.objective, r.objective);
      for (double above : {1e-3, 0.05, 0.3}) {
        const double threshold = score + above * std::abs(score);
        const auto q = relaxed_solve(p, setup, c, {setup.capacity_min_mAh, setup.capacity_max_mAh}, threshold);
        ASSERT_TRUE(q.feasible) << "trial " << trial;
        if (!q.bound_only) {
          EXPECT_EQ(q.objective, r.objective) << "trial " << trial;
          continue;
        }
        ++early_exits;
        EXPECT_LT(to_score(setup.objective, q.objective), threshold) << "trial " << trial;
        EXPECT_GE(to_score(setup.objective, q.objective), score) << "trial " << trial;
      }
      const auto q =
          relaxed_solve(p, setup, c, {setup.capacity_min_mAh, setup.capacity_max_mAh}, score - 1e-9 * std::abs(score));
      EXPECT_FALSE(q.bound_only) << "trial " << trial;
      EXPECT_EQ(q.objective, r.objective) << "trial " << trial;
    }
    // Grid.
    double best = -1e300;
    const int n_cap = 1500, n_pay = setup.objective == DesignObjective::kMaxPayload ? 150 : 1;
    for (int i = 0; i <= n_cap; ++i) {
      const double cap = setup.capacity_min_mAh + (setup.capacity_max_mAh - setup.capacity_min_mAh) * i / n_cap;
      for (int j = 0; j < n_pay; ++j) {
        const double pay = n_pay == 1 ? 0.0 : setup.extra_payload_max_kg * j / (n_pay - 1);
        const auto s = state_at(p, setup, c, cap, pay);
        bool ok = true;
        for (const auto& d : constraint_table()) {
          if (applies(d.id, p)) ok = ok && meets(d.id, constraint_value(d.id, p, s), setup.limits);
        }
        if (ok) best = std::max(best, to_score(setup.objective, objective_value(setup.objective, p, s)));
      }
    }
    if (best == -1e300) {
      // The grid finds nothing: the exact solve may only find a sliver narrower than a step.
      if (r.feasible) {
        const auto s = state_at(p, setup, c, r.capacity_mAh, r.extra_payload_kg);
        for (const auto& d : constraint_table()) {
          if (!applies(d.id, p) || !setup.limits.on(d.id)) continue;
          const double v = constraint_value(d.id, p, s), l = setup.limits.limit(d.id);
          const double rel = is_lower_limit(d.id) ? l - v : v - l;
          EXPECT_LE(rel, 1e-9 * std::max(1.0, std::abs(l))) << trial << " " << d.key;
        }
      }
      continue;
    }
    ++feasible;
    ASSERT_TRUE(r.feasible) << "trial " << trial;
    const double score = to_score(setup.objective, r.objective);
    EXPECT_GE(score, best - 1e-9 * std::abs(best)) << "trial " << trial;
    // No better than the grid by more than one grid step (payload) or 1 % (capacity).
    const double pay_step = n_pay > 1 ? setup.extra_payload_max_kg / (n_pay - 1) : 0.0;
    EXPECT_LE(score, best + 0.01 * std::abs(best) + pay_step) << "trial " << trial;
  }
  EXPECT_GE(feasible, 30);
  EXPECT_GE(early_exits, 20);  // min-mass and min-cost trials with thresholds well above the optimum
}

TEST(RelaxationNlp, DualDerivativesMatchFiniteDifferences) {
  const PhysicsConstants c;
  auto p = thesis_28in();
  p.max_thrust_per_rotor_n = 120;
  p.motor_max_current_a = 60;
  p.esc_max_current_a = 80;
  p.device_payload_kg = 3;
  SolveSetup setup;
  setup.objective = DesignObjective::kMaxPayload;
  setup.limits = card({2, 1.5, 1, 1, 1, 1, 30000, 40});
  setup.capacity_min_mAh = 1000;
  setup.capacity_max_mAh = 50000;
  setup.extra_payload_max_kg = 10;
  for (auto obj : {DesignObjective::kMaxPayload, DesignObjective::kMaxFlightTime}) {
    setup.objective = obj;
    RelaxationNlp nlp(p, setup, c);
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    ASSERT_EQ(m, 8);
    std::vector<double> x{21.0, 2.0};
    x.resize(static_cast<std::size_t>(n));
    std::vector<double> grad(static_cast<std::size_t>(n)), jac(static_cast<std::size_t>(n * m)),
        g0(static_cast<std::size_t>(m)), g1(g0);
    ASSERT_TRUE(nlp.objective_gradient(x, grad));
    ASSERT_TRUE(nlp.constraint_jacobian(x, jac));
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[static_cast<std::size_t>(j)]));
      auto xp = x, xm = x;
      xp[static_cast<std::size_t>(j)] += h;
      xm[static_cast<std::size_t>(j)] -= h;
      double fp = 0, fm = 0;
      ASSERT_TRUE(nlp.objective(xp, fp) && nlp.objective(xm, fm));
      EXPECT_NEAR(grad[static_cast<std::size_t>(j)], (fp - fm) / (2 * h),
                  1e-6 * std::max(1.0, std::abs(grad[static_cast<std::size_t>(j)])));
      ASSERT_TRUE(nlp.constraints(xp, g1) && nlp.constraints(xm, g0));
      for (int i = 0; i < m; ++i) {
        const double fd = (g1[static_cast<std::size_t>(i)] - g0[static_cast<std::size_t>(i)]) / (2 * h);
        EXPECT_NEAR(jac[static_cast<std::size_t>(i * n + j)], fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << nlp.constraint_name(i);
      }
    }
  }
}

// The exact Hessian of the Lagrangian (second-order duals) against central differences of the
// exact gradients, for the 1-variable and the 2-variable (max-payload) NLP, at random multipliers.
TEST(RelaxationNlp, HessianMatchesFiniteDifferencesOfTheGradients) {
  const PhysicsConstants c;
  auto p = thesis_28in();
  p.max_thrust_per_rotor_n = 120;
  p.motor_max_current_a = 60;
  p.esc_max_current_a = 80;
  p.device_payload_kg = 3;
  SolveSetup setup;
  setup.limits = card({2, 1.5, 1, 1, 1, 1, 30000, 40});
  setup.capacity_min_mAh = 1000;
  setup.capacity_max_mAh = 50000;
  setup.extra_payload_max_kg = 10;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mult(0.0, 2.0);
  for (auto obj : {DesignObjective::kMaxPayload, DesignObjective::kMaxFlightTime, DesignObjective::kMinMass}) {
    setup.objective = obj;
    RelaxationNlp nlp(p, setup, c);
    ASSERT_TRUE(nlp.has_hessian());
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    const auto un = static_cast<std::size_t>(n), um = static_cast<std::size_t>(m);
    std::vector<double> x{21.0, 2.0};
    x.resize(un);
    std::vector<double> lambda(um);
    for (auto& l : lambda) l = mult(rng);
    const double sigma = 0.7;
    std::vector<double> hess(un * (un + 1) / 2, -1.0);
    ASSERT_TRUE(nlp.lagrangian_hessian(x, sigma, lambda, hess));
    // Gradient of the Lagrangian sigma f + lambda^T g at a point.
    auto lagrangian_gradient = [&](const std::vector<double>& at) {
      std::vector<double> grad(un), jac(un * um);
      EXPECT_TRUE(nlp.objective_gradient(at, grad));
      EXPECT_TRUE(nlp.constraint_jacobian(at, jac));
      for (std::size_t j = 0; j < un; ++j) {
        grad[j] *= sigma;
        for (std::size_t i = 0; i < um; ++i) grad[j] += lambda[i] * jac[i * un + j];
      }
      return grad;
    };
    for (std::size_t j = 0; j < un; ++j) {
      const double h = 1e-5 * std::max(1.0, std::abs(x[j]));
      auto xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const auto gp = lagrangian_gradient(xp), gm = lagrangian_gradient(xm);
      for (std::size_t i = j; i < un; ++i) {  // row i >= column j: entry i (i + 1) / 2 + j
        const double fd = (gp[i] - gm[i]) / (2 * h);
        EXPECT_NEAR(hess[i * (i + 1) / 2 + j], fd, 1e-5 * std::max(1.0, std::abs(fd)))
            << to_string(obj) << " entry " << i << "," << j;
      }
    }
    // Not trivially zero: flight time and currents are curved in capacity.
    EXPECT_GT(std::abs(hess[0]), 1e-8) << to_string(obj);
  }
}

// Ipopt started at relaxed_solve's exact solution (start_near_optimum) returns that optimum, on
// random properties and setups, both NLP sizes, exact Hessian.
TEST(RelaxationNlp, IpoptFromTheExactSolutionReturnsIt) {
  const PhysicsConstants c;
  auto solver = nlp::make_ipopt_solver();
  nlp::NlpOptions options = default_node_nlp_options();
  options.start_near_optimum = true;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    auto p = thesis_28in();
    p.mass_fixed_kg *= 0.6 + 0.8 * u(rng);
    p.max_thrust_per_rotor_n = 60 + 100 * u(rng);
    p.motor_max_current_a = 30 + 60 * u(rng);
    p.device_payload_kg = 2 + 2 * u(rng);
    SolveSetup setup;
    const DesignObjective objectives[] = {DesignObjective::kMaxFlightTime, DesignObjective::kMinMass,
                                          DesignObjective::kMaxPayload};
    setup.objective = objectives[trial % 3];
    setup.limits = card({2, 1.5, 1, 1, 1, 1, 40000, 25.0});
    if (setup.objective == DesignObjective::kMaxFlightTime) setup.limits.disable(Constraint::kMinFlightTime);
    setup.capacity_min_mAh = 1000;
    setup.capacity_max_mAh = 60000;
    setup.extra_payload_max_kg = 6;
    const RelaxedSolution exact = relaxed_solve(p, setup, c);
    if (!exact.feasible) continue;
    RelaxationNlp problem(p, setup, c);
    const auto res = solver->solve(problem, problem.start_at(exact), options);
    ASSERT_EQ(res.outcome, nlp::NlpOutcome::kOptimal) << "trial " << trial << ": " << res.message;
    EXPECT_NEAR(problem.objective_in_units(res.x), exact.objective, 1e-6 * std::max(1.0, std::abs(exact.objective)))
        << "trial " << trial;
    ++solved;
  }
  EXPECT_GE(solved, 15);
}

// The safety of the bound: on random nodes (random subsets of each domain), the relaxed value at
// the optimistic corner is at least every leaf's exact value, and infeasible corners have no
// feasible leaf.
TEST(NodeBound, OptimisticCornerBoundsEveryLeafOfRandomNodes) {
  int checked = 0;
  for (std::uint64_t seed = 300; seed < 340; ++seed) {
    const auto inst = testing::random_instance(seed, 10, 4);
    auto pb = testing::build_problem(inst);
    ASSERT_TRUE(pb);
    std::mt19937_64 rng(seed);
    for (int trial = 0; trial < 20; ++trial) {
      std::array<std::vector<int>, kNumDomains> sets;
      for (int d = 0; d < kNumDomains; ++d) {
        for (int i = 0; i < pb->domain_size(static_cast<Domain>(d)); ++i) {
          if (rng() % 2) sets[static_cast<std::size_t>(d)].push_back(i);
        }
        if (sets[static_cast<std::size_t>(d)].empty() && pb->domain_size(static_cast<Domain>(d)) > 0) {
          sets[static_cast<std::size_t>(d)].push_back(
              static_cast<int>(rng() % static_cast<unsigned>(pb->domain_size(static_cast<Domain>(d)))));
        }
      }
      const Box box = combine(*pb, summarise(*pb, sets));
      const auto relaxed = box.compatible ? relaxed_solve(box, pb->constants()) : RelaxedSolution{};
      const double bound = relaxed.feasible ? to_score(pb->setup().objective, relaxed.objective) : -1e300;
      Leaf leaf;
      for (int a : sets[0])
        for (int b : sets[1])
          for (int c2 : sets[2])
            for (int d : sets[3])
              for (int e : sets[4]) {
                leaf.index = {a, b, c2, d, e};
                const auto r = pb->solve_leaf(leaf);
                if (!r.feasible) continue;
                const double score = to_score(pb->setup().objective, r.objective);
                ASSERT_TRUE(relaxed.feasible) << inst.label << ": a feasible leaf under an infeasible corner";
                EXPECT_LE(score, bound + 1e-9 * std::abs(bound)) << inst.label;
                ++checked;
              }
    }
  }
  EXPECT_GE(checked, 1000);
}

// The same under the data, motor and lipo models: the corner is solved with the node constants
// (power-law bound as a disk area, relaxation voltage, usable-energy share) and every leaf below
// it by the certified leaf solve. Each model must meet feasible leaves, or the test proves little.
TEST(NodeBound, OptimisticCornerBoundsEveryLeafUnderEveryModel) {
  for (const auto& m : testing::kModelChoices) {
    if (m.propulsion == PropulsionKind::kMomentum && m.battery == BatteryKind::kThesis) continue;  // above
    int checked = 0, nodes = 0;
    for (std::uint64_t seed = 300; seed < 312; ++seed) {
      const auto inst = testing::with_models(testing::random_instance(seed, 4, 2), m);
      auto pb = testing::build_problem(inst);
      ASSERT_TRUE(pb) << pb.error().to_string();
      ASSERT_FALSE(pb->closed_form());
      std::mt19937_64 rng(seed);
      for (int trial = 0; trial < 6; ++trial) {
        std::array<std::vector<int>, kNumDomains> sets;
        for (int d = 0; d < kNumDomains; ++d) {
          for (int i = 0; i < pb->domain_size(static_cast<Domain>(d)); ++i) {
            if (rng() % 2) sets[static_cast<std::size_t>(d)].push_back(i);
          }
          if (sets[static_cast<std::size_t>(d)].empty() && pb->domain_size(static_cast<Domain>(d)) > 0) {
            sets[static_cast<std::size_t>(d)].push_back(
                static_cast<int>(rng() % static_cast<unsigned>(pb->domain_size(static_cast<Domain>(d)))));
          }
        }
        const Box box = combine(*pb, summarise(*pb, sets));
        const auto relaxed = box.compatible ? relaxed_solve(box, pb->node_constants()) : RelaxedSolution{};
        const double bound = relaxed.feasible ? to_score(pb->setup().objective, relaxed.objective) : -1e300;
        ++nodes;
        Leaf leaf;
        for (int a : sets[0])
          for (int b : sets[1])
            for (int c2 : sets[2])
              for (int d : sets[3])
                for (int e : sets[4]) {
                  leaf.index = {a, b, c2, d, e};
                  const auto r = pb->solve_leaf(leaf);
                  if (!r.feasible) continue;
                  const double score = to_score(pb->setup().objective, r.objective);
                  ASSERT_TRUE(relaxed.feasible) << inst.label << ": a feasible leaf under an infeasible corner";
                  EXPECT_LE(score, bound + 1e-9 * std::abs(bound)) << inst.label;
                  ++checked;
                }
      }
    }
    std::printf("[ %s ] %d nodes, %d feasible leaves bounded\n", m.name, nodes, checked);
    EXPECT_GE(checked, 20) << m.name;
  }
}

}  // namespace
}  // namespace heliodrone::bnb
