// The branch-and-bound with the constraints of flight beyond hover (take-off currents, gust
// margin, wind flight time) stays exact: node relaxations bound every leaf below them and bnb
// equals enumeration, under the thesis, data and motor propulsion; and a design that meets the
// hover constraints is refused by the gust margin, by hand.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "bnb/box.hpp"
#include "bnb/problem.hpp"
#include "bnb/solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "random_instances.hpp"

namespace heliodrone::bnb {
namespace {

// Random limits that bind now and then: the climb, wind and gust settings of [design.flight].
testing::RandomInstance with_beyond_hover(testing::RandomInstance inst, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 31 + 7);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto& c = inst.spec.constraints;
  (void)c.enable(Constraint::kTakeoffMotorCurrent, uniform(0.5, 1.0));
  (void)c.enable(Constraint::kTakeoffEscCurrent, uniform(0.5, 1.0));
  (void)c.enable(Constraint::kTakeoffBatteryCurrent, uniform(1.0, 2.5));
  (void)c.enable(Constraint::kGustThrustMargin, uniform(1.2, 2.4));
  (void)c.enable(Constraint::kMinWindFlightTime, uniform(5, 35));
  auto& b = inst.spec.flight.beyond;
  b.climb_rate_m_s = uniform(1, 5);
  b.wind_m_s = uniform(0, 10);
  b.gust_m_s = uniform(0, 10);
  b.frontal_area_m2 = uniform(0.05, 0.4);
  b.drag_coefficient = uniform(0.4, 1.2);
  inst.label += " beyond-hover";
  return inst;
}

constexpr testing::ModelChoice kModels[] = {
    {PropulsionKind::kMomentum, BatteryKind::kThesis, "thesis"},
    {PropulsionKind::kData, BatteryKind::kLipo, "data+lipo"},
    {PropulsionKind::kMotor, BatteryKind::kLipo, "motor+lipo"},
};

TEST(NodeBound, OptimisticCornerBoundsEveryLeafWithConstraintsBeyondHover) {
  for (const auto& m : kModels) {
    int checked = 0, nodes = 0, refused = 0;
    for (std::uint64_t seed = 400; seed < 412; ++seed) {
      const auto inst = with_beyond_hover(testing::with_models(testing::random_instance(seed, 4, 2), m), seed);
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
                  if (!r.feasible) {
                    // Feasible under the hover constraints alone: the new ones did the refusing.
                    ConstraintLimits hover_only = pb->setup().limits;
                    for (const auto& def : constraint_table()) {
                      if (is_beyond_hover(def.id)) hover_only.disable(def.id);
                    }
                    if (pb->solve_leaf(leaf, hover_only).feasible) ++refused;
                    continue;
                  }
                  const double score = to_score(pb->setup().objective, r.objective);
                  ASSERT_TRUE(relaxed.feasible) << inst.label << ": a feasible leaf under an infeasible corner";
                  EXPECT_LE(score, bound + 1e-9 * std::abs(bound)) << inst.label;
                  ++checked;
                }
      }
    }
    std::printf("[ %s ] %d nodes, %d feasible leaves bounded, %d leaves refused by the new constraints\n", m.name,
                nodes, checked, refused);
    EXPECT_GE(checked, 20) << m.name;
    EXPECT_GE(refused, 5) << m.name << ": the new constraints never bind, so the test proves little";
  }
}

TEST(FlightModels, BranchAndBoundAgreesWithEnumerationWithConstraintsBeyondHover) {
  for (const auto& m : kModels) {
    int optimal = 0, infeasible = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const auto inst = with_beyond_hover(testing::with_models(testing::random_instance(seed, 4, 2), m), seed);
      auto problem = testing::build_problem(inst);
      ASSERT_TRUE(problem) << problem.error().to_string();
      const auto [truth, found] = testing::enumerate_and_branch(*problem);
      ASSERT_EQ(to_string(found.status), std::string(to_string(truth.status))) << inst.label << "\n"
                                                                               << found.full_report();
      // The node NLPs run without the take-off and wind rows (they once counted them and all failed).
      EXPECT_EQ(found.failed_nodes, 0) << inst.label;
      if (truth.status == SolveStatus::kInfeasible) {
        ++infeasible;
        continue;
      }
      ++optimal;
      EXPECT_NEAR(found.objective, truth.objective, 1e-6 * std::max(1.0, std::abs(truth.objective))) << inst.label;
      for (const Summary* s : {&truth, &found}) {
        const DesignCheck check = check_design(*problem, *s->best);
        ASSERT_TRUE(check.ok) << check.message;
        EXPECT_LE(check.worst_violation, 1e-7) << inst.label;
      }
    }
    std::printf("[ %s ] %d optimal, %d infeasible\n", m.name, optimal, infeasible);
    EXPECT_GE(optimal, 3) << m.name;
  }
}

