// The sensitivity study under the data, motor and lipo models (the certified leaf of
// bnb/leaf_solve.hpp), checked by re-solves as tests/sensitivity/study_test.cpp checks the
// thesis: every derivative against central finite differences of the leaf's re-solved
// continuous optimum, the objective's against full branch-and-bound re-solves, shadow prices
// against re-solves with the limit moved, range ends against enumeration and each constraint
// switched off against a re-solve; the new model settings studied as parameters.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bnb/leaf_nlp.hpp"
#include "bnb/leaf_solve.hpp"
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

// thesis-40min flown under `propulsion` with the lipo battery (the default physics for new
// formulations).
bnb::Problem under(const std::string& propulsion, std::vector<Override> overrides = {}) {
  overrides.insert(overrides.begin(),
                   {{"physics.propulsion", "\"" + propulsion + "\""}, {"design.batteries.model", "\"lipo\""}});
  auto f = load_formulation(kSource + "/formulations/thesis-40min.toml", overrides);
  if (!f) throw HeliodroneError(f.error());
  auto p = bnb::Problem::build(*f, shipped());
  if (!p) throw HeliodroneError(p.error());
  return std::move(*p);
}

// 25 min of hover and a 30 km range (at the best speed up to 15 m/s, into `wind_m_s`): the
// range binds on the min-mass design at a smooth best speed. (With a draggier airframe the best
// speed of the data model's design is where the lipo pack's loaded cut-off starts to end the
// flight before its usable share: a corner of the range in speed, which the study flags as not
// stationary rather than report derivatives through it.)
std::vector<Override> range_binding(const std::string& wind_m_s = "0") {
  return {{"design.batteries.capacity_step_mAh", "0"}, {"design.required_flight_time_min", "25"},
          {"design.constraints.min_range_km", "30"},   {"design.flight.cruise_speed_max_m_s", "15"},
          {"design.flight.wind_m_s", wind_m_s},        {"design.flight.frontal_area_m2", "0.2"},
          {"design.flight.drag_coefficient", "0.8"}};
}

SensitivityReport study(const bnb::Problem& p, std::vector<std::string> params, bool ranges = false) {
  StudyOptions o;
  o.parameters = std::move(params);
  o.ranges = ranges;
  auto r = run_study(p, o);
  if (!r) throw HeliodroneError(r.error());
  return std::move(*r);
}

struct Outputs {
  bool ok = false;
  double objective = 0, capacity_mAh = 0, auw_g = 0, hover_power_w = 0;
};

