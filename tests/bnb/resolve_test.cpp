// Re-solving a built problem with other parameters (Problem::set_parameters) gives exactly what a
// fresh build from the catalogue gives; warm starts and cutoffs change the work, not the answer;
// --top N lists exactly enumeration's N best.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "bnb/solver.hpp"

namespace heliodrone::bnb {
namespace {

// Random numbers changed on an instance's parameters, within each key's range.
DesignParameters perturbed(const testing::RandomInstance& inst, std::mt19937_64& rng) {
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  DesignParameters p = inst.parameters();
  p.water_g *= u(0.5, 1.5);
  p.device_g *= u(0.7, 1.3);
  if (p.masses.frame_from_diameter) {
    p.masses.hub_g *= u(0.7, 1.3);
  } else {
    p.masses.frame_g *= u(0.7, 1.3);
  }
  p.physics.air_density_kg_m3 = u(0.9, 1.3);
  p.physics.figure_of_merit = u(0.5, 0.75);
  p.physics.depth_of_discharge = u(0.7, 1.0);
  p.prices.esc_usd = u(20, 90);
  p.prices.motor_usd_per_g = u(0.2, 0.8);
  for (Constraint c : {Constraint::kThrustToWeight, Constraint::kBatteryCurrent, Constraint::kMotorCurrentHover}) {
    auto& s = p.limits.setting(c);
    if (s.enabled)
      s.limit = std::clamp(s.limit * u(0.85, 1.15), constraint_def(c).limit_range.lo + 1e-9,
                           constraint_def(c).limit_range.hi);
  }
  if (p.limits.on(Constraint::kMinFlightTime)) p.limits.setting(Constraint::kMinFlightTime).limit *= u(0.8, 1.2);
  if (p.max_discharge_c) *p.max_discharge_c *= u(0.8, 1.2);
  p.capacity_max_mAh = std::max(p.capacity_min_mAh, p.capacity_max_mAh * u(0.7, 1.0));
  return p;
}

// The spec a fresh build starts from: the instance's, with the perturbed numbers written back.
DesignSpec spec_with(const testing::RandomInstance& inst, const DesignParameters& p) {
  DesignSpec s = inst.spec;
  s.objective = p.objective;
  s.payload.water_g = p.water_g;
  s.payload.device_g = p.device_g;
  s.masses = p.masses;
  s.constraints = p.limits;
  s.batteries.max_discharge_c = p.max_discharge_c;
  s.batteries.capacity_max_mAh = p.capacity_max_mAh;
  return s;
}

TEST(Resolve, SetParametersEqualsAFreshBuildOn200RandomCases) {
  std::mt19937_64 rng(2026);
  int optimal = 0, infeasible = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const auto inst = testing::random_instance(seed, 10, 4);
    auto built = testing::build_problem(inst);
    ASSERT_TRUE(built) << built.error().to_string();
    Problem& reused = *built;
    SolverOptions o;
    o.nlp = "none";
    for (int k = 0; k < 2; ++k) {
      const DesignParameters p = perturbed(inst, rng);
      ASSERT_TRUE(reused.set_parameters(p)) << inst.label;
      const DesignSpec spec = spec_with(inst, p);
      auto fresh = Problem::build(spec, design_parameters(spec, p.physics, p.prices), inst.catalog, inst.label);
      ASSERT_TRUE(fresh) << fresh.error().to_string();
      const Summary a = solve(reused, o), b = solve(*fresh, o);
      ASSERT_EQ(a.status, b.status) << inst.label << " case " << k;
      if (!a.best) {
        ++infeasible;
        continue;
      }
      ++optimal;
      EXPECT_EQ(a.best->leaf, b.best->leaf) << inst.label;
      EXPECT_EQ(a.objective, b.objective) << inst.label;
      EXPECT_EQ(a.best->capacity_mAh, b.best->capacity_mAh) << inst.label;
    }
  }
  EXPECT_GE(optimal, 100);
  EXPECT_GE(infeasible, 5);
}

TEST(Resolve, OneParameterByKeyPathChangesTheAnswerAsARebuildWould) {
  const auto inst = testing::random_instance(7, 10, 4);
  auto p = testing::build_problem(inst);
  ASSERT_TRUE(p);
  ASSERT_TRUE(p->set_parameter("design.payload.water_g", 1234));
  EXPECT_EQ(p->parameters().water_g, 1234);
  EXPECT_DOUBLE_EQ(p->payload_per_device_kg(), (inst.spec.payload.device_g + 1234) / 1000.0);
  // Full-throttle thrust of a tested combination scales with air density.
  const double before = p->pairs().front().max_thrust_n[0];
  ASSERT_TRUE(p->set_parameter("physics.air_density_kg_m3", 1.225 * 0.8));
  if (!p->pairs().front().combination_id.empty() && std::isfinite(before)) {
    EXPECT_NEAR(p->pairs().front().max_thrust_n[0], 0.8 * before, 1e-12 * before);
  }
  // Refusals name the key.
  const auto bad = p->set_parameter("physics.air_density_kg_m3", -1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("physics.air_density_kg_m3"), std::string::npos) << bad.error().message;
  const auto unknown = p->set_parameter("design.rotors", 6);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("not a parameter"), std::string::npos) << unknown.error().message;
}