const std::string kSource = HELIODRONE_SOURCE_DIR;

const Catalog& shipped_catalog() {
  static const Catalog catalog = *load_catalog(kSource + "/catalog");
  return catalog;
}

const ConstraintCheck* row_of(const DesignCheck& check, const char* key) {
  for (const auto& r : check.constraints) {
    if (r.name == key) return &r;
  }
  return nullptr;
}

// thesis-40min's design (12 197 g on four 26 x 8.5 in rotors, full-throttle thrust 3.094 x its
// weight) meets a thrust margin of 3 in calm air; a 15 m/s gust on 0.4 m^2 at C_D 1 refuses it:
//   D = 0.5 x 1.225 x 15^2 x 0.4 x 1.0 = 55.125 N,  W = 9.81 x 12.197 = 119.65 N,
//   needed sqrt(W^2 + D^2) = 131.74 N, available 4 x 92.56 = 370.2 N, margin 2.810 < 3.
TEST(GustMargin, AHoverFeasibleDesignIsRefusedByAFifteenMetreGust) {
  auto calm = load_formulation(kSource + "/formulations/thesis-40min.toml");
  ASSERT_TRUE(calm) << calm.error().to_string();
  auto pb0 = Problem::build(*calm, shipped_catalog());
  ASSERT_TRUE(pb0) << pb0.error().to_string();
  const Summary s0 = solve(*pb0, SolverOptions{});
  ASSERT_EQ(s0.status, SolveStatus::kOptimal);
  const DesignCheck c0 = check_design(*pb0, *s0.best);
  ASSERT_TRUE(c0.ok);
  EXPECT_NEAR(c0.auw_kg, 12.197, 5e-4);
  EXPECT_NEAR(c0.max_thrust_n / (9.81 * c0.auw_kg), 3.094, 5e-4);  // passes a calm margin of 3

  auto gusty =
      load_formulation(kSource + "/formulations/thesis-40min.toml", {{"design.constraints.gust_thrust_margin", "3"},
                                                                     {"design.flight.gust_m_s", "15"},
                                                                     {"design.flight.frontal_area_m2", "0.4"},
                                                                     {"design.flight.drag_coefficient", "1.0"}});
  ASSERT_TRUE(gusty) << gusty.error().to_string();
  auto pb = Problem::build(*gusty, shipped_catalog());
  ASSERT_TRUE(pb) << pb.error().to_string();
  EXPECT_NEAR(pb->gust_drag_n(), 55.125, 1e-9);
  const DesignCheck refused = check_design(*pb, *s0.best);
  ASSERT_TRUE(refused.ok) << refused.message;
  const ConstraintCheck* g = row_of(refused, "gust_thrust_margin");
  ASSERT_NE(g, nullptr);
  const double w = 9.81 * refused.auw_kg;
  EXPECT_NEAR(g->value, refused.max_thrust_n / std::sqrt(w * w + 55.125 * 55.125), 1e-9);
  EXPECT_NEAR(g->value, 2.810, 1e-3);
  EXPECT_GT(g->violation, 0);
  const RelaxedSolution same_leaf = pb->solve_leaf(s0.best->leaf);  // its items need more than its calm capacity
  EXPECT_TRUE(!same_leaf.feasible || same_leaf.objective > s0.objective + 1e-9);

  // The optimiser finds a heavier design that holds the gust, and says so.
  const Summary s = solve(*pb, SolverOptions{});
  ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.full_report();
  EXPECT_GT(s.objective, s0.objective);
  const DesignCheck c = check_design(*pb, *s.best);
  ASSERT_TRUE(c.ok);
  const ConstraintCheck* held = row_of(c, "gust_thrust_margin");
  ASSERT_NE(held, nullptr);
  EXPECT_GE(held->value, 3.0 - 1e-9);
  EXPECT_LE(c.worst_violation, 1e-9);
}

