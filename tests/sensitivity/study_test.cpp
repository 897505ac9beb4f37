// The sensitivity study checked by re-solves: every derivative against central finite
// differences of re-solves, shadow prices against re-solves with the limit moved (and their
// signs), every range end against enumeration just inside and just outside, degenerate points
// flagged, unknown or unstudiable parameters refused.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "sensitivity/study.hpp"

namespace heliodrone::sensitivity {
namespace {

const std::string kSource = HELIODRONE_SOURCE_DIR;

const Catalog& shipped() {
  static const Catalog c = *load_catalog(kSource + "/catalog");
  return c;
}

bnb::Problem thesis_40min(const std::vector<Override>& overrides = {}) {
  auto f = load_formulation(kSource + "/formulations/thesis-40min.toml", overrides);
  if (!f) throw HeliodroneError(f.error());
  auto p = bnb::Problem::build(*f, shipped());
  if (!p) throw HeliodroneError(p.error());
  return std::move(*p);
}

SensitivityReport study(const bnb::Problem& p, std::vector<std::string> params = {}, bool ranges = false) {
  StudyOptions o;
  o.parameters = std::move(params);
  o.ranges = ranges;
  auto r = run_study(p, o);
  if (!r) throw HeliodroneError(r.error());
  return std::move(*r);
}

// The chosen leaf's continuous optimum (capacity continuous) with one parameter set.
struct Outputs {
  bool ok = false;
  double objective = 0, capacity_mAh = 0, auw_g = 0, hover_power_w = 0;
};

Outputs continuous_resolve(const bnb::Problem& base, const bnb::Leaf& leaf, const std::string& path, double value) {
  Outputs out;
  bnb::Problem p = base;
  if (!p.set_parameter(path, value)) return out;
  DesignProperties<double> props;
  if (!p.leaf_properties(leaf, props)) return out;
  bnb::SolveSetup setup = p.leaf_setup(leaf);
  setup.capacity_step_mAh = 0;
  const auto r = bnb::relaxed_solve(props, setup, p.constants());
  if (!r.feasible) return out;
  const auto s = bnb::state_at(props, setup, p.constants(), r.capacity_mAh, r.extra_payload_kg);
  out.ok = true;
  out.objective = r.objective;
  out.capacity_mAh = r.capacity_mAh;
  out.auw_g = s.auw_kg * 1000;
  out.hover_power_w = s.battery_current_a * props.voltage_v;
  return out;
}

bool allowed(const bnb::Problem& p, const std::string& path, double v) {
  DesignParameters q = p.parameters();
  return set_parameter(q, path, v).empty() && validate(q).empty();
}

// d(output)/d(parameter) by re-solves: central, or second-order one-sided at a range edge.
std::optional<Outputs> fd(const bnb::Problem& p, const bnb::Leaf& leaf, const std::string& path, double v0, double h) {
  auto at = [&](double v) { return continuous_resolve(p, leaf, path, v); };
  auto combine = [](const std::vector<std::pair<double, Outputs>>& terms, double denom) {
    Outputs d;
    d.ok = true;
    for (const auto& [c, o] : terms) {
      if (!o.ok) return Outputs{};
      d.objective += c * o.objective / denom;
      d.capacity_mAh += c * o.capacity_mAh / denom;
      d.auw_g += c * o.auw_g / denom;
      d.hover_power_w += c * o.hover_power_w / denom;
    }
    return d;
  };
  Outputs d;
  if (allowed(p, path, v0 + h) && allowed(p, path, v0 - h)) {
    d = combine({{1, at(v0 + h)}, {-1, at(v0 - h)}}, 2 * h);
  } else if (allowed(p, path, v0 - 2 * h)) {
    d = combine({{3, at(v0)}, {-4, at(v0 - h)}, {1, at(v0 - 2 * h)}}, 2 * h);
  } else {
    d = combine({{-3, at(v0)}, {4, at(v0 + h)}, {-1, at(v0 + 2 * h)}}, 2 * h);
  }
  if (!d.ok) return std::nullopt;
  return d;
}

// |a - b| within 1e-4 of b, with a floor at 1e-6 of the output's own size per unit of the
// parameter's scale (a derivative that is 0 exactly comes out 0 from both).
void expect_close(double a, double b, double output, double scale, const std::string& what) {
  EXPECT_NEAR(a, b, 1e-4 * std::abs(b) + 1e-6 * std::max(1.0, std::abs(output)) / scale) << what;
}

// Every derivative of every studied parameter against finite differences of re-solves.
int check_derivatives(const bnb::Problem& p, const SensitivityReport& r, const std::string& label) {
  int checked = 0;
  const bnb::Leaf leaf = r.design.point.leaf;
  const Outputs base = continuous_resolve(p, leaf, r.parameters.front().name, r.parameters.front().value);
  EXPECT_TRUE(base.ok) << label;
  EXPECT_NEAR(base.capacity_mAh, r.continuous_capacity_mAh, 1e-6 * base.capacity_mAh) << label;
  for (const auto& ps : r.parameters) {
    if (!ps.valid) continue;
    const auto d = fd(p, leaf, ps.name, ps.value, 1e-4 * ps.scale);
    if (!d) continue;
    const std::string what = label + " " + ps.name;
    expect_close(ps.d_objective, d->objective, base.objective, ps.scale, what + " d_objective");
    expect_close(ps.d_objective_chain, d->objective, base.objective, ps.scale, what + " d_objective (chain)");
    expect_close(ps.d_capacity_mAh, d->capacity_mAh, base.capacity_mAh, ps.scale, what + " d_capacity_mAh");
    expect_close(ps.d_auw_g, d->auw_g, base.auw_g, ps.scale, what + " d_auw_g");
    expect_close(ps.d_hover_power_w, d->hover_power_w, base.hover_power_w, ps.scale, what + " d_hover_power_w");
    if (ps.value != 0) {
      EXPECT_NEAR(ps.elasticity, ps.d_objective * ps.value / r.continuous_objective, 1e-12) << what;
    }
    ++checked;
  }
  return checked;
}

TEST(SensitivityStudy, DerivativesEqualFiniteDifferencesOfReSolvesOnTheThesisFormulations) {
  // Different constraints bind: the flight time (min-mass, min-cost), the C-rating, the thrust
  // ratio (max-flight-time), the flight time with two variables (max-payload), the capacity bound.
  const std::vector<std::vector<Override>> cases = {
      {},
      {{"design.objective", "\"min-cost\""}},
      {{"design.batteries.max_discharge_c", "1.6"}},
      {{"design.objective", "\"max-flight-time\""},
       {"design.required_flight_time_min", "1"},
       {"design.constraints.thrust_to_weight", "3.2"}},
      {{"design.objective", "\"max-payload\""}},
      {{"design.objective", "\"max-flight-time\""}, {"design.required_flight_time_min", "1"}},
  };
  int checked = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const bnb::Problem p = thesis_40min(cases[i]);
    std::vector<std::string> params = default_parameters(p);
    params.insert(params.end(),
                  {"physics.gravity_m_s2", "physics.cell_voltage_nominal_v", "design.batteries.capacity_max_mAh",
                   "physics.motor_current_share", "prices.battery_usd_per_mAh"});
    const SensitivityReport r = study(p, params);
    ASSERT_TRUE(r.validity.valid()) << i << ": " << r.validity.why;
    checked += check_derivatives(p, r, "case " + std::to_string(i));
  }
  EXPECT_GE(checked, 100);
}

TEST(SensitivityStudy, AnOwnBatteryLinesMassPerMahIsStudiedToo) {
  // thesis-40min on an own line with the thesis's 12S mass line (1256.4 g + 0.2183 g/mAh).
  std::ifstream in(kSource + "/formulations/thesis-40min.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  const std::string families = "families = [\"thesis-12s\"]";
  ASSERT_NE(body.find(families), std::string::npos);
  body.replace(body.find(families), families.size(), "families = [\"mine\"]");
  body +=
      "\n[design.batteries.lines.mine]\ncells = 12\nintercept_g = 1256.4\nslope_g_per_mAh = 0.2183\n"
      "max_discharge_c = 25\n";
  auto f = parse_formulation(body, kSource + "/formulations/own-line.toml", {});
  ASSERT_TRUE(f) << f.error().to_string();
  auto p = bnb::Problem::build(*f, shipped());
  ASSERT_TRUE(p) << p.error().to_string();
  const auto defaults = default_parameters(*p);
  const std::string slope = "design.batteries.lines.mine.slope_g_per_mAh";
  ASSERT_NE(std::find(defaults.begin(), defaults.end(), slope), defaults.end());
  const SensitivityReport r = study(*p, {slope, "design.batteries.lines.mine.intercept_g"});
  ASSERT_TRUE(r.parameters[0].valid) << r.parameters[0].why;
  EXPECT_GT(r.parameters[0].d_objective, 0);  // a heavier battery per mAh, a heavier drone
  EXPECT_EQ(check_derivatives(*p, r, "own line"), 2);
}

TEST(SensitivityStudy, DerivativesEqualFiniteDifferencesOnRandomInstances) {
  int checked = 0, studied = 0;
  for (std::uint64_t seed = 1; seed <= 40 && studied < 15; ++seed) {
    const auto inst = bnb::testing::random_instance(seed, 6, 3);
    if (inst.spec.objective == DesignObjective::kMaxScreeningScore) continue;
    auto p = bnb::testing::build_problem(inst);
    ASSERT_TRUE(p);
    StudyOptions o;
    o.ranges = false;
    auto r = run_study(*p, o);
    if (!r) continue;  // infeasible instances
    ++studied;
    if (!r->validity.valid()) continue;
    checked += check_derivatives(*p, *r, inst.label);
  }
  EXPECT_GE(studied, 10);
  EXPECT_GE(checked, 80);
}

TEST(SensitivityStudy, WithAContinuousCapacityTheDerivativeIsThatOfTheOptimumItself) {
  // Capacity step 0: the design is the continuous optimum, so d_objective is the derivative of
  // the branch-and-bound's own optimum (where the choice does not change).
  const bnb::Problem p = thesis_40min({{"design.batteries.capacity_step_mAh", "0"}});
  const SensitivityReport r = study(p,
                                    {"design.payload.water_g", "physics.air_density_kg_m3", "physics.figure_of_merit",
                                     "design.required_flight_time_min"},
                                    true);
  EXPECT_NEAR(r.objective_value, r.continuous_objective, 1e-9 * r.objective_value);
  bnb::SolverOptions so;
  so.nlp = "none";
  for (const auto& ps : r.parameters) {
    ASSERT_TRUE(ps.valid) << ps.name << ": " << ps.why;
    const double h = 1e-4 * ps.scale;
    ASSERT_LT(ps.range.low.value, ps.value - h);
    ASSERT_GT(ps.range.high.value, ps.value + h);
    double f[2];
    for (int side = 0; side < 2; ++side) {
      bnb::Problem q = p;
      ASSERT_TRUE(q.set_parameter(ps.name, ps.value + (side ? h : -h)));
      const bnb::Summary s = bnb::solve(q, so);
      ASSERT_TRUE(s.best);
      EXPECT_EQ(s.best->leaf, r.design.point.leaf) << ps.name;
      f[side] = s.objective;
    }
    expect_close(ps.d_objective, (f[1] - f[0]) / (2 * h), r.objective_value, ps.scale, ps.name);
  }
}

TEST(SensitivityStudy, ShadowPricesEqualReSolvesWithTheLimitMovedAndHaveTheStatedSigns) {
  struct Case {
    std::vector<Override> overrides;
    std::string binding;  // the constraint expected to bind the continuous optimum
    int sign;             // of its multiplier
  };
  const std::vector<Case> cases = {
      {{}, "min_flight_time_min", +1},                                         // min-mass, ">=": mass rises
      {{{"design.batteries.max_discharge_c", "1.6"}}, "battery_current", +1},  // min-mass, ">="
      {{{"design.objective", "\"max-flight-time\""},
        {"design.required_flight_time_min", "1"},
        {"design.constraints.thrust_to_weight", "3.2"}},
       "thrust_to_weight",
       -1},  // max, ">=": time falls
      {{{"design.objective", "\"max-flight-time\""},
        {"design.required_flight_time_min", "1"},
        {"design.constraints.max_auw_g", "14000"}},
       "max_auw_g",
       +1},                                                                    // max, "<=": more time
      {{{"design.objective", "\"max-payload\""}}, "min_flight_time_min", -1},  // max, ">=": less payload
  };
  for (const auto& c : cases) {
    const bnb::Problem p = thesis_40min(c.overrides);
    const SensitivityReport r = study(p, {"design.payload.water_g"});
    ASSERT_TRUE(r.validity.valid()) << c.binding << ": " << r.validity.why;
    bool found = false;
    for (const auto& cs : r.constraints) {
      if (!cs.has_limit) {
        EXPECT_FALSE(cs.multiplier) << "a switch has no shadow price";
        continue;
      }
      ASSERT_TRUE(cs.multiplier) << cs.name << ": " << cs.multiplier_note;
      const auto con = *constraint_by_key(cs.name);
      const bool requirement =
          con == Constraint::kMinFlightTime && objective_def(p.parameters().objective).needs_flight_time;
      const std::string path = requirement ? "design.required_flight_time_min" : "design.constraints." + cs.name;
      const double h = 1e-5 * std::abs(cs.limit);
      const Outputs up = continuous_resolve(p, r.design.point.leaf, path, cs.limit + h);
      const Outputs down = continuous_resolve(p, r.design.point.leaf, path, cs.limit - h);
      ASSERT_TRUE(up.ok && down.ok) << cs.name;
      const double by_resolve = (up.objective - down.objective) / (2 * h);
      EXPECT_NEAR(*cs.multiplier, by_resolve, 1e-4 * std::abs(by_resolve) + 1e-9 * std::abs(r.objective_value))
          << c.binding << " case, " << cs.name;
      if (cs.name == c.binding) {
        found = true;
        EXPECT_TRUE(cs.active_continuous);
        EXPECT_EQ(*cs.multiplier > 0 ? 1 : -1, c.sign) << cs.name << " " << *cs.multiplier;
        EXPECT_GT(std::abs(*cs.multiplier), 0);
      } else if (!cs.active_continuous) {
        EXPECT_EQ(*cs.multiplier, 0.0) << cs.name;
      }
    }
    EXPECT_TRUE(found) << c.binding;
  }
}

TEST(SensitivityStudy, EveryRangeEndHoldsAgainstEnumerationInsideAndOutside) {
  const bnb::Problem p = thesis_40min();
  const SensitivityReport r = study(p,
                                    {"design.payload.water_g", "physics.air_density_kg_m3", "physics.altitude_m",
                                     "physics.figure_of_merit", "design.constraints.thrust_to_weight",
                                     "design.constraints.esc_current_hover", "design.required_flight_time_min"},
                                    true);
  bnb::SolverOptions en;
  en.solver = bnb::SolverKind::kEnumerate;
  en.nlp = "none";
  const bnb::Leaf chosen = r.design.point.leaf;
  // The chosen design is optimal at v (ties allowed), or not (another strictly better, or it
  // cannot fly and something else can, or nothing can).
  auto chosen_optimal = [&](const std::string& path, double v, std::string* winner) {
    bnb::Problem q = p;
    EXPECT_TRUE(q.set_parameter(path, v)) << path << " = " << v;
    const bnb::Summary s = bnb::solve(q, en);
    const auto own = q.solve_leaf(chosen);
    if (winner) *winner = s.design ? s.design->label : "none";
    if (!own.feasible) return false;
    return s.best && std::abs(s.objective - own.objective) <= 1e-12 * std::abs(own.objective);
  };
  int switches = 0;
  for (const auto& ps : r.parameters) {
    EXPECT_GE(ps.range.tolerance, 0);
    for (const RangeEnd* e : {&ps.range.low, &ps.range.high}) {
      std::string winner;
      EXPECT_TRUE(chosen_optimal(ps.name, e->value, nullptr)) << ps.name << " just inside " << e->value;
      if (e->reason == RangeEnd::Reason::kSwitch || e->reason == RangeEnd::Reason::kInfeasible) {
        ++switches;
        EXPECT_LE(std::abs(e->beyond - e->value), ps.range.tolerance * (1 + 1e-9)) << ps.name;
        EXPECT_FALSE(chosen_optimal(ps.name, e->beyond, &winner)) << ps.name << " just outside " << e->beyond;
        bnb::Problem q = p;
        ASSERT_TRUE(q.set_parameter(ps.name, e->beyond));
        const auto own = q.solve_leaf(chosen);
        EXPECT_EQ(own.feasible, std::isfinite(e->chosen_objective)) << ps.name;
        if (own.feasible) {
          EXPECT_DOUBLE_EQ(own.objective, e->chosen_objective) << ps.name;
        }
        if (e->reason == RangeEnd::Reason::kSwitch) {
          ASSERT_TRUE(e->design);
          EXPECT_EQ(winner, e->design->label) << ps.name;
        } else {
          EXPECT_EQ(winner, "none") << ps.name;
        }
      }
    }
    // And not before: the chosen design wins throughout.
    for (int i = 1; i < 10; ++i) {
      const double v = ps.range.low.value + (ps.range.high.value - ps.range.low.value) * i / 10.0;
      EXPECT_TRUE(chosen_optimal(ps.name, v, nullptr)) << ps.name << " inside at " << v;
    }
    EXPECT_LE(ps.range.low.value, ps.value);
    EXPECT_GE(ps.range.high.value, ps.value);
  }
  EXPECT_GE(switches, 8);
}

// Stepped capacities: the chosen design's optimum jumps at each capacity step, and another
// design can win between two of them and give way again. Each range end is the first switch that
// stepping enumeration through the parameter finds: enumeration keeps the chosen design on a fine
// grid from the parameter's value to the end, and not at `beyond`; where the report says the
// choice wins again, enumeration agrees there.
void expect_ranges_are_first_switches(const bnb::Problem& p, const SensitivityReport& r, const std::string& label,
                                      int grid, int& ends, int& returns) {
  bnb::SolverOptions en;
  en.solver = bnb::SolverKind::kEnumerate;
  en.nlp = "none";
  const bnb::Leaf chosen = r.design.point.leaf;
  auto chosen_optimal = [&](const std::string& path, double v) {
    bnb::Problem q = p;
    if (!q.set_parameter(path, v)) return false;
    const bnb::Summary s = bnb::solve(q, en);
    const auto own = q.solve_leaf(chosen);
    if (!own.feasible || !s.best) return false;
    return to_score(q.setup().objective, own.objective) >=
           to_score(q.setup().objective, s.objective) - 1e-12 * std::abs(own.objective);
  };
  for (const auto& ps : r.parameters) {
    for (const RangeEnd* e : {&ps.range.low, &ps.range.high}) {
      if (e->reason != RangeEnd::Reason::kSwitch) continue;
      ++ends;
      const std::string what = label + " " + ps.name + " end " + std::to_string(e->value);
      for (int i = 0; i <= grid; ++i) {
        const double v = ps.value + (e->value - ps.value) * i / grid;
        ASSERT_TRUE(chosen_optimal(ps.name, v)) << what << ": enumeration finds another design first, at " << v;
      }
      EXPECT_FALSE(chosen_optimal(ps.name, e->beyond)) << what << " beyond " << e->beyond;
      if (e->returns_at) {
        ++returns;
        EXPECT_TRUE(chosen_optimal(ps.name, *e->returns_at)) << what << " returns at " << *e->returns_at;
        EXPECT_GT((*e->returns_at - e->beyond) * (e->beyond - e->value), 0) << what << ": past the exit";
      }
    }
  }
}

TEST(SensitivityStudy, RangeEndsOnStepsAreTheFirstSwitchOfSteppingEnumeration) {
  // The shipped thesis-40min (1000 mAh steps): the MN701S/26x8.5 first gives way to the P80/32x11
  // at 2874 g of water, 48.5552 min and 4045 g of frame, and wins again after each.
  const bnb::Problem p = thesis_40min();
  const SensitivityReport r =
      study(p, {"design.payload.water_g", "design.required_flight_time_min", "design.masses.frame_g"}, true);
  EXPECT_NEAR(r.parameters[0].range.high.value, 2873.87, 0.01);
  EXPECT_NEAR(r.parameters[1].range.high.value, 48.5552, 1e-4);
  EXPECT_NEAR(r.parameters[2].range.high.value, 4044.87, 0.01);
  int ends = 0, returns = 0;
  expect_ranges_are_first_switches(p, r, "thesis-40min", 400, ends, returns);
  EXPECT_GE(ends, 5);
  EXPECT_GE(returns, 3);
}

TEST(SensitivityStudy, RangeEndsOnStepsAreTheFirstSwitchOnRandomInstances) {
  int studied = 0, ends = 0, returns = 0;
  for (std::uint64_t seed = 1; seed <= 120 && studied < 12; ++seed) {
    auto inst = bnb::testing::random_instance(seed, 4, 2);
    if (inst.spec.objective == DesignObjective::kMaxScreeningScore) continue;
    inst.spec.batteries.capacity_step_mAh = 500;
    auto p = bnb::testing::build_problem(inst);
    if (!p) continue;
    StudyOptions o;
    o.ranges = true;
    o.parameters = {"design.payload.water_g", "design.masses.frame_g"};
    auto r = run_study(*p, o);
    if (!r) continue;  // infeasible instances
    ++studied;
    expect_ranges_are_first_switches(*p, *r, inst.label, 120, ends, returns);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GE(studied, 8);
  EXPECT_GE(ends, 8);
}

TEST(SensitivityStudy, ADegeneratePointIsFlaggedNotReportedAsNumbers) {
  // Continuous capacity, and the thrust-ratio limit set to the ratio the optimum flies at: the
  // thrust and flight-time rows bind together on one variable (LICQ fails).
  const bnb::Problem p0 = thesis_40min({{"design.batteries.capacity_step_mAh", "0"}});
  const SensitivityReport r0 = study(p0, {"design.payload.water_g"});
  double ratio = 0;
  for (const auto& c : r0.design.check.constraints) {
    if (c.name == "thrust_to_weight") ratio = c.value;
  }
  ASSERT_GT(ratio, 2);
  bnb::Problem p = p0;
  ASSERT_TRUE(p.set_parameter("design.constraints.thrust_to_weight", ratio * (1 - 1e-12)));
  const SensitivityReport r = study(p, {"design.payload.water_g", "design.constraints.thrust_to_weight"});
  EXPECT_EQ(r.design.point.leaf, r0.design.point.leaf);
  EXPECT_FALSE(r.validity.valid());
  EXPECT_FALSE(r.validity.licq);
  EXPECT_NE(r.validity.why.find("LICQ"), std::string::npos) << r.validity.why;
  for (const auto& ps : r.parameters) {
    EXPECT_FALSE(ps.valid) << ps.name;
    EXPECT_TRUE(std::isnan(ps.d_objective)) << ps.name;
    EXPECT_NE(ps.why.find("degenerate"), std::string::npos) << ps.why;
  }
  for (const auto& cs : r.constraints) EXPECT_FALSE(cs.multiplier) << cs.name;
  const auto j = r.to_json();
  EXPECT_TRUE(j["parameters"][0]["d_objective"].is_null());
  EXPECT_FALSE(j["validity"]["valid"].get<bool>());
}

TEST(SensitivityStudy, ASwitchPointAtTheParameterValueIsFlagged) {
  // The thrust-ratio limit at the very ratio the stepped design flies at: just above it the
  // design is infeasible, so there is no two-sided derivative in that limit.
  const bnb::Problem p0 = thesis_40min();
  const SensitivityReport r0 = study(p0, {"design.payload.water_g"});
  double ratio = 0;
  for (const auto& c : r0.design.check.constraints) {
    if (c.name == "thrust_to_weight") ratio = c.value;
  }
  bnb::Problem p = p0;
  ASSERT_TRUE(p.set_parameter("design.constraints.thrust_to_weight", ratio * (1 - 1e-15)));
  const SensitivityReport r = study(p, {"design.constraints.thrust_to_weight"}, true);
  ASSERT_EQ(r.parameters.size(), 1u);
  const auto& ps = r.parameters[0];
  EXPECT_FALSE(ps.valid);
  EXPECT_NE(ps.why.find("switch point"), std::string::npos) << ps.why;
  EXPECT_EQ(ps.range.high.value, ps.value);
}

TEST(SensitivityStudy, RefusesUnknownAndUnstudiableParametersWithTheReason) {
  const bnb::Problem p = thesis_40min();
  StudyOptions o;
  o.parameters = {"design.payload.wter_g"};
  auto r = run_study(p, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(r.error().message.find("is not a parameter"), std::string::npos);
  EXPECT_NE(r.error().message.find("design.payload.water_g"), std::string::npos) << "lists the valid names";
  o.parameters = {"design.constraints.max_auw_g"};  // off in this formulation
  r = run_study(p, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("is off"), std::string::npos) << r.error().message;
  o.parameters = {"design.batteries.max_discharge_c"};  // not set: each family its own
  r = run_study(p, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("not set"), std::string::npos) << r.error().message;
  // The density given directly (not from the site): altitude and temperature are refused.
  bnb::Problem q = p;
  ASSERT_TRUE(q.set_parameter("physics.air_density_kg_m3", 1.1));
  o.parameters = {"physics.altitude_m"};
  r = run_study(q, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("set directly"), std::string::npos) << r.error().message;
}

TEST(SensitivityStudy, NloptsLeastSquaresMultipliersGiveIpoptsShadowPrices) {
  const bnb::Problem p = thesis_40min({{"design.batteries.max_discharge_c", "1.6"}});
  StudyOptions a, b;
  a.parameters = b.parameters = {"design.payload.water_g"};
  a.ranges = b.ranges = false;
  b.nlp = "nlopt";
  const auto ra = run_study(p, a), rb = run_study(p, b);
  ASSERT_TRUE(ra && rb);
  EXPECT_EQ(ra->multipliers_from, "ipopt");
  EXPECT_NE(rb->multipliers_from.find("least squares"), std::string::npos);
  ASSERT_EQ(ra->constraints.size(), rb->constraints.size());
  int compared = 0;
  for (std::size_t i = 0; i < ra->constraints.size(); ++i) {
    if (!ra->constraints[i].multiplier) continue;
    ASSERT_TRUE(rb->constraints[i].multiplier);
    EXPECT_NEAR(*ra->constraints[i].multiplier, *rb->constraints[i].multiplier,
                1e-6 * std::max(1.0, std::abs(*ra->constraints[i].multiplier)));
    if (*ra->constraints[i].multiplier != 0) ++compared;
  }
  EXPECT_GE(compared, 1);
}

TEST(SensitivityStudy, EachConstraintSwitchedOffIsOneReSolve) {
  const bnb::Problem p = thesis_40min();
  const SensitivityReport r = study(p, {"design.payload.water_g"});
  bnb::SolverOptions so;
  so.nlp = "none";
  for (const auto& cs : r.constraints) {
    bnb::Problem q = p;
    DesignParameters params = p.parameters();
    params.limits.disable(*constraint_by_key(cs.name));
    ASSERT_TRUE(q.set_parameters(params));
    const bnb::Summary s = bnb::solve(q, so);
    ASSERT_TRUE(s.best && cs.objective_if_off && cs.design_if_off) << cs.name;
    EXPECT_DOUBLE_EQ(*cs.objective_if_off, s.objective) << cs.name;
    EXPECT_EQ(cs.design_if_off->label, s.design->label) << cs.name;
    // Switching a constraint off never makes the optimum worse (min-mass: never heavier).
    EXPECT_LE(*cs.objective_if_off, r.objective_value * (1 + 1e-12)) << cs.name;
  }
}

}  // namespace
}  // namespace heliodrone::sensitivity