TEST(Resolve, TheFlightModelsSettingsReSolveAsAFreshBuildWould) {
  // The data, motor and lipo models' numeric settings are parameters: set on a built problem
  // they give exactly what a build with them gives, under each non-thesis model (the thesis
  // propulsion with avionics watts leaves the closed form for the certified leaf solve).
  const std::vector<std::pair<std::string, double>> settings = {{"design.avionics_w", 35},
                                                                {"design.payload.electronics_w", 15},
                                                                {"design.batteries.cell_resistance_ohm", 0.006},
                                                                {"design.batteries.cutoff_cell_voltage_v", 3.45},
                                                                {"physics.max_duty", 0.9}};
  int compared = 0, moved = 0;  // moved: the setting changed the optimum (it is not ignored)
  for (const auto& m : testing::kModelChoices) {
    int feasible = 0;
    for (std::uint64_t seed = 1; seed <= 20 && feasible < 2; ++seed) {
      const auto inst = testing::with_models(testing::random_instance(seed, 4, 2), m);
      if (inst.spec.objective == DesignObjective::kMaxScreeningScore) continue;
      auto built = testing::build_problem(inst);
      ASSERT_TRUE(built) << built.error().to_string();
      SolverOptions first;
      first.nlp = "none";
      const Summary base = solve(*built, first);
      if (!base.best) continue;
      ++feasible;
      for (const auto& [path, value] : settings) {
        Problem resolved = *built;
        ASSERT_TRUE(resolved.set_parameter(path, value)) << path;
        testing::RandomInstance changed = inst;
        DesignParameters p = inst.parameters();
        ASSERT_EQ(set_parameter(p, path, value), "") << path;
        changed.spec.flight = p.flight;
        auto fresh = testing::build_problem(changed);
        ASSERT_TRUE(fresh) << fresh.error().to_string();
        ASSERT_TRUE(fresh->flight_model() == resolved.flight_model()) << path;
        SolverOptions so;
        so.nlp = "none";
        const Summary a = solve(resolved, so), b = solve(*fresh, so);
        ASSERT_EQ(to_string(a.status), std::string(to_string(b.status))) << inst.label << " " << path;
        if (!a.best) continue;
        EXPECT_EQ(a.best->leaf, b.best->leaf) << inst.label << " " << path;
        EXPECT_EQ(a.objective, b.objective) << inst.label << " " << path;
        ++compared;
        if (a.objective != base.objective) ++moved;
      }
    }
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(moved, compared / 2);
  std::printf("[ flight-model settings ] %d re-solves equal to fresh builds, %d moved the optimum\n", compared, moved);
}

TEST(Resolve, TheObjectiveAndLimitsFastPathEqualsSetParameters) {
  // Problem::set_objective_and_limits (the fronts' re-solves) against set_parameters with the same
  // objective and limits: the same answers under every model, including the changes that reach
  // the items (the cell-voltage check's masks, the 2:1 factor in the model bounds), and the same
  // refusals with the problem left as it was.
  std::mt19937_64 rng(77);
  auto u = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const DesignObjective objectives[] = {DesignObjective::kMinMass, DesignObjective::kMinCost,
                                        DesignObjective::kMaxFlightTime, DesignObjective::kMaxPayload,
                                        DesignObjective::kMaxThrustMargin};
  int compared = 0, refused = 0, toggled = 0;
  for (const auto& m : testing::kModelChoices) {
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      const auto inst = testing::with_models(testing::random_instance(seed, 6, 3), m);
      if (inst.spec.objective == DesignObjective::kMaxScreeningScore) continue;
      auto built = testing::build_problem(inst);
      ASSERT_TRUE(built) << built.error().to_string();
      Problem slow = *built, fast = *built;
      for (int k = 0; k < 4; ++k) {
        DesignParameters p = slow.parameters();
        p.objective = objectives[static_cast<std::size_t>(rng() % 5)];
        for (Constraint c : {Constraint::kThrustToWeight, Constraint::kBatteryCurrent, Constraint::kMotorCurrentHover,
                             Constraint::kMinFlightTime}) {
          auto& st = p.limits.setting(c);
          if (st.enabled)
            st.limit = std::clamp(st.limit * u(0.85, 1.15), constraint_def(c).limit_range.lo + 1e-9,
                                  constraint_def(c).limit_range.hi);
        }
        if (rng() % 3 == 0) {
          auto& cv = p.limits.setting(Constraint::kCellVoltage);
          cv.enabled = !cv.enabled;
          ++toggled;
        }
        const auto a = slow.set_parameters(p);
        const auto b = fast.set_objective_and_limits(p.objective, p.limits);
        ASSERT_EQ(static_cast<bool>(a), static_cast<bool>(b)) << inst.label << " case " << k;
        if (!a) {
          ++refused;
          EXPECT_EQ(a.error().message, b.error().message);
        }
        ASSERT_EQ(slow.parameters().objective, fast.parameters().objective);
        ASSERT_TRUE(slow.parameters().limits == fast.parameters().limits);
        SolverOptions o;
        o.nlp = "none";
        const Summary x = solve(slow, o), y = solve(fast, o);
        ASSERT_EQ(to_string(x.status), std::string(to_string(y.status))) << inst.label << " case " << k;
        if (!x.best) continue;
        EXPECT_EQ(x.best->leaf, y.best->leaf) << inst.label << " case " << k;
        EXPECT_EQ(x.objective, y.objective) << inst.label << " case " << k;
        EXPECT_EQ(x.best->capacity_mAh, y.best->capacity_mAh) << inst.label << " case " << k;
        ++compared;
      }
      // A limit out of range is refused and changes nothing.
      ConstraintLimits bad = fast.parameters().limits;
      bad.setting(Constraint::kThrustToWeight) = {true, -1.0, {}};
      const DesignObjective before = fast.parameters().objective;
      const ConstraintLimits kept = fast.parameters().limits;
      const auto r = fast.set_objective_and_limits(DesignObjective::kMinCost, bad);
      ASSERT_FALSE(r);
      EXPECT_NE(r.error().message.find("thrust"), std::string::npos) << r.error().message;
      EXPECT_EQ(fast.parameters().objective, before);
      EXPECT_TRUE(fast.parameters().limits == kept);
    }
  }
  EXPECT_GE(compared, 120);
  EXPECT_GE(toggled, 30);
  std::printf("[ fast re-solves ] %d equal to set_parameters' (%d refused alike, %d cell-voltage toggles)\n", compared,
              refused, toggled);
}

