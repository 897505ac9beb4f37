// Pareto fronts against enumeration on random synthetic instances: every point of a brute-force
// front (every leaf on a fine capacity grid) is weakly dominated by ours within tolerance, every
// point we return is feasible and dominated by no enumerated point, the switch points agree with
// enumeration's winners, and the hypervolume equals pagmo2's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bnb/random_instances.hpp"
#include "pareto/design_front.hpp"
#include "pareto/front_math.hpp"

namespace heliodrone::pareto {
namespace {

using bnb::Leaf;
using bnb::Problem;
using bnb::testing::random_instance;
using bnb::testing::RandomInstance;

std::vector<Leaf> all_leaves(const Problem& pb) {
  std::vector<Leaf> out;
  Leaf l;
  for (l[bnb::kPairs] = 0; l[bnb::kPairs] < pb.domain_size(bnb::kPairs); ++l[bnb::kPairs])
    for (l[bnb::kEscs] = 0; l[bnb::kEscs] < pb.domain_size(bnb::kEscs); ++l[bnb::kEscs])
      for (l[bnb::kFamilies] = 0; l[bnb::kFamilies] < pb.domain_size(bnb::kFamilies); ++l[bnb::kFamilies])
        for (l[bnb::kRotors] = 0; l[bnb::kRotors] < pb.domain_size(bnb::kRotors); ++l[bnb::kRotors])
          for (l[bnb::kDevices] = 0; l[bnb::kDevices] < pb.domain_size(bnb::kDevices); ++l[bnb::kDevices])
            out.push_back(l);
  return out;
}

// The design's properties and state at a capacity and extra payload under the problem's models
// (the thesis's closed form, or flight_point); false when the pack cannot fly it.
bool state_of(const Problem& pb, const Leaf& leaf, DesignProperties<double>& props, const bnb::SolveSetup& setup,
              double cap, double extra, DesignState<double>& s) {
  if (pb.closed_form()) {
    s = bnb::state_at(props, setup, pb.constants(), cap, extra);
    return true;
  }
  const auto fp = flight_point<double>(pb.flight_leaf(leaf, props, pb.parameters().limits), cap, extra);
  if (!fp.ok) return false;
  props = fp.props;
  s = fp.state;
  return true;
}

struct Enumerated {
  std::vector<Vec> y;  // min-form, objectives' order
  std::vector<bnb::DesignPoint> points;
};

// Every leaf on a grid of capacities (the capacity steps when there are any), and for a payload
// objective every extra payload on a grid too; each design checked against every constraint of the
// formulation by the constraint table.
Enumerated enumerate_front(const Problem& pb, const std::vector<ParetoObjective>& objs, int grid) {
  Enumerated all;
  const bool payload = std::find(objs.begin(), objs.end(), ParetoObjective::kPayload) != objs.end();
  const auto& prm = pb.parameters();
  for (const auto& leaf : all_leaves(pb)) {
    DesignProperties<double> props;
    if (!pb.leaf_properties(leaf, props)) continue;
    const auto setup = pb.leaf_setup(leaf);
    std::vector<double> caps;
    if (setup.capacity_step_mAh > 0) {
      const double st = setup.capacity_step_mAh;
      for (double c = st * std::ceil(setup.capacity_min_mAh / st - 1e-12); c <= setup.capacity_max_mAh * (1 + 1e-12);
           c += st) {
        caps.push_back(c);
      }
    } else {
      for (int i = 0; i < grid; ++i) {
        caps.push_back(setup.capacity_min_mAh + (setup.capacity_max_mAh - setup.capacity_min_mAh) * i / (grid - 1));
      }
    }
    std::vector<double> extras{0.0};
    if (payload) {
      for (int i = 1; i < 30; ++i) extras.push_back(prm.max_extra_g / 1000.0 * i / 29);
    }
    for (double cap : caps) {
      for (double extra : extras) {
        DesignProperties<double> props_at = props;
        DesignState<double> s;
        if (!state_of(pb, leaf, props_at, setup, cap, extra, s)) continue;
        const auto& props = props_at;
        bool ok = true;
        for (const auto& d : constraint_table()) {
          if (!prm.limits.on(d.id) || d.id == Constraint::kCellVoltage || !applies(d.id, props)) continue;
          if (!meets(d.id, constraint_value(d.id, props, s), prm.limits)) ok = false;
        }
        if (!ok) continue;
        Vec y;
        for (auto o : objs) {
          const auto& od = pareto_objective_def(o);
          y.push_back(to_min_form(o, objective_value(od.design, props, s) * od.factor));
        }
        all.y.push_back(y);
        all.points.push_back(bnb::DesignPoint{leaf, cap, extra, 0});
      }
    }
  }
  Enumerated front;
  Vec tol(objs.size(), 0.0);
  for (auto k : nondominated(all.y, tol)) {
    front.y.push_back(all.y[k]);
    front.points.push_back(all.points[k]);
  }
  return front;
}

// The formulation's parameters with the optimised objective and the held one at `native` (the
// tighter of it and the formulation's limit); false when no design can meet it.
bool scalarised(const DesignParameters& formulation, ParetoObjective optimised, ParetoObjective held, double native,
                DesignParameters& p) {
  p = formulation;
  p.objective = pareto_objective_def(optimised).design;
  const Constraint c = pareto_objective_def(held).constraint;
  auto& s = p.limits.setting(c);
  const auto& range = constraint_def(c).limit_range;
  const bool at_least = constraint_def(c).sense == Sense::kAtLeast;
  const double lim = s.enabled ? (at_least ? std::max(s.limit, native) : std::min(s.limit, native)) : native;
  if (!range.contains(lim)) {
    if (at_least && lim <= range.lo) return true;  // binds nothing
    return false;
  }
  s.enabled = true;
  s.limit = lim;
  return true;
}

// The optimised objective's exact value (min-form) of one leaf with the held objective at
// `native` (2-D fronts), under the formulation's constraints; inf when infeasible.
double leaf_at(Problem& pb, const DesignParameters& formulation, ParetoObjective optimised, ParetoObjective held,
               const Leaf& leaf, double native) {
  DesignParameters p;
  if (!scalarised(formulation, optimised, held, native, p)) return std::numeric_limits<double>::infinity();
  EXPECT_TRUE(pb.set_parameters(p));
  const auto r = pb.solve_leaf(leaf);
  EXPECT_TRUE(pb.set_parameters(formulation));
  if (!r.feasible) return std::numeric_limits<double>::infinity();
  return to_min_form(optimised, r.objective * pareto_objective_def(optimised).factor);
}

// The enumerated winner (best leaf, ties to the first in catalogue order) at an epsilon.
Leaf enumerated_winner(Problem& pb, const DesignParameters& formulation, ParetoObjective optimised,
                       ParetoObjective held, const std::vector<Leaf>& leaves, double native, double* value) {
  Leaf best{};
  double bv = std::numeric_limits<double>::infinity();
  DesignParameters p;
  if (scalarised(formulation, optimised, held, native, p)) {
    EXPECT_TRUE(pb.set_parameters(p));
    for (const auto& l : leaves) {
      const auto r = pb.solve_leaf(l);
      if (!r.feasible) continue;
      const double v = to_min_form(optimised, r.objective * pareto_objective_def(optimised).factor);
      if (v < bv) {
        bv = v;
        best = l;
      }
    }
    EXPECT_TRUE(pb.set_parameters(formulation));
  }
  if (value) *value = bv;
  return best;
}

struct Case {
  std::uint64_t seed;
  std::vector<ParetoObjective> objectives;
  bool stepped;
  const bnb::testing::ModelChoice* models = nullptr;  // null: the thesis's
};

std::vector<Case> cases() {
  using P = ParetoObjective;
  const std::vector<std::vector<P>> two = {{P::kMass, P::kFlightTime},         {P::kFlightTime, P::kCost},
                                           {P::kEmptyMass, P::kFlightTime},    {P::kMass, P::kThrustMargin},
                                           {P::kThrustMargin, P::kFlightTime}, {P::kPayload, P::kMass}};
  const std::vector<std::vector<P>> three = {{P::kMass, P::kFlightTime, P::kCost},
                                             {P::kFlightTime, P::kCost, P::kThrustMargin}};
  std::vector<Case> out;
  for (std::uint64_t s = 1; s <= 84; ++s) out.push_back({s, two[s % two.size()], s % 4 == 0});
  for (std::uint64_t s = 101; s <= 124; ++s) out.push_back({s, three[s % three.size()], true});
  for (std::uint64_t s = 125; s <= 136; ++s) out.push_back({s, three[s % three.size()], false});
  return out;
}

// Under the data and motor propulsion with the lipo battery: leaves are certified solves, not
// the closed form.
std::vector<Case> model_cases() {
  using P = ParetoObjective;
  const std::vector<std::vector<P>> two = {
      {P::kMass, P::kFlightTime}, {P::kFlightTime, P::kCost}, {P::kMass, P::kThrustMargin}, {P::kPayload, P::kMass}};
  std::vector<Case> out;
  for (std::uint64_t s = 201; s <= 216; ++s) {
    out.push_back({s, two[s % two.size()], s % 4 == 1, &bnb::testing::kModelChoices[s % 2 == 0 ? 1 : 2]});
  }
  for (std::uint64_t s = 217; s <= 224; ++s) {
    out.push_back({s, {P::kMass, P::kFlightTime, P::kCost}, true, &bnb::testing::kModelChoices[s % 2 == 0 ? 1 : 2]});
  }
  return out;
}

RandomInstance small_instance(std::uint64_t seed, bool stepped, const bnb::testing::ModelChoice* models) {
  RandomInstance inst = random_instance(seed, 3, 2);
  if (models) inst = bnb::testing::with_models(inst, *models);
  // Small enough to enumerate on a fine grid in a few milliseconds.
  inst.spec.payload.devices = {inst.spec.payload.devices.front()};
  if (inst.spec.rotors.size() > 2) inst.spec.rotors.resize(2);
  inst.spec.batteries.capacity_step_mAh = stepped ? 500.0 : 0.0;
  if (stepped) inst.spec.batteries.capacity_max_mAh = inst.spec.batteries.capacity_min_mAh + 12000;
  return inst;
}

// Counts over a group of cases, so that a group that exercises nothing fails.
struct Tally {
  int fronts = 0, infeasible = 0, switches_checked = 0, segments_seen = 0, three_d = 0;
};

// One case against enumeration (a fatal failure returns early; the caller stops the group).
void check_case(const Case& c, Tally& t) {
  {
    const RandomInstance inst = small_instance(c.seed, c.stepped, c.models);
    auto built = bnb::testing::build_problem(inst);
    ASSERT_TRUE(built) << built.error().to_string();
    Problem pb = std::move(*built);
    const std::string label = fmt::format("{} [{}{}{}]{}", inst.label, to_string(c.objectives[0]), ",",
                                          to_string(c.objectives[1]), c.stepped ? " stepped" : "");
    const DesignParameters formulation = pb.parameters();
    FrontOptions o;
    const bool surface = c.objectives.size() == 3 && !c.stepped;  // sampled, not exact: fewer points
    o.max_points = surface ? 100 : c.objectives.size() == 3 ? 400 : c.models ? 400 : 120;
    o.hv_tolerance = c.objectives.size() == 3 ? (surface ? 1e-4 : 1e-9) : 1e-5;
    o.switch_tolerance = 1e-7;
    const DesignFront f = design_front(pb, c.objectives, o).value();
    ASSERT_TRUE(pb.parameters().limits == formulation.limits) << label << ": the formulation's limits are restored";
    const auto brute = enumerate_front(pb, c.objectives, 160);
    if (f.status == FrontStatus::kInfeasible) {
      EXPECT_TRUE(brute.y.empty()) << label << ": infeasible, but enumeration finds " << brute.y.size() << " designs";
      ++t.infeasible;
      return;
    }
    ASSERT_EQ(f.status, FrontStatus::kFront) << label << ": " << f.message;
    ASSERT_FALSE(brute.y.empty()) << label;
    ++t.fronts;
    if (c.objectives.size() == 3 && c.stepped) ++t.three_d;
    const std::size_t m = c.objectives.size();
    Vec lo(m, 1e300), hi(m, -1e300);
    for (const auto& y : brute.y) {
      for (std::size_t j = 0; j < m; ++j) lo[j] = std::min(lo[j], y[j]), hi[j] = std::max(hi[j], y[j]);
    }
    Vec tol(m);
    for (std::size_t j = 0; j < m; ++j) tol[j] = 1e-6 * std::max(hi[j] - lo[j], 1e-6 * std::max(1.0, std::abs(hi[j])));
    Vec strict(m);  // rounding only: a point just past a jump of the front is a point of it
    for (std::size_t j = 0; j < m; ++j) strict[j] = 1e-6 * tol[j];
    const std::size_t opt = static_cast<std::size_t>(std::find(c.objectives.begin(), c.objectives.end(), f.optimised) -
                                                     c.objectives.begin());
    std::vector<std::size_t> held_all;
    for (std::size_t j = 0; j < m; ++j) {
      if (j != opt) held_all.push_back(j);
    }
    if (c.models) {
      // Certified leaf solves: each optimum to a relative gap of 1e-4 (bnb::SolverOptions) in the
      // optimised objective; the held ones are constraints, exact.
      const double gap = 1e-4 * std::max(std::abs(lo[opt]), std::abs(hi[opt]));
      tol[opt] = std::max(tol[opt], gap);
      strict[opt] = gap;
    }
    std::vector<Vec> ours;
    for (const auto& p : f.points) {
      Vec y;
      for (std::size_t j = 0; j < m; ++j) y.push_back(to_min_form(c.objectives[j], p.values[j]));
      ours.push_back(y);
    }

    // Every returned point: feasible under the formulation's constraints (re-checked with the
    // physics layer), its values the model's, and no enumerated design dominates it.
    // Checked under the formulation's constraints with the front's own objective (a
    // max-screening-score formulation's screening capacities are not the front's).
    DesignParameters checked = formulation;
    checked.objective = pareto_objective_def(f.optimised).design;
    ASSERT_TRUE(pb.set_parameters(checked));
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const auto& p = f.points[i];
      const auto check = bnb::check_design(pb, p.design.point);
      EXPECT_LE(check.worst_violation, 1e-7) << label << " point " << i;
      const auto v = objective_values(pb, p.design.point, c.objectives);
      for (std::size_t j = 0; j < m; ++j) EXPECT_NEAR(v[j], p.values[j], 1e-9 * std::max(1.0, std::abs(v[j])));
      for (std::size_t k = 0; k < brute.y.size(); ++k) {
        // Under the certified models: better by more than the gap in the optimised objective,
        // and as good in the held ones (they are constraints, exact).
        const bool beaten =
            c.models ? brute.y[k][opt] < ours[i][opt] - strict[opt] &&
                           std::all_of(held_all.begin(), held_all.end(),
                                       [&](std::size_t j) { return brute.y[k][j] <= ours[i][j] + 1e-6 * tol[j]; })
                     : dominates(brute.y[k], ours[i], strict);
        ASSERT_FALSE(beaten) << label << ": enumerated design " << pb.describe(brute.points[k].leaf) << " at "
                             << brute.points[k].capacity_mAh << " mAh ("
                             << fmt::format("{}", fmt::join(brute.y[k], ", ")) << ") dominates point " << i << " "
                             << p.design.label << " at " << p.design.capacity_mAh << " mAh ("
                             << fmt::format("{}", fmt::join(ours[i], ", ")) << ") status " << bnb::to_string(p.status);
      }
    }
    ASSERT_TRUE(pb.set_parameters(formulation));
    // No returned point dominates another (no weakly dominated point is returned).
    for (std::size_t i = 0; i < ours.size(); ++i) {
      for (std::size_t k = 0; k < ours.size(); ++k) {
        if (i == k) continue;
        EXPECT_FALSE(dominates(ours[k], ours[i], Vec(m, 0.0))) << label << " " << k << " over " << i;
      }
    }

    // Every enumerated front point is weakly dominated by ours: by a point, or (two objectives,
    // a front of curves: continuous capacity, or a payload objective) by the segment whose range
    // holds it. Segments say which they are.
    for (const auto& s : f.segments) EXPECT_EQ(s.continuous, !f.finite) << label;
    const std::size_t held = 1 - std::min<std::size_t>(opt, 1);
    if (m == 3 && f.continuous) {
      // A continuous three-objective front is a surface, sampled (not exact): ours (optima only)
      // must hold about as much hypervolume as the enumerated grid's.
      const Vec ref = default_reference(brute.y);
      const double ours_hv = hypervolume(ours, ref), brute_hv = hypervolume(brute.y, ref);
      // Measured with 100 points: 0.957 to 0.991 of the grid's (400 points: 0.99 to 0.999).
      EXPECT_GE(ours_hv, 0.95 * brute_hv) << label << ": " << f.points.size() << " points";
      ++t.three_d;
    }
    for (std::size_t k = 0; k < brute.y.size() && !(m == 3 && f.continuous); ++k) {
      const Vec& b = brute.y[k];
      bool covered = std::any_of(ours.begin(), ours.end(), [&](const Vec& y) { return weakly_dominates(y, b, tol); });
      if (!covered && m == 2 && !f.finite) {
        const double native = from_min_form(c.objectives[held], b[held]);
        for (const auto& s : f.segments) {
          const double a = std::min(s.from[held], s.to[held]), z = std::max(s.from[held], s.to[held]);
          if (native < a - tol[held] || native > z + tol[held]) continue;
          const double v = leaf_at(pb, formulation, f.optimised, c.objectives[held], s.leaf, native);
          if (v <= b[opt] + tol[opt]) covered = true;
        }
      }
      ASSERT_TRUE(covered) << label << ": enumerated design " << pb.describe(brute.points[k].leaf) << " at "
                           << brute.points[k].capacity_mAh << " mAh (" << from_min_form(c.objectives[0], b[0]) << ", "
                           << from_min_form(c.objectives[1], b[1]) << ") is not covered by the front of "
                           << f.points.size() << " points";
    }

    // The hypervolume: pagmo2's equals our exact code's on the same points and reference.
    EXPECT_NEAR(f.hypervolume.value, f.hypervolume.ours, 1e-10 * std::max(1.0, f.hypervolume.value)) << label;
    Vec ref;
    for (std::size_t j = 0; j < m; ++j) ref.push_back(to_min_form(c.objectives[j], f.hypervolume.reference[j]));
    EXPECT_NEAR(pagmo_hypervolume(ours, ref), f.hypervolume.points, 1e-10 * std::max(1.0, f.hypervolume.value));
    // Counting the curves: no less than the points, and every enumerated design lies in what the
    // front dominates, so the grid's measure cannot pass the curves' bound.
    EXPECT_EQ(f.hypervolume.counts_curves, m == 2 && !f.finite) << label;
    EXPECT_GE(f.hypervolume.value, f.hypervolume.points * (1 - 1e-12)) << label;
    if (f.hypervolume.counts_curves) {
      EXPECT_LE(hypervolume(brute.y, ref), f.hypervolume.upper * (1 + 1e-5)) << label;  // certified leaves: their gap
    }

    // Switch points: on each side, enumeration's winner is the combination the switch names.
    t.segments_seen += static_cast<int>(f.segments.size());
    if (m == 2 && !f.finite) {
      const auto leaves = all_leaves(pb);
      for (const auto& s : f.switches) {
        // Under the certified models two curves within the leaf gap cannot be told apart, so the
        // sides are looked at further out, up to 1e-3 of the held objective's range.
        const double d0 = 2 * s.tolerance + 1e-9 * std::max(1.0, std::abs(s.value));
        std::set<std::string> sides;
        for (double d :
             {d0, 1e-5 * (hi[held] - lo[held]), 1e-4 * (hi[held] - lo[held]), 1e-3 * (hi[held] - lo[held])}) {
          if (d < d0) continue;
          sides.clear();
          for (double x : {s.value - d, s.value + d}) {
            double v = 0;
            const Leaf w = enumerated_winner(pb, formulation, f.optimised, s.objective, leaves, x, &v);
            if (std::isfinite(v)) sides.insert(pb.describe(w));
          }
          if (!c.models || (sides.count(s.from) && sides.count(s.to))) break;
        }
        EXPECT_TRUE(sides.count(s.from) && sides.count(s.to))
            << label << ": switch at " << s.value << " from " << s.from << " to " << s.to;
        ++t.switches_checked;
      }
      // And every change of enumeration's winner on a grid across the front is one of ours.
      double e_lo = 1e300, e_hi = -1e300;
      for (const auto& p : f.points) e_lo = std::min(e_lo, p.values[held]), e_hi = std::max(e_hi, p.values[held]);
      const int grid = c.models ? 40 : 150;
      std::string prev;
      double prev_x = 0;
      for (int i = 0; i <= grid; ++i) {
        const double x = e_lo + (e_hi - e_lo) * i / grid;
        double v = 0;
        const Leaf w = enumerated_winner(pb, formulation, f.optimised, c.objectives[held], leaves, x, &v);
        const std::string name = std::isfinite(v) ? pb.describe(w) : "";
        if (i > 0 && name != prev && !name.empty() && !prev.empty()) {
          const bool ours_has = std::any_of(f.switches.begin(), f.switches.end(), [&](const SwitchPoint& s) {
            return s.value >= std::min(prev_x, x) - 2 * s.tolerance && s.value <= std::max(prev_x, x) + 2 * s.tolerance;
          });
          EXPECT_TRUE(ours_has) << label << ": enumeration's winner changes from " << prev << " to " << name
                                << " between " << prev_x << " and " << x;
        }
        prev = name;
        prev_x = x;
      }
    }
  }
}

// The cases in groups of 12 (one CTest test each, so that ctest -j runs them side by side).
constexpr std::size_t kGroup = 12;

TEST(DesignFront, AtLeastAHundredInstancesTwoAndThreeObjectives) {
  const auto all = cases();
  EXPECT_GE(all.size(), 100u);
  EXPECT_GE(std::count_if(all.begin(), all.end(), [](const Case& c) { return c.objectives.size() == 3; }), 20);
}

class DesignFrontGroup : public ::testing::TestWithParam<std::size_t> {};

TEST_P(DesignFrontGroup, AgreesWithEnumeration) {
  const auto all = cases();
  Tally t;
  bool two_d_continuous = false, two_d = false;
  for (std::size_t i = GetParam() * kGroup; i < std::min(all.size(), (GetParam() + 1) * kGroup); ++i) {
    SCOPED_TRACE(fmt::format("seed {}", all[i].seed));
    check_case(all[i], t);
    two_d = two_d || all[i].objectives.size() == 2;
    two_d_continuous = two_d_continuous || (all[i].objectives.size() == 2 && !all[i].stepped);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GE(t.fronts, 4) << "most random instances have a front";
  if (two_d) {
    EXPECT_GT(t.segments_seen, 0);
  } else {
    EXPECT_GE(t.three_d, 4);
  }
  if (two_d_continuous) {
    EXPECT_GE(t.switches_checked, 1) << "switch points are exercised";
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, DesignFrontGroup,
                         ::testing::Range<std::size_t>(0, (cases().size() + kGroup - 1) / kGroup));

// The default options on finite fronts (stepped capacities, no payload objective, 2 and 3
// objectives): the front is enumeration's non-dominated set point for point when it has at most
// --points points; with more, `listing` counts them all and lists --points.
TEST(DesignFront, DefaultOptionsGiveEveryPointOfAFiniteFront) {
  using P = ParetoObjective;
  const std::vector<std::vector<P>> objs = {{P::kMass, P::kFlightTime},
                                            {P::kFlightTime, P::kCost},
                                            {P::kEmptyMass, P::kFlightTime},
                                            {P::kMass, P::kFlightTime, P::kCost},
                                            {P::kFlightTime, P::kCost, P::kThrustMargin}};
  int fronts = 0, thinned = 0, three = 0, many = 0;
  for (std::uint64_t seed = 301; seed <= 340; ++seed) {
    const auto& o = objs[seed % objs.size()];
    const RandomInstance inst = small_instance(seed, true, nullptr);
    auto built = bnb::testing::build_problem(inst);
    ASSERT_TRUE(built) << built.error().to_string();
    Problem pb = std::move(*built);
    for (int points : {60, 8}) {
      FrontOptions opt;  // the defaults but for --points
      opt.max_points = points;
      const DesignFront f = design_front(pb, o, opt).value();
      if (f.status != FrontStatus::kFront) continue;
      const auto brute = enumerate_front(pb, o, 0);
      const std::size_t m = o.size();
      const std::string label = fmt::format("seed {} {} objectives, --points {}", seed, m, points);
      EXPECT_TRUE(f.finite) << label;
      EXPECT_TRUE(f.stats.complete) << label;
      EXPECT_FALSE(f.partial.partial) << label;
      // Enumeration's set, distinct values (two leaves can tie exactly).
      std::vector<Vec> want;
      for (const auto& y : brute.y) {
        if (std::none_of(want.begin(), want.end(), [&](const Vec& w) { return w == y; })) want.push_back(y);
      }
      ASSERT_EQ(f.listing.found, static_cast<int>(want.size())) << label;
      const std::size_t listed = std::min<std::size_t>(want.size(), static_cast<std::size_t>(points));
      ASSERT_EQ(f.points.size(), listed) << label;
      EXPECT_EQ(f.listing.listed, static_cast<int>(listed)) << label;
      for (const auto& p : f.points) {
        Vec y;
        for (std::size_t j = 0; j < m; ++j) y.push_back(to_min_form(o[j], p.values[j]));
        const bool found = std::any_of(want.begin(), want.end(), [&](const Vec& w) {
          for (std::size_t j = 0; j < m; ++j) {
            if (std::abs(w[j] - y[j]) > 1e-9 * std::max(1.0, std::abs(w[j]))) return false;
          }
          return true;
        });
        EXPECT_TRUE(found) << label << ": a listed point is not one of enumeration's";
      }
      if (points == 60) ++fronts;
      if (want.size() > listed) ++thinned;
      if (m == 3) ++three;
      if (want.size() > 20) ++many;
    }
  }
  EXPECT_GE(fronts, 20);
  EXPECT_GE(thinned, 10) << "fronts longer than --points are exercised";
  EXPECT_GE(three, 10);
  EXPECT_GE(many, 5);
}

// One test per model (data+lipo, motor+lipo), so that ctest -j runs them side by side.
class DesignFrontModels : public ::testing::TestWithParam<int> {};

TEST_P(DesignFrontModels, AgreesWithEnumerationUnderTheDataAndMotorModels) {
  const auto* models = &bnb::testing::kModelChoices[GetParam()];
  Tally t;
  int two_d_continuous = 0;
  for (const auto& c : model_cases()) {
    if (c.models != models) continue;
    SCOPED_TRACE(fmt::format("seed {} {}", c.seed, c.models->name));
    check_case(c, t);
    if (c.objectives.size() == 2 && !c.stepped) ++two_d_continuous;
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GE(t.fronts, 6) << "most random instances have a front";
  EXPECT_GT(t.segments_seen, 0);
  EXPECT_GE(t.switches_checked, 1) << "switch points are exercised";
  EXPECT_GE(t.three_d, 1);
  EXPECT_GE(two_d_continuous, 4);
}

INSTANTIATE_TEST_SUITE_P(DataAndMotor, DesignFrontModels, ::testing::Values(1, 2));

}  // namespace
}  // namespace heliodrone::pareto