// [design.flight] settings are needed by the constraints that use them and refused without one.
TEST(GustMargin, FlightSettingsAreNeededByTheirConstraintsAndRefusedWithout) {
  const std::string f = kSource + "/formulations/thesis-40min.toml";
  auto missing =
      load_formulation(f, {{"design.constraints.gust_thrust_margin", "2"}, {"design.flight.gust_m_s", "10"}});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("frontal_area_m2"), std::string::npos) << missing.error().message;
  auto unused = load_formulation(f, {{"design.flight.climb_rate_m_s", "2"}});
  ASSERT_FALSE(unused);
  EXPECT_NE(unused.error().message.find("takeoff_motor_current"), std::string::npos) << unused.error().message;
  auto takeoff = load_formulation(f, {{"design.constraints.takeoff_motor_current", "1"}});
  ASSERT_FALSE(takeoff);
  EXPECT_NE(takeoff.error().message.find("climb_rate_m_s"), std::string::npos) << takeoff.error().message;
  auto wind = load_formulation(f, {{"design.constraints.min_wind_flight_time_min", "30"},
                                   {"design.flight.wind_m_s", "8"},
                                   {"design.flight.frontal_area_m2", "0.3"},
                                   {"design.flight.drag_coefficient", "0.8"}});
  ASSERT_TRUE(wind) << wind.error().to_string();
  auto pb = Problem::build(*wind, shipped_catalog());
  ASSERT_TRUE(pb);
  EXPECT_FALSE(pb->closed_form());  // the wind's flight time is the flight model's
  // A parameter that switches one on where the formulation gave no settings is refused, not run on zeros.
  auto calm = load_formulation(f);
  ASSERT_TRUE(calm);
  auto plain = Problem::build(*calm, shipped_catalog());
  ASSERT_TRUE(plain);
  const Status set = plain->set_parameter("design.constraints.gust_thrust_margin", 2.0);
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().message.find("frontal_area_m2"), std::string::npos) << set.error().message;
  const Status climb = plain->set_parameter("design.constraints.takeoff_motor_current", 1.0);
  ASSERT_FALSE(climb);
  EXPECT_NE(climb.error().message.find("climb_rate_m_s"), std::string::npos) << climb.error().message;
  EXPECT_TRUE(plain->closed_form());  // unchanged by the refused settings
}

// The take-off ESC check takes the burst rating where the catalogue states one and the
// continuous rating otherwise, and says which ESCs fell back.
TEST(TakeoffRatings, BurstWhereStatedContinuousOtherwiseAndSaid) {
  auto f =
      load_formulation(kSource + "/formulations/thesis-40min.toml", {{"design.constraints.takeoff_esc_current", "1"},
                                                                     {"design.constraints.cell_voltage", "false"},
                                                                     {"design.flight.climb_rate_m_s", "2"}});
  ASSERT_TRUE(f) << f.error().to_string();
  auto pb = Problem::build(*f, shipped_catalog());
  ASSERT_TRUE(pb) << pb.error().to_string();
  int burst = 0, fallback = 0;
  for (int e = 0; e < pb->domain_size(kEscs); ++e) {
    const auto& item = pb->escs()[static_cast<std::size_t>(e)];
    const Esc* esc = shipped_catalog().find_esc(item.id);
    ASSERT_NE(esc, nullptr);
    Leaf leaf;
    leaf[kEscs] = e;
    DesignProperties<double> props;
    if (!pb->leaf_properties(leaf, props)) continue;
    if (esc->burst_current_a) {
      EXPECT_DOUBLE_EQ(props.esc_burst_current_a, *esc->burst_current_a) << item.id;
      ++burst;
    } else {
      EXPECT_DOUBLE_EQ(props.esc_burst_current_a, esc->max_current_a) << item.id;
      ++fallback;
    }
  }
  EXPECT_GT(burst, 0);
  EXPECT_GT(fallback, 0);
  bool said = false;
  for (const auto& n : pb->notes()) said = said || n.find("state no burst_current_a") != std::string::npos;
  EXPECT_TRUE(said);
}

}  // namespace
}  // namespace heliodrone::bnb