TEST(Resolve, WarmStartsAndCutoffsChangeTheWorkNotTheAnswer) {
  int compared = 0;
  for (std::uint64_t seed = 20; seed < 60; ++seed) {
    const auto inst = testing::random_instance(seed, 12, 4);
    auto p = testing::build_problem(inst);
    ASSERT_TRUE(p);
    SolverOptions o;
    o.nlp = "none";
    const Summary cold = solve(*p, o);
    if (!cold.best) continue;
    SolverOptions warm = o;
    warm.incumbents = {*cold.best};
    const Summary w = solve(*p, warm);
    ASSERT_TRUE(w.best);
    EXPECT_EQ(w.best->leaf, cold.best->leaf) << inst.label;
    EXPECT_EQ(w.objective, cold.objective);
    EXPECT_LE(w.nodes, cold.nodes) << inst.label;
    // Nothing beats the optimum: the cutoff at it leaves nothing.
    SolverOptions at = o;
    at.cutoff = cold.objective;
    const Summary c = solve(*p, at);
    EXPECT_EQ(c.status, SolveStatus::kCutoff) << inst.label;
    EXPECT_FALSE(c.best);
    // A cutoff a little worse than the optimum keeps it.
    SolverOptions loose = o;
    loose.cutoff = cold.objective + (is_maximised(p->setup().objective) ? -1 : 1) * 1e-3 * std::abs(cold.objective);
    const Summary l = solve(*p, loose);
    ASSERT_TRUE(l.best) << inst.label;
    EXPECT_EQ(l.objective, cold.objective);
    ++compared;
  }
  EXPECT_GE(compared, 20);
}

TEST(TopN, BranchAndBoundListsExactlyEnumerationsBestDesigns) {
  int compared = 0;
  for (std::uint64_t seed = 100; seed < 160; ++seed) {
    const auto inst = testing::random_instance(seed, 12, 4);
    auto p = testing::build_problem(inst);
    ASSERT_TRUE(p);
    for (int top : {3, 7}) {
      SolverOptions e;
      e.solver = SolverKind::kEnumerate;
      e.nlp = "none";
      e.top = top;
      SolverOptions b;
      b.nlp = seed % 2 ? "ipopt" : "none";
      b.enumerate_below = 4;
      b.top = top;
      const Summary truth = solve(*p, e), found = solve(*p, b);
      ASSERT_EQ(found.alternatives.size(), truth.alternatives.size()) << inst.label << " top " << top;
      for (std::size_t i = 0; i < truth.alternatives.size(); ++i) {
        EXPECT_EQ(found.alternatives[i].design.point.leaf, truth.alternatives[i].design.point.leaf)
            << inst.label << " top " << top << " #" << i;
        EXPECT_EQ(found.alternatives[i].objective, truth.alternatives[i].objective);
        EXPECT_GE(found.alternatives[i].loses_by, 0.0);
        if (i > 0) {
          EXPECT_GE(found.alternatives[i].loses_by, found.alternatives[i - 1].loses_by);
        }
      }
      if (!truth.alternatives.empty()) {
        EXPECT_EQ(found.alternatives.front().loses_by, 0.0);
        EXPECT_EQ(found.design->point.leaf, truth.alternatives.front().design.point.leaf);
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 60);
}

}  // namespace
}  // namespace heliodrone::bnb
