// The range constraint (min_range_km): each design's cruise speed is a continuous variable of
// its leaf. The speed search (model/flight_model.hpp cruise_range) is checked against a fine
// grid of speeds on the shipped catalogue's leaves under every model, and against what level
// flight must do (no drag: fastest is farthest; a headwind speeds the best cruise up); the
// leaf NLP's range row against finite differences; the certified leaf solve against a grid of
// capacities; bnb against enumeration; the report against the physics.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "bnb/leaf_nlp.hpp"
#include "bnb/leaf_solve.hpp"
#include "bnb/problem.hpp"
#include "bnb/solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "random_instances.hpp"

namespace heliodrone::bnb {
namespace {

const std::string kSource = HELIODRONE_SOURCE_DIR;

const Catalog& shipped_catalog() {
  static const Catalog catalog = *load_catalog(kSource + "/catalog");
  return catalog;
}

// thesis-40min (2.8 kg payload, 12S) for 25 min under a chosen model, with a range limit.
Problem range_problem(const std::string& propulsion, const std::string& battery, const std::string& range_km,
                      const std::string& wind_m_s, const std::string& drag_coefficient = "0.8") {
  auto f = load_formulation(kSource + "/formulations/thesis-40min.toml",
                            {{"physics.propulsion", "\"" + propulsion + "\""},
                             {"design.batteries.model", "\"" + battery + "\""},
                             {"design.batteries.capacity_step_mAh", "0"},
                             {"design.required_flight_time_min", "25"},
                             {"design.constraints.min_range_km", range_km},
                             {"design.flight.cruise_speed_max_m_s", "15"},
                             {"design.flight.wind_m_s", wind_m_s},
                             {"design.flight.frontal_area_m2", "0.2"},
                             {"design.flight.drag_coefficient", drag_coefficient}});
  if (!f) throw std::runtime_error(f.error().to_string());
  auto pb = Problem::build(*f, shipped_catalog());
  if (!pb) throw std::runtime_error(pb.error().to_string());
  return std::move(*pb);
}

// Leaves of the problem that fly (one per pair, the first ESC and battery line that fit).
std::vector<Leaf> flying_leaves(const Problem& pb, int every) {
  std::vector<Leaf> out;
  for (int a = 0; a < pb.domain_size(kPairs); a += every) {
    for (int e = 0; e < pb.domain_size(kEscs); ++e) {
      Leaf leaf;
      leaf[kPairs] = a;
      leaf[kEscs] = e;
      DesignProperties<double> props;
      if (!pb.leaf_properties(leaf, props)) continue;
      out.push_back(leaf);
      break;
    }
  }
  return out;
}

double mass_at(const DesignProperties<double>& p, double cap_mAh) {
  return p.mass_fixed_kg + p.battery_intercept_kg + p.battery_slope_kg_per_mAh * cap_mAh;
}

struct Model {
  const char* propulsion;
  const char* battery;
};
constexpr Model kModels[] = {{"thesis", "thesis"}, {"data", "lipo"}, {"motor", "lipo"}};

// No speed of a 3 000-speed grid flies farther than the search's best (the search is exact when
// the range is unimodal between its 16 grid speeds: this is that check on the shipped data).
TEST(CruiseRange, NoSpeedOfAFineGridFliesFartherThanTheSearchsBest) {
  for (const auto& m : kModels) {
    for (const char* wind : {"0", "4"}) {
      // A draggy airframe (1 m^2 flat plate), so that many best speeds lie inside the range.
      Problem pb = range_problem(m.propulsion, m.battery, "10", wind, "5");
      int leaves = 0, interior = 0;
      for (const Leaf& leaf : flying_leaves(pb, 4)) {
        DesignProperties<double> props;
        ASSERT_TRUE(pb.leaf_properties(leaf, props));
        const FlightLeaf fl = pb.flight_leaf(leaf, props, pb.setup().limits);
        for (double cap : {8000.0, 20000.0}) {
          const double mass = mass_at(props, cap);
          const auto best = cruise_range(fl, mass);
          if (!best.ok) continue;  // the model has no answer at this mass (beyond its thrust)
          ++leaves;
          const double lo = std::max(fl.cruise_speed_min_m_s, fl.headwind_m_s), hi = fl.cruise_speed_max_m_s;
          ASSERT_GE(best.speed_m_s, lo);
          ASSERT_LE(best.speed_m_s, hi);
          double grid_best = 0, grid_speed = 0;
          for (int i = 0; i <= 3000; ++i) {
            const double v = lo + (hi - lo) * i / 3000.0;
            double f = 0;
            std::string why;
            ASSERT_TRUE(detail::cruise_per_ah(fl, fl.gravity_m_s2 * mass, v, f, why)) << why;
            if (f > grid_best) {
              grid_best = f;
              grid_speed = v;
            }
          }
          EXPECT_GE(best.per_ah_m, grid_best * (1 - 1e-12))
              << m.propulsion << " leaf " << pb.describe(leaf) << " at " << cap << " mAh: grid speed " << grid_speed
              << " flies " << grid_best << " m/Ah, the search's " << best.speed_m_s << " " << best.per_ah_m;
          if (best.speed_m_s < hi - 1e-6) ++interior;
        }
      }
      std::printf("[ %s, wind %s ] %d leaf masses, %d with the best speed inside the range\n", m.propulsion, wind,
                  leaves, interior);
      EXPECT_GE(leaves, 20) << m.propulsion;
      EXPECT_GE(interior, 5) << m.propulsion << ": every best speed at the top of the range proves little";
    }
  }
}

// Level flight by hand at one speed under the thesis models (momentum power with the figure of
// merit, the thesis battery): D = 0.5 rho V^2 C_D S, T_w = sqrt(W^2 + D^2) / n, v_h = sqrt(T_w /
// (2 rho A)), P = n P_r(T_w) ((1 - phi) y(V / v_h) + phi) + D V / eta, per Ah DoD V_pack 3600 / P
// for (V - w) metres a second.
TEST(CruiseRange, LevelFlightPowerAndDistanceByHand) {
  Problem pb = range_problem("thesis", "thesis", "10", "3");
  const Leaf leaf = flying_leaves(pb, 1).front();
  DesignProperties<double> props;
  ASSERT_TRUE(pb.leaf_properties(leaf, props));
  const FlightLeaf fl = pb.flight_leaf(leaf, props, pb.setup().limits);
  const double mass = mass_at(props, 15000), v = 11.0, rho = 1.225, w = 3.0;
  const double d = 0.5 * rho * v * v * 0.8 * 0.2;
  const double weight = 9.81 * mass;
  const double tw = std::sqrt(weight * weight + d * d) / props.rotors;
  auto hover = fl.propulsion->power_curve_at(tw, {rho, 0.0});
  ASSERT_TRUE(hover);
  const double vh = std::sqrt(tw / (2 * rho * props.disk_area_m2));
  const double r2 = (v / vh) * (v / vh);
  const double y = std::sqrt((std::sqrt(r2 * r2 + 4) - r2) / 2);
  const double phi = fl.profile_share;
  const double power = props.rotors * hover->battery_power_w * ((1 - phi) * y + phi) + d * v / 0.9;
  EXPECT_DOUBLE_EQ(fl.depth_of_discharge, 1.0);  // thesis-40min: the whole capacity usable
  EXPECT_DOUBLE_EQ(fl.drive_efficiency, 0.9);
  const double per_ah = (v - w) * props.voltage_v * 3600 / power;
  double f = 0;
  std::string why;
  ASSERT_TRUE(detail::cruise_per_ah(fl, weight, v, f, why)) << why;
  EXPECT_NEAR(f, per_ah, 1e-9 * per_ah);
}

// What level flight must do: without airframe drag the induced power only falls with speed, so
// the fastest cruise goes farthest; with drag a headwind moves the best-range speed up (and
// shortens the range), and a headwind as fast as the fastest cruise leaves no range at all.
TEST(CruiseRange, BestSpeedMovesAsLevelFlightSays) {
  for (const auto& m : kModels) {
    Problem calm = range_problem(m.propulsion, m.battery, "10", "0", "1e-9");
    Problem drag0 = range_problem(m.propulsion, m.battery, "10", "0", "5");
    Problem drag4 = range_problem(m.propulsion, m.battery, "10", "4", "5");
    Problem drag15 = range_problem(m.propulsion, m.battery, "10", "15", "5");
    int checked = 0;
    for (const Leaf& leaf : flying_leaves(calm, 5)) {
      DesignProperties<double> props;
      ASSERT_TRUE(calm.leaf_properties(leaf, props));
      const double mass = mass_at(props, 12000);
      const auto no_drag = cruise_range(calm.flight_leaf(leaf, props, calm.setup().limits), mass);
      const auto still = cruise_range(drag0.flight_leaf(leaf, props, drag0.setup().limits), mass);
      const auto head = cruise_range(drag4.flight_leaf(leaf, props, drag4.setup().limits), mass);
      const auto held = cruise_range(drag15.flight_leaf(leaf, props, drag15.setup().limits), mass);
      if (!no_drag.ok || !still.ok || !head.ok || !held.ok) continue;
      ++checked;
      EXPECT_DOUBLE_EQ(no_drag.speed_m_s, 15.0) << m.propulsion;
      EXPECT_GE(head.speed_m_s, still.speed_m_s - 1e-6) << m.propulsion;
      EXPECT_LT(head.per_ah_m, still.per_ah_m) << m.propulsion;
      EXPECT_EQ(held.per_ah_m, 0.0) << m.propulsion;
    }
    EXPECT_GE(checked, 10) << m.propulsion;
  }
}

// The leaf NLP chooses the cruise speed with the capacity: its range row's derivatives in both
// (dual numbers through the propulsion and battery models) match central differences.
TEST(CruiseRange, LeafNlpRangeRowDerivativesMatchFiniteDifferences) {
  for (const auto& m : {kModels[1], kModels[2]}) {
    Problem pb = range_problem(m.propulsion, m.battery, "20", "2");
    int checked = 0;
    for (const Leaf& leaf : flying_leaves(pb, 31)) {
      DesignProperties<double> props;
      ASSERT_TRUE(pb.leaf_properties(leaf, props));
      const FlightLeaf fl = pb.flight_leaf(leaf, props, pb.setup().limits);
      SolveSetup setup = pb.leaf_setup(leaf);
      FlightLeafNlp nlp(fl, setup, setup.capacity_min_mAh, std::min(setup.capacity_max_mAh, 40000.0));
      const int iv = nlp.speed_index();
      ASSERT_EQ(iv, 1);
      int row = -1;
      for (int i = 0; i < nlp.num_constraints(); ++i) {
        if (nlp.row_constraint(i) == Constraint::kMinRange) row = i;
      }
      ASSERT_GE(row, 0);
      const int n = nlp.num_variables(), rows = nlp.num_constraints();
      for (double cap_ah : {10.0, 18.0}) {
        for (double v : {6.0, 11.5}) {
          std::vector<double> x{cap_ah, v}, jac(static_cast<std::size_t>(n * rows)), g(static_cast<std::size_t>(rows));
          if (!nlp.constraint_jacobian(x, jac)) continue;
          ++checked;
          for (int j = 0; j < n; ++j) {
            const double h = j == 0 ? 1e-5 : 1e-5;
            auto xp = x, xm = x;
            xp[static_cast<std::size_t>(j)] += h;
            xm[static_cast<std::size_t>(j)] -= h;
            std::vector<double> gp(g.size()), gm(g.size());
            ASSERT_TRUE(nlp.constraints(xp, gp));
            ASSERT_TRUE(nlp.constraints(xm, gm));
            const double fd = (gp[static_cast<std::size_t>(row)] - gm[static_cast<std::size_t>(row)]) / (2 * h);
            const double exact = jac[static_cast<std::size_t>(row * n + j)];
            EXPECT_NEAR(exact, fd, 1e-6 * std::max(1.0, std::abs(fd))) << m.propulsion << " d/dx" << j;
          }
        }
      }
    }
    EXPECT_GE(checked, 4) << m.propulsion;
  }
}

// The certified leaf solve with the range binding: its capacity flies the range at some speed,
// and no capacity of a fine grid below it (by more than the certified gap) does at any speed.
TEST(CruiseRange, CertifiedLeafSolveMatchesAGridOfCapacities) {
  for (const auto& m : {kModels[1], kModels[2]}) {
    Problem pb = range_problem(m.propulsion, m.battery, "30", "2");
    int binding = 0;
    for (const Leaf& leaf : flying_leaves(pb, 13)) {
      const RelaxedSolution r = pb.solve_leaf(leaf);
      if (!r.feasible) continue;
      DesignProperties<double> props;
      ASSERT_TRUE(pb.leaf_properties(leaf, props));
      const FlightLeaf fl = pb.flight_leaf(leaf, props, pb.setup().limits);
      const auto at = flight_point<double>(fl, r.capacity_mAh, 0.0);
      ASSERT_TRUE(at.ok);
      EXPECT_GE(at.state.range_m, 30000.0 * (1 - 1e-12)) << pb.describe(leaf);
      const auto hover_only = [&] {
        ConstraintLimits l = pb.setup().limits;
        l.disable(Constraint::kMinRange);
        return pb.solve_leaf(leaf, l);
      }();
      ASSERT_TRUE(hover_only.feasible);
      if (hover_only.capacity_mAh >= r.capacity_mAh * (1 - 1e-9)) continue;  // the range does not bind here
      ++binding;
      // The objective is min-mass, so the smallest feasible capacity is the optimum.
      const SolveSetup s = pb.leaf_setup(leaf);
      for (int i = 0; i < 400; ++i) {
        const double cap = s.capacity_min_mAh + (r.capacity_mAh * (1 - 3e-4) - s.capacity_min_mAh) * i / 399.0;
        const auto pt = flight_point<double>(fl, cap, 0.0);
        if (!pt.ok || !meets_all(pt, pb.setup().limits)) continue;
        ADD_FAILURE() << pb.describe(leaf) << ": " << cap << " mAh is feasible below the solve's " << r.capacity_mAh;
        break;
      }
    }
    std::printf("[ %s ] %d leaves where the range binds\n", m.propulsion, binding);
    EXPECT_GE(binding, 3) << m.propulsion;
  }
}

// Random instances with the range constraint: the branch-and-bound equals enumeration under
// each model, and every design re-checks.
TEST(CruiseRange, BranchAndBoundAgreesWithEnumeration) {
  constexpr testing::ModelChoice models[] = {
      {PropulsionKind::kMomentum, BatteryKind::kThesis, "thesis"},
      {PropulsionKind::kData, BatteryKind::kLipo, "data+lipo"},
      {PropulsionKind::kMotor, BatteryKind::kLipo, "motor+lipo"},
  };
  for (const auto& m : models) {
    int optimal = 0, refused = 0;
    for (std::uint64_t seed = 21; seed <= 50; ++seed) {
      auto inst = testing::with_models(testing::random_instance(seed, 3, 2), m);
      std::mt19937_64 rng(seed * 17 + 3);
      auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
      (void)inst.spec.constraints.enable(Constraint::kMinRange, 0.01);
      auto& b = inst.spec.flight.beyond;
      b.cruise_speed_min_m_s = uniform(0, 3);
      b.cruise_speed_max_m_s = uniform(6, 15);
      b.wind_m_s = uniform(0, 5);
      b.frontal_area_m2 = uniform(0.05, 0.4);
      b.drag_coefficient = uniform(0.4, 1.2);
      // A limit a little past what the design without it flies, so the range decides now and then.
      {
        auto first = testing::build_problem(inst);
        ASSERT_TRUE(first) << first.error().to_string();
        const Summary free = solve(*first, SolverOptions{});
        if (free.status != SolveStatus::kOptimal) continue;
        const DesignCheck c = check_design(*first, *free.best);
        ASSERT_TRUE(c.ok && c.cruise) << c.message;
        (void)inst.spec.constraints.enable(Constraint::kMinRange, c.range_km * uniform(1.0, 1.15));
      }
      auto problem = testing::build_problem(inst);
      ASSERT_TRUE(problem) << problem.error().to_string();
      const auto [truth, found] = testing::enumerate_and_branch(*problem);
      ASSERT_EQ(to_string(found.status), std::string(to_string(truth.status))) << inst.label;
      EXPECT_EQ(found.failed_nodes, 0) << inst.label;
      if (truth.status != SolveStatus::kOptimal) continue;
      ++optimal;
      EXPECT_NEAR(found.objective, truth.objective, 1e-6 * std::max(1.0, std::abs(truth.objective))) << inst.label;
      const DesignCheck check = check_design(*problem, *found.best);
      ASSERT_TRUE(check.ok) << check.message;
      EXPECT_LE(check.worst_violation, 1e-7) << inst.label;
      ASSERT_TRUE(check.cruise);
      for (const auto& row : check.constraints) {
        if (row.name == "min_range_km" && row.active) ++refused;
      }
    }
    std::printf("[ %s ] %d optimal, %d with the range active\n", m.name, optimal, refused);
    EXPECT_GE(optimal, 3) << m.name;
    EXPECT_GE(refused, 2) << m.name << ": the range never binds, so the test proves little";
  }
}

// The design report: range, best-range speed and headwind, the range re-checked from the
// design's own pack at that speed; the range binds where asked for more than the hover design
// flies, and then costs mass.
TEST(CruiseRange, DesignReportShowsTheRangeAndItsSpeed) {
  Problem loose = range_problem("data", "lipo", "5", "0");
  Problem tight = range_problem("data", "lipo", "30", "0");
  const Summary a = solve(loose, SolverOptions{});
  const Summary b = solve(tight, SolverOptions{});
  ASSERT_EQ(a.status, SolveStatus::kOptimal);
  ASSERT_EQ(b.status, SolveStatus::kOptimal);
  const DesignCheck ca = check_design(loose, *a.best), cb = check_design(tight, *b.best);
  ASSERT_TRUE(ca.ok && cb.ok);
  ASSERT_TRUE(ca.cruise && cb.cruise);
  EXPECT_GT(ca.range_km, 5.0);
  EXPECT_NEAR(cb.range_km, 30.0, 30.0 * 1e-3);
  EXPECT_GT(b.objective, a.objective);
  for (const auto* c : {&ca, &cb}) {
    EXPECT_GT(c->cruise_speed_m_s, 3.0);
    EXPECT_LE(c->cruise_speed_m_s, 15.0);
    EXPECT_EQ(c->cruise_headwind_m_s, 0.0);
  }
  bool active = false;
  for (const auto& row : cb.constraints) active = active || (row.name == "min_range_km" && row.active);
  EXPECT_TRUE(active);
}

// [design.flight] cruise settings are needed by min_range_km and refused without it or out of range.
TEST(CruiseRange, CruiseSettingsAreNeededAndChecked) {
  const std::string f = kSource + "/formulations/thesis-40min.toml";
  const std::vector<Override> drag = {{"design.flight.frontal_area_m2", "0.2"},
                                      {"design.flight.drag_coefficient", "0.8"}};
  auto with = [&](std::vector<Override> o) {
    o.insert(o.end(), drag.begin(), drag.end());
    return load_formulation(f, o);
  };
  auto no_speed = with({{"design.constraints.min_range_km", "10"}});
  ASSERT_FALSE(no_speed);
  EXPECT_NE(no_speed.error().message.find("cruise_speed_max_m_s"), std::string::npos) << no_speed.error().message;
  auto too_fast = with({{"design.constraints.min_range_km", "10"}, {"design.flight.cruise_speed_max_m_s", "20"}});
  ASSERT_FALSE(too_fast);
  EXPECT_NE(too_fast.error().to_string().find("cruise_speed_max_m_s"), std::string::npos)
      << too_fast.error().to_string();
  auto crossed = with({{"design.constraints.min_range_km", "10"},
                       {"design.flight.cruise_speed_max_m_s", "8"},
                       {"design.flight.cruise_speed_min_m_s", "9"}});
  ASSERT_FALSE(crossed);
  EXPECT_NE(crossed.error().message.find("above cruise_speed_max_m_s"), std::string::npos) << crossed.error().message;
  auto unused = load_formulation(f, {{"design.flight.cruise_speed_max_m_s", "8"}});
  ASSERT_FALSE(unused);
  EXPECT_NE(unused.error().message.find("min_range_km"), std::string::npos) << unused.error().message;
  auto no_drag =
      load_formulation(f, {{"design.constraints.min_range_km", "10"}, {"design.flight.cruise_speed_max_m_s", "8"}});
  ASSERT_FALSE(no_drag);
  EXPECT_NE(no_drag.error().message.find("frontal_area_m2"), std::string::npos) << no_drag.error().message;
  auto ok = with({{"design.constraints.min_range_km", "10"}, {"design.flight.cruise_speed_max_m_s", "8"}});
  ASSERT_TRUE(ok) << ok.error().to_string();
  EXPECT_DOUBLE_EQ(ok->design->flight.beyond.cruise_speed_min_m_s, 0.0);
  EXPECT_DOUBLE_EQ(ok->design->flight.beyond.wind_m_s, 0.0);
  bool shown = false;
  for (const auto& d : ok->defaults) shown = shown || d.path == "design.flight.cruise_speed_min_m_s";
  EXPECT_TRUE(shown) << "the minimum cruise speed the search used is listed among the defaults";
  // A parameter (a --set, a batch case) that switches the range on where the formulation gave no
  // cruise settings is refused, not run on zeros; the limit itself is a parameter.
  auto plain_f = load_formulation(f);
  ASSERT_TRUE(plain_f);
  auto plain = Problem::build(*plain_f, shipped_catalog());
  ASSERT_TRUE(plain);
  const Status set = plain->set_parameter("design.constraints.min_range_km", 10.0);
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().message.find("cruise_speed_max_m_s"), std::string::npos) << set.error().message;
  auto pb = Problem::build(*ok, shipped_catalog());
  ASSERT_TRUE(pb);
  ASSERT_TRUE(pb->set_parameter("design.constraints.min_range_km", 12.5));
  EXPECT_DOUBLE_EQ(pb->setup().limits.limit(Constraint::kMinRange), 12.5);
}

}  // namespace
}  // namespace heliodrone::bnb