// Bisection of a sign change of `fn` on [a, b] to round-off.
template <class F>
double root(F fn, double a, double b) {
  double fa = fn(a);
  for (int it = 0; it < 200 && b - a > 1e-15 * std::abs(b); ++it) {
    const double m = 0.5 * (a + b), fm = fn(m);
    if ((fm > 0) == (fa > 0)) {
      a = m, fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// The chosen leaf's continuous optimum with one parameter set, re-solved: the certified leaf
// solve, then the capacity to round-off by bisection on whatever decides it there (the binding
// row, or the objective's stationarity for an interior optimum, or a capacity bound), the cruise
// speed (with min_range_km) the best at each capacity. The max-payload objective is not used here.
Outputs leaf_resolve(const bnb::Problem& base, const bnb::Leaf& leaf, const std::string& path, double value) {
  Outputs out;
  bnb::Problem p = base;
  if (!p.set_parameter(path, value)) return out;
  DesignProperties<double> props;
  if (!p.leaf_properties(leaf, props)) return out;
  bnb::SolveSetup setup = p.leaf_setup(leaf);
  setup.capacity_step_mAh = 0;
  const FlightLeaf fl = p.flight_leaf(leaf, props, setup.limits);
  auto slsqp = nlp::make_solver("nlopt");
  bnb::LeafSolveOptions lo;
  lo.relative_tolerance = 1e-7;  // the bisection below takes it to round-off
  lo.local = slsqp.get();
  const auto r = bnb::certified_leaf_solve(fl, setup, lo);
  if (!r.feasible) return out;
  const bnb::FlightLeafNlp nlp(fl, setup, setup.capacity_min_mAh, setup.capacity_max_mAh);
  const int m = nlp.num_constraints();
  // The variables at a capacity: with the range constraint, the cruise at its best speed there
  // (cruise_range: the range row at its largest, which is what decides feasibility).
  auto variables = [&](double cap_ah) {
    std::vector<double> x{cap_ah};
    if (nlp.speed_index() > 0) {
      const double mass =
          props.mass_fixed_kg + props.battery_intercept_kg + props.battery_slope_kg_per_mAh * cap_ah * 1000;
      x.push_back(cruise_range(fl, mass).speed_m_s);
    }
    return x;
  };
  auto rows = [&](double cap_ah) {
    std::vector<double> g(static_cast<std::size_t>(m));
    EXPECT_TRUE(nlp.constraints(variables(cap_ah), g));
    return g;
  };
  double c = r.capacity_mAh / 1000.0;
  const double lo_c = c * (1 - 1e-3), hi_c = c * (1 + 1e-3);
  const auto g0 = rows(c);
  int binding = -1;
  for (int i = 0; i < m; ++i) {
    if (g0[static_cast<std::size_t>(i)] > -1e-5 &&
        (binding < 0 || g0[static_cast<std::size_t>(i)] > g0[static_cast<std::size_t>(binding)]))
      binding = i;
  }
  const double cap_lo = setup.capacity_min_mAh / 1000.0, cap_hi = setup.capacity_max_mAh / 1000.0;
  if (binding >= 0 && (rows(std::max(lo_c, cap_lo))[static_cast<std::size_t>(binding)] > 0) !=
                          (rows(std::min(hi_c, cap_hi))[static_cast<std::size_t>(binding)] > 0)) {
    c = root([&](double x) { return rows(x)[static_cast<std::size_t>(binding)]; }, std::max(lo_c, cap_lo),
             std::min(hi_c, cap_hi));
  } else if (std::abs(c - cap_hi) < 1e-9 * cap_hi || std::abs(c - cap_lo) < 1e-9 * cap_lo) {
    // at a bound: exact already
  } else {
    auto slope = [&](double x) {
      std::vector<double> gr(static_cast<std::size_t>(nlp.num_variables()));
      EXPECT_TRUE(nlp.objective_gradient(variables(x), gr));
      return gr[0];
    };
    EXPECT_NE(slope(lo_c) > 0, slope(hi_c) > 0) << "no interior optimum near the certified one";
    c = root(slope, lo_c, hi_c);
  }
  const auto pt = flight_point<double>(fl, c * 1000.0, 0.0);
  if (!pt.ok) return out;
  out.ok = true;
  out.objective = objective_value(setup.objective, pt.props, pt.state);
  out.capacity_mAh = c * 1000.0;
  out.auw_g = pt.state.auw_kg * 1000.0;
  out.hover_power_w = pt.power_w;
  return out;
}

bool allowed(const bnb::Problem& p, const std::string& path, double v) {
  DesignParameters q = p.parameters();
  return set_parameter(q, path, v).empty() && validate(q).empty();
}

std::optional<Outputs> fd(const bnb::Problem& p, const bnb::Leaf& leaf, const std::string& path, double v0, double h) {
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
  auto at = [&](double v) { return leaf_resolve(p, leaf, path, v); };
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

void expect_close(double a, double b, double output, double scale, const std::string& what) {
  EXPECT_NEAR(a, b, 1e-4 * std::abs(b) + 1e-6 * std::max(1.0, std::abs(output)) / scale) << what;
}

int flagged = 0;  // parameters reported without a two-sided derivative, over the test

int check_derivatives(const bnb::Problem& p, const SensitivityReport& r, const std::string& label) {
  int checked = 0;
  const bnb::Leaf leaf = r.design.point.leaf;
  const auto& first = r.parameters.front();
  const Outputs base = leaf_resolve(p, leaf, first.name, first.value);
  EXPECT_TRUE(base.ok) << label;
  EXPECT_NEAR(base.capacity_mAh, r.continuous_capacity_mAh, 1e-7 * base.capacity_mAh) << label;
  EXPECT_NEAR(base.objective, r.continuous_objective, 1e-9 * std::abs(base.objective)) << label;
  for (const auto& ps : r.parameters) {
    if (!ps.valid) {
      // Only a parameter whose re-solves' one-sided derivatives differ may be left out (the
      // lipo stop switching between the depth of discharge and the cut-off, a table node).
      if (ps.why.find("one-sided derivatives differ") == std::string::npos) {
        ADD_FAILURE() << label << " " << ps.name << ": " << ps.why;
        continue;
      }
      const double h = 1e-4 * ps.scale;
      const auto o = [&](double t) { return leaf_resolve(p, leaf, ps.name, ps.value + t * h); };
      const Outputs m2 = o(-2), m1 = o(-1), p1 = o(1), p2 = o(2);
      if (!(m2.ok && m1.ok && p1.ok && p2.ok)) {
        ADD_FAILURE() << ps.name;
        continue;
      }
      const double up = (p2.capacity_mAh - p1.capacity_mAh) / h, down = (m1.capacity_mAh - m2.capacity_mAh) / h;
      const double fup = (p2.objective - p1.objective) / h, fdown = (m1.objective - m2.objective) / h;
      EXPECT_TRUE(std::abs(up - down) > 1e-3 * std::max(std::abs(up), std::abs(down)) ||
                  std::abs(fup - fdown) > 1e-3 * std::max(std::abs(fup), std::abs(fdown)))
          << label << " " << ps.name << " flagged, but its one-sided derivatives agree: " << up << " " << down << ", "
          << fup << " " << fdown;
      ++flagged;
      continue;
    }
    const auto d = fd(p, leaf, ps.name, ps.value, 1e-4 * ps.scale);
    if (!d) continue;
    const std::string what = label + " " + ps.name;
    expect_close(ps.d_objective, d->objective, base.objective, ps.scale, what + " d_objective");
    expect_close(ps.d_objective_chain, d->objective, base.objective, ps.scale, what + " d_objective (chain)");
    expect_close(ps.d_capacity_mAh, d->capacity_mAh, base.capacity_mAh, ps.scale, what + " d_capacity_mAh");
    expect_close(ps.d_auw_g, d->auw_g, base.auw_g, ps.scale, what + " d_auw_g");
    expect_close(ps.d_hover_power_w, d->hover_power_w, base.hover_power_w, ps.scale, what + " d_hover_power_w");
    ++checked;
  }
  return checked;
}

// The parameters the data, motor and lipo models add, and the usual ones.
std::vector<std::string> with_model_parameters(const bnb::Problem& p) {
  std::vector<std::string> params = default_parameters(p);
  for (const char* extra : {"design.avionics_w", "design.payload.electronics_w", "design.batteries.cell_resistance_ohm",
                            "design.batteries.cutoff_cell_voltage_v", "physics.gravity_m_s2",
                            "design.batteries.capacity_max_mAh", "prices.battery_usd_per_mAh"}) {
    if (std::find(params.begin(), params.end(), extra) == params.end()) params.push_back(extra);
  }
  return params;
}

TEST(SensitivityFlightModels, DerivativesEqualFiniteDifferencesOfReSolvesUnderDataAndMotorWithLipo) {
  struct Case {
    std::string propulsion;
    std::vector<Override> overrides;
  };
  const std::vector<Case> cases = {
      {"data", {}},
      {"motor", {}},
      {"data", {{"design.objective", "\"min-cost\""}}},
      {"data", {{"design.batteries.max_discharge_c", "2"}}},
      {"data",
       {{"design.objective", "\"max-flight-time\""},
        {"design.required_flight_time_min", "1"},
        {"design.constraints.thrust_to_weight", "2.2"}}},  // the thrust ratio binds
      {"motor",
       {{"design.objective", "\"max-flight-time\""},
        {"design.required_flight_time_min", "1"},
        {"design.constraints.thrust_to_weight", "3.2"}}},  // an interior optimum
      {"data", range_binding()},  // the range binds: the cruise speed is a variable of the KKT system
  };
  int checked = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const bnb::Problem p = under(cases[i].propulsion, cases[i].overrides);
    // Every parameter on the first two cases; the others (each a different binding constraint)
    // on what the new models add, the density and every enabled limit (to keep the suite short).
    std::vector<std::string> params = with_model_parameters(p);
    if (i >= 2) {
      std::vector<std::string> few = {"design.payload.water_g", "physics.air_density_kg_m3", "design.avionics_w",
                                      "design.batteries.cell_resistance_ohm", "design.batteries.cutoff_cell_voltage_v"};
      for (const auto& q : params) {
        if (q.rfind("design.constraints.", 0) == 0 || q == "design.required_flight_time_min") few.push_back(q);
      }
      params = few;
    }
    const SensitivityReport r = study(p, params);
    const std::string label = "case " + std::to_string(i) + " (" + cases[i].propulsion + ")";
    ASSERT_TRUE(r.validity.valid()) << label << ": " << r.validity.why;
    EXPECT_NE(r.continuous_method.find("certified"), std::string::npos) << r.continuous_method;
    checked += check_derivatives(p, r, label);
  }
  EXPECT_GE(checked, 60);
  EXPECT_LE(flagged, 3);
}

TEST(SensitivityFlightModels, TheObjectivesDerivativeIsThatOfTheBranchAndBoundsOwnOptimum) {
  // Capacity continuous: the design is the continuous optimum, so d_objective (and the binding
  // flight time's shadow price) is the derivative of full re-solves (branch-and-bound through
  // set_parameter, leaf gap 1e-11) where the choice holds.
  const bnb::Problem p = under("data", {{"design.batteries.capacity_step_mAh", "0"}});
  const SensitivityReport r = study(p, {"design.payload.water_g", "physics.air_density_kg_m3", "design.avionics_w",
                                        "design.batteries.cell_resistance_ohm", "design.required_flight_time_min"});
  // The study's optimum is the branch-and-bound's, certified to its leaf gap (1e-4).
  EXPECT_NEAR(r.objective_value, r.continuous_objective, 1e-4 * r.objective_value);
  bnb::SolverOptions so;
  so.nlp = "none";
  so.leaf_relative_gap = 1e-11;
  double by_bnb_time = 0;
  for (const auto& ps : r.parameters) {
    ASSERT_TRUE(ps.valid) << ps.name << ": " << ps.why;
    const double h = 1e-4 * ps.scale;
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
    if (ps.name == "design.required_flight_time_min") by_bnb_time = (f[1] - f[0]) / (2 * h);
  }
  // The binding flight time's shadow price is the same branch-and-bound derivative.
  bool found = false;
  for (const auto& cs : r.constraints) {
    if (cs.name != "min_flight_time_min") continue;
    found = true;
    ASSERT_TRUE(cs.multiplier && cs.active_continuous) << cs.multiplier_note;
    EXPECT_GT(*cs.multiplier, 0);
    expect_close(*cs.multiplier, by_bnb_time, r.objective_value, 40, "min_flight_time_min's multiplier");
  }
  EXPECT_TRUE(found);
}

TEST(SensitivityFlightModels, ShadowPricesEqualReSolvesWithTheLimitMovedAndHaveTheStatedSigns) {
  struct Case {
    std::string propulsion;
    std::vector<Override> overrides;
    std::string binding;
    int sign;
  };
  const std::vector<Case> cases = {
      {"data", {}, "min_flight_time_min", +1},  // min-mass, ">=": mass rises
      {"motor", {}, "min_flight_time_min", +1},
      {"data", {{"design.batteries.max_discharge_c", "2"}}, "battery_current", +1},
      {"motor",
       {{"design.objective", "\"max-flight-time\""},
        {"design.required_flight_time_min", "1"},
        {"design.constraints.thrust_to_weight", "3.3"}},
       "thrust_to_weight",
       -1},                                           // max, ">=": time falls
      {"data", range_binding(), "min_range_km", +1},  // min-mass, ">=": mass rises
      {"motor", range_binding("3"), "min_range_km", +1},
  };
  for (const auto& c : cases) {
    const bnb::Problem p = under(c.propulsion, c.overrides);
    const SensitivityReport r = study(p, {"design.payload.water_g"});
    ASSERT_TRUE(r.validity.valid()) << c.binding << ": " << r.validity.why;
    bool found = false;
    for (const auto& cs : r.constraints) {
      if (!cs.has_limit) continue;
      ASSERT_TRUE(cs.multiplier) << cs.name << ": " << cs.multiplier_note;
      const auto con = *constraint_by_key(cs.name);
      const bool requirement =
          con == Constraint::kMinFlightTime && objective_def(p.parameters().objective).needs_flight_time;
      const std::string path = requirement ? "design.required_flight_time_min" : "design.constraints." + cs.name;
      const double h = 1e-5 * std::abs(cs.limit);
      const Outputs up = leaf_resolve(p, r.design.point.leaf, path, cs.limit + h);
      const Outputs down = leaf_resolve(p, r.design.point.leaf, path, cs.limit - h);
      ASSERT_TRUE(up.ok && down.ok) << cs.name;
      const double by_resolve = (up.objective - down.objective) / (2 * h);
      EXPECT_NEAR(*cs.multiplier, by_resolve, 1e-4 * std::abs(by_resolve) + 1e-9 * std::abs(r.objective_value))
          << c.propulsion << " " << c.binding << " case, " << cs.name;
      if (cs.name == c.binding) {
        found = true;
        EXPECT_TRUE(cs.active_continuous);
        EXPECT_EQ(*cs.multiplier > 0 ? 1 : -1, c.sign) << cs.name << " " << *cs.multiplier;
      } else if (!cs.active_continuous) {
        EXPECT_EQ(*cs.multiplier, 0.0) << cs.name;
      }
    }
    EXPECT_TRUE(found) << c.binding;
  }
}

TEST(SensitivityFlightModels, NloptsLeastSquaresMultipliersGiveIpoptsShadowPrices) {
  const bnb::Problem p = under("data");
  StudyOptions a, b;
  a.parameters = b.parameters = {"design.payload.water_g"};
  a.ranges = b.ranges = false;
  b.nlp = "nlopt";
  const auto ra = run_study(p, a), rb = run_study(p, b);
  ASSERT_TRUE(ra && rb);
  EXPECT_EQ(ra->multipliers_from, "ipopt");
  EXPECT_NE(rb->multipliers_from.find("least squares"), std::string::npos);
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

TEST(SensitivityFlightModels, RangesAndConstraintsSwitchedOffHoldAgainstEnumerationUnderDataAndLipo) {
  const bnb::Problem p = under("data");
  const SensitivityReport r = study(p, {"design.payload.water_g", "design.avionics_w"}, true);
  bnb::SolverOptions en;
  en.solver = bnb::SolverKind::kEnumerate;
  en.nlp = "none";
  const bnb::Leaf chosen = r.design.point.leaf;
  auto chosen_optimal = [&](const std::string& path, double v, std::string* winner) {
    bnb::Problem q = p;
    EXPECT_TRUE(q.set_parameter(path, v)) << path << " = " << v;
    const bnb::Summary s = bnb::solve(q, en);
    const auto own = q.solve_leaf(chosen);
    if (winner) *winner = s.design ? s.design->label : "none";
    if (!own.feasible) return false;
    return s.best && std::abs(s.objective - own.objective) <= 1e-12 * std::abs(own.objective);
  };
  int ends = 0;
  for (const auto& ps : r.parameters) {
    for (const RangeEnd* e : {&ps.range.low, &ps.range.high}) {
      EXPECT_TRUE(chosen_optimal(ps.name, e->value, nullptr)) << ps.name << " just inside " << e->value;
      if (e->reason != RangeEnd::Reason::kSwitch && e->reason != RangeEnd::Reason::kInfeasible) continue;
      ++ends;
      std::string winner;
      EXPECT_LE(std::abs(e->beyond - e->value), ps.range.tolerance * (1 + 1e-9)) << ps.name;
      EXPECT_FALSE(chosen_optimal(ps.name, e->beyond, &winner)) << ps.name << " just outside " << e->beyond;
      if (e->reason == RangeEnd::Reason::kSwitch) {
        ASSERT_TRUE(e->design);
        EXPECT_EQ(winner, e->design->label) << ps.name;
      }
    }
    const double mid = 0.5 * (ps.range.low.value + ps.range.high.value);
    EXPECT_TRUE(chosen_optimal(ps.name, mid, nullptr)) << ps.name << " inside at " << mid;
  }
  EXPECT_GE(ends, 2);
  // Each constraint switched off: one re-solve, never worse.
  bnb::SolverOptions so;
  so.nlp = "none";
  int off = 0;
  for (const auto& cs : r.constraints) {
    bnb::Problem q = p;
    DesignParameters params = p.parameters();
    params.limits.disable(*constraint_by_key(cs.name));
    ASSERT_TRUE(q.set_parameters(params));
    const bnb::Summary s = bnb::solve(q, so);
    ASSERT_TRUE(s.best && cs.objective_if_off && cs.design_if_off) << cs.name;
    EXPECT_DOUBLE_EQ(*cs.objective_if_off, s.objective) << cs.name;
    EXPECT_EQ(cs.design_if_off->label, s.design->label) << cs.name;
    EXPECT_LE(*cs.objective_if_off, r.objective_value * (1 + 1e-12)) << cs.name;
    ++off;
  }
  EXPECT_GE(off, 3);
}

TEST(SensitivityFlightModels, AThesisProblemStudiedInAvionicsWattsLeavesTheClosedForm) {
  // thesis-40min flies the thesis models (closed form); its avionics_w is 0 and moving it takes
  // the problem off the closed form, so the study differentiates the certified leaf instead.
  auto f = load_formulation(kSource + "/formulations/thesis-40min.toml", {{"design.batteries.capacity_step_mAh", "0"}});
  ASSERT_TRUE(f);
  auto p = bnb::Problem::build(*f, shipped());
  ASSERT_TRUE(p);
  ASSERT_TRUE(p->closed_form());
  const SensitivityReport closed = study(*p, {"design.payload.water_g"});
  const SensitivityReport flown = study(*p, {"design.payload.water_g", "design.avionics_w"});
  EXPECT_EQ(closed.continuous_method, "closed form (bracketing)");
  EXPECT_NE(flown.continuous_method.find("certified"), std::string::npos);
  ASSERT_TRUE(closed.parameters[0].valid && flown.parameters[0].valid && flown.parameters[1].valid);
  // The same problem at the same point: the same derivative in water either way.
  EXPECT_NEAR(flown.continuous_objective, closed.continuous_objective, 1e-9 * closed.continuous_objective);
  EXPECT_NEAR(flown.parameters[0].d_objective, closed.parameters[0].d_objective,
              1e-4 * std::abs(closed.parameters[0].d_objective));
  // Avionics: more watts, a heavier drone for the same 40 min.
  EXPECT_GT(flown.parameters[1].d_objective, 0);
  EXPECT_GT(flown.parameters[1].d_hover_power_w, 1);
}

}  // namespace
}  // namespace heliodrone::sensitivity

namespace heliodrone::sensitivity {
namespace {

// range-20km flies into 5 m/s, so its best cruise lies above the 15 m/s allowed: the active set
// names the range row and the cruise speed's upper bound (the NLP's third variable, not a payload).
TEST(SensitivityFlightModels, TheRangesCruiseSpeedAtItsLimitIsNamedInTheActiveSet) {
  auto f = load_formulation(kSource + "/formulations/range-20km.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  auto p = bnb::Problem::build(*f, shipped());
  ASSERT_TRUE(p) << p.error().to_string();
  const SensitivityReport r = study(*p, {"design.payload.water_g"});
  ASSERT_TRUE(r.validity.valid()) << r.validity.why;
  const auto has = [&](const std::string& name) {
    return std::find(r.active_set.begin(), r.active_set.end(), name) != r.active_set.end();
  };
  EXPECT_TRUE(has("min_range_km"));
  EXPECT_TRUE(has("cruise speed upper bound"));
  for (const auto& a : r.active_set) EXPECT_EQ(a.find("payload"), std::string::npos) << a;
}

}  // namespace
}  // namespace heliodrone::sensitivity
