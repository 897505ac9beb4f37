// The Pareto job on the shipped catalogue: the mass/flight-time front of rotors 4/6/8 from 10 min
// to the longest flight, its ends equal to the single-objective optima, every point re-run with
// `design` and its overrides gives the same design, an infeasible region ends the front and says
// where, bad objectives are refused, the coupled front holds the joint search's optima, and the
// output files are written whole.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/pareto_job.hpp"

namespace heliodrone::jobs {
namespace {

namespace fs = std::filesystem;
using pareto::ParetoObjective;

const std::string kSource = HELIODRONE_SOURCE_DIR;
const std::string k40 = kSource + "/formulations/thesis-40min.toml";

const std::vector<Override> kFront = {{"design.rotors", "[4, 6, 8]"},
                                      {"design.batteries.capacity_step_mAh", "0"},
                                      {"design.required_flight_time_min", "10"}};

const ParetoJobResult& shipped_front() {
  static const ParetoJobResult r = [] {
    ParetoJobOptions o;
    o.objectives = "mass,flight-time";
    auto x = run_pareto(k40, kFront, o);
    if (!x) throw HeliodroneError(x.error());
    return *x;
  }();
  return r;
}

double single_optimum(const std::vector<Override>& extra) {
  auto over = kFront;
  over.insert(over.end(), extra.begin(), extra.end());
  DesignJobOptions o;
  o.nlp = "none";
  o.explain = false;
  auto r = run_design(k40, over, o);
  if (!r || !r->has_design()) throw std::runtime_error("no design");
  return r->summary.objective;
}

// Every `step`-th point of `f` re-run by the design job with the front's overrides and its own
// gives the same combination and capacity (to `capacity_rel`).
void expect_points_rerun(const pareto::DesignFront& f, const std::vector<Override>& base, std::size_t step,
                         double capacity_rel) {
  for (std::size_t i = 0; i < f.points.size(); i += step) {
    const auto& p = f.points[i];
    auto over = base;
    for (const auto& [k, v] : p.reproduce) over.push_back({k, v});
    DesignJobOptions o;
    o.nlp = "none";
    o.explain = false;
    auto r = run_design(k40, over, o);
    ASSERT_TRUE(r && r->has_design()) << "point " << i;
    EXPECT_EQ(r->summary.design->label, p.design.label) << "point " << i;
    EXPECT_NEAR(r->summary.design->capacity_mAh, p.design.capacity_mAh, capacity_rel * p.design.capacity_mAh)
        << "point " << i;
  }
}

TEST(ParetoJob, ShippedMassFlightTimeFrontSpansTenMinutesToTheLongestFlight) {
  const auto& r = shipped_front();
  ASSERT_TRUE(r.call.ok()) << r.call.message();
  ASSERT_EQ(r.status(), pareto::FrontStatus::kFront) << r.design.message;
  const auto& f = r.design;
  ASSERT_GE(f.points.size(), 20u);
  // Sorted along mass; flight time rises with it.
  for (std::size_t i = 1; i < f.points.size(); ++i) {
    EXPECT_LT(f.points[i - 1].values[0], f.points[i].values[0]);
    EXPECT_LT(f.points[i - 1].values[1], f.points[i].values[1]);
  }
  // The ends are the single-objective optima: the lightest drone for 10 min, the longest flight.
  EXPECT_NEAR(f.points.front().values[0], 1000 * single_optimum({{"design.objective", "\"min-mass\""}}), 1e-6);
  EXPECT_NEAR(f.points.front().values[1], 10.0, 1e-6);
  const double longest = single_optimum({{"design.objective", "\"max-flight-time\""}});
  EXPECT_NEAR(f.points.back().values[1], longest, 1e-9 * longest);
  EXPECT_GT(longest, 65.0);
  // Labelled stretches: consecutive segments have other combinations, and each switch joins them.
  ASSERT_GE(f.segments.size(), 3u);
  ASSERT_EQ(f.switches.size(), f.segments.size() - 1);
  for (std::size_t i = 0; i < f.switches.size(); ++i) {
    EXPECT_EQ(f.switches[i].from, f.segments[i].combination);
    EXPECT_EQ(f.switches[i].to, f.segments[i + 1].combination);
    EXPECT_NEAR(f.segments[i].to[1], f.switches[i].value, 2 * f.switches[i].tolerance + 1e-9);
    EXPECT_LE(f.switches[i].tolerance, 1e-6 * (longest - 10.0));
  }
  EXPECT_GE(f.combinations, 3);
  EXPECT_NEAR(f.hypervolume.value, f.hypervolume.ours, 1e-9 * f.hypervolume.value);
  EXPECT_GE(f.knee, 0);
  EXPECT_TRUE(f.stats.converged);
  for (const auto& p : f.points) EXPECT_EQ(p.status, bnb::SolveStatus::kOptimal);
}

TEST(ParetoJob, EveryPointReRunsWithDesignAndItsOverrides) {
  const auto& f = shipped_front().design;
  expect_points_rerun(f, kFront, 7, 1e-6);
}

TEST(ParetoJob, TargetsNoDroneReachesEndTheFrontAndSayWhere) {
  ParetoJobOptions o;
  o.objectives = "mass,flight-time";
  o.front.ranges = {{ParetoObjective::kFlightTime, 10.0, 90.0}};
  auto r = run_pareto(k40, kFront, o);
  ASSERT_TRUE(r && r->call.ok());
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront);
  bool said = false;
  for (const auto& e : r->design.ends) {
    if (e.objective == ParetoObjective::kFlightTime) {
      EXPECT_NEAR(e.value, shipped_front().design.points.back().values[1], 1e-9 * e.value);
      said = e.reason.find("out of reach") != std::string::npos && e.reason.find("90") != std::string::npos;
    }
  }
  EXPECT_TRUE(said) << "the front says that 90 min is out of reach and where it ends";
  // A floor no drone reaches: no front, status infeasible (exit 3), with the reason.
  o.front.ranges = {{ParetoObjective::kFlightTime, 80.0, std::nullopt}};
  auto none = run_pareto(k40, kFront, o);
  ASSERT_TRUE(none && none->call.ok());
  EXPECT_EQ(none->status(), pareto::FrontStatus::kInfeasible);
  EXPECT_EQ(none->outcome(), heliodrone::Outcome::kInfeasible);
  EXPECT_FALSE(none->design.infeasible_constraints.empty());
}

TEST(ParetoJob, BadObjectivesAreRefusedWithTheValidNames) {
  for (const char* bad : {"mass,speed", "mass", "mass,mass", "mass,flight-time,cost,payload", "mass,fleet-cost"}) {
    ParetoJobOptions o;
    o.objectives = bad;
    auto r = run_pareto(k40, kFront, o);
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->call.ok()) << bad;
    EXPECT_EQ(r->outcome(), heliodrone::Outcome::kInvalidInput) << bad;
  }
  ParetoJobOptions o;
  o.objectives = "mass,speed";
  auto r = run_pareto(k40, kFront, o);
  EXPECT_NE(r->call.message().find("thrust-margin"), std::string::npos) << r->call.message();
  // Coupled objectives need a field.
  o.objectives = "fleet-cost,field-time";
  r = run_pareto(k40, kFront, o);
  EXPECT_FALSE(r->call.ok());
}

// Under the data propulsion with the lipo battery (the default for new formulations):
// the front's points are the certified leaf solves the design job flies, its ends the
// single-objective optima, each point re-runs with `design`, and the header says what the leaf
// gap means; a payload front there starts at the lightest drone.
TEST(ParetoJob, AFrontUnderTheDataPropulsionAndLipoBatteryIsTheDesignJobs) {
  auto over = kFront;
  over.push_back({"physics.propulsion", "\"data\""});
  over.push_back({"design.batteries.model", "\"lipo\""});
  ParetoJobOptions o;
  o.objectives = "mass,flight-time";
  o.front.max_points = 30;
  auto r = run_pareto(k40, over, o);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_TRUE(r->call.ok()) << r->call.message();
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront) << r->design.message;
  const auto& f = r->design;
  ASSERT_GE(f.points.size(), 20u);
  auto single = [&](const std::vector<Override>& extra) {
    auto all = over;
    all.insert(all.end(), extra.begin(), extra.end());
    DesignJobOptions d;
    d.nlp = "none";
    d.explain = false;
    auto x = run_design(k40, all, d);
    if (!x || !x->has_design()) throw std::runtime_error("no design");
    return x->summary.objective;
  };
  // The lightest drone for 10 min, and the longest flight, as the design job finds them.
  EXPECT_NEAR(f.points.front().values[0], 1000 * single({{"design.objective", "\"min-mass\""}}), 1e-6);
  EXPECT_NEAR(f.points.front().values[1], 10.0, 1e-6);
  const double longest = single({{"design.objective", "\"max-flight-time\""}});
  EXPECT_NEAR(f.points.back().values[1], longest, 1e-4 * longest);
  // Shorter than under the thesis models (the data tables and the lipo pack are less optimistic).
  EXPECT_LT(longest, shipped_front().design.points.back().values[1] - 5.0);
  for (std::size_t i = 1; i < f.points.size(); ++i) EXPECT_LT(f.points[i - 1].values[1], f.points[i].values[1]);
  ASSERT_GE(f.segments.size(), 2u);
  ASSERT_EQ(f.switches.size(), f.segments.size() - 1);
  for (std::size_t i = 0; i < f.switches.size(); ++i) {
    EXPECT_EQ(f.switches[i].from, f.segments[i].combination);
    EXPECT_EQ(f.switches[i].to, f.segments[i + 1].combination);
  }
  EXPECT_TRUE(std::any_of(f.notes.begin(), f.notes.end(), [](const std::string& n) {
    return n.find("certified to a relative gap") != std::string::npos;
  }));
  expect_points_rerun(f, over, 6, 1e-4);  // capacities to the certified leaf gap
  // A payload front there (its leaves are two-variable certified solves): the lightest drone
  // carries the devices only, and is the min-mass design.
  auto four = over;
  four.push_back({"design.rotors", "[4]"});
  o.objectives = "mass,payload";
  o.front.max_points = 4;
  auto payload = run_pareto(k40, four, o);
  ASSERT_TRUE(payload && payload->call.ok());
  ASSERT_EQ(payload->status(), pareto::FrontStatus::kFront);
  EXPECT_EQ(payload->design.optimised, ParetoObjective::kPayload);
  EXPECT_NEAR(payload->design.points.front().values[1], 2800.0, 1e-3);
  EXPECT_NEAR(payload->design.points.front().values[0], f.points.front().values[0], 1e-6 * f.points.front().values[0]);
}

TEST(ParetoJob, APayloadFrontOnSteppedCapacitiesIsMadeOfCurves) {
  // thesis-40min (1000 mAh steps): at one capacity the payload grows with the mass limit, so
  // the stretches are curves. max-payload at 12560 g gives 2944.3 g, a point between listed
  // points that a segment holds (its combination, its mass range), and no listed point beats.
  ParetoJobOptions o;
  o.objectives = "mass,payload";
  auto r = run_pareto(k40, {}, o);
  ASSERT_TRUE(r && r->call.ok());
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront);
  const auto& f = r->design;
  EXPECT_FALSE(f.finite);
  EXPECT_FALSE(f.continuous);  // the capacity is stepped
  ASSERT_FALSE(f.segments.empty());
  for (const auto& s : f.segments) EXPECT_TRUE(s.continuous) << s.combination;
  for (const auto& sw : f.switches) EXPECT_TRUE(sw.resolved) << sw.value;
  auto d = run_design(k40, {{"design.objective", "\"max-payload\""}, {"design.constraints.max_auw_g", "12560"}},
                      DesignJobOptions{});
  ASSERT_TRUE(d && d->has_design());
  const double payload_g = d->summary.design->check.payload_kg * 1000.0;
  EXPECT_NEAR(payload_g, 2944.3, 0.05);
  for (const auto& p : f.points) {
    EXPECT_FALSE(p.values[0] <= 12560 && p.values[1] > payload_g + 1e-6)
        << p.values[0] << " g, " << p.values[1] << " g";
  }
  const auto holds = std::find_if(f.segments.begin(), f.segments.end(),
                                  [](const pareto::Segment& s) { return s.from[0] <= 12560 && s.to[0] >= 12560; });
  ASSERT_NE(holds, f.segments.end());
  EXPECT_EQ(holds->combination.substr(0, d->summary.design->label.size()), d->summary.design->label);
}

TEST(ParetoJob, TheHypervolumeCountsTheCurves) {
  // Each sampling's [value, upper] holds the front's measure, so a coarse and a fine sampling of
  // the same curves must overlap, the fine one inside a narrower bracket; a stepped front without
  // curves is its points.
  ParetoJobOptions o;
  o.objectives = "mass,payload";
  auto coarse = run_pareto(k40, {}, o);
  o.front.max_points = 300;
  o.front.hv_tolerance = 1e-6;
  auto fine = run_pareto(k40, {}, o);
  ASSERT_TRUE(coarse && coarse->call.ok() && fine && fine->call.ok());
  const auto& a = coarse->design.hypervolume;
  const auto& b = fine->design.hypervolume;
  ASSERT_EQ(a.reference, b.reference);
  EXPECT_TRUE(a.counts_curves);
  EXPECT_GT(a.value, a.points * (1 + 1e-6)) << "the curves dominate more than their points";
  EXPECT_GE(a.upper, a.value);
  EXPECT_NEAR(a.value, a.ours, 1e-9 * a.value);
  EXPECT_LE(b.value, a.upper * (1 + 1e-12));
  EXPECT_LE(a.value, b.upper * (1 + 1e-12));
  EXPECT_GE(b.value, a.value * (1 - 1e-12));
  EXPECT_LT(b.upper - b.value, 0.5 * (a.upper - a.value));
  EXPECT_LT((a.upper - a.value) / a.value, 0.05);
  o = {};
  o.objectives = "mass,flight-time";
  auto stepped = run_pareto(k40, {}, o);
  ASSERT_TRUE(stepped && stepped->call.ok());
  const auto& h = stepped->design.hypervolume;
  EXPECT_FALSE(h.counts_curves);
  EXPECT_EQ(h.value, h.points);
  EXPECT_EQ(h.upper, h.points);
}

TEST(ParetoJob, ThreeObjectivesAndThePayloadFront) {
  ParetoJobOptions o;
  o.objectives = "mass,flight-time,cost";
  o.front.max_points = 40;
  auto r = run_pareto(k40, kFront, o);
  ASSERT_TRUE(r && r->call.ok());
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront);
  EXPECT_GE(r->design.points.size(), 10u);
  EXPECT_NEAR(r->design.hypervolume.value, r->design.hypervolume.ours, 1e-9 * r->design.hypervolume.value);
  // Payload is the optimised objective wherever it is listed (its extra payload is max-payload's).
  o.objectives = "mass,payload";
  o.front.max_points = 30;
  r = run_pareto(k40, kFront, o);
  ASSERT_TRUE(r && r->call.ok());
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront);
  EXPECT_EQ(r->design.optimised, ParetoObjective::kPayload);
  EXPECT_NEAR(r->design.points.front().values[1], 2800.0, 1e-3) << "the lightest drone carries the devices only";
}

TEST(ParetoJob, CoupledFrontHoldsTheJointSearchsOptima) {
  const std::string f = kSource + "/formulations/thesis-heliostat-cleaning.toml";
  ParetoJobOptions o;
  o.objectives = "fleet-cost,field-time";
  o.max_drones = 2;
  auto r = run_pareto(f, {}, o);
  ASSERT_TRUE(r && r->call.ok()) << (r ? r->call.message() : r.error().to_string());
  ASSERT_EQ(r->status(), pareto::FrontStatus::kFront) << r->coupled_front.message;
  const auto& front = r->coupled_front;
  ASSERT_GE(front.points.size(), 2u);
  for (std::size_t i = 1; i < front.points.size(); ++i) {
    EXPECT_LT(front.points[i - 1].values[0], front.points[i].values[0]);
    EXPECT_GT(front.points[i - 1].values[1], front.points[i].values[1]);
  }
  for (const auto& p : front.points) {
    EXPECT_TRUE(p.point.feasible);
    ASSERT_TRUE(p.point.drone);
    EXPECT_NEAR(p.values[0], p.point.fleet_cost_usd, 1e-9);
  }
  // The cheapest fleet and the fastest field are the joint search's own optima.
  for (auto [objective, index] :
       {std::pair{JointObjective::kMinFleetCost, 0}, std::pair{JointObjective::kMinFieldTime, 1}}) {
    CoupledJobOptions co;
    co.joint_objective = objective;
    co.max_drones = 2;
    auto c = run_coupled(f, {}, co);
    ASSERT_TRUE(c && c->status == CoupledStatus::kDesign);
    ASSERT_TRUE(c->report.joint && c->report.joint->best);
    const double best = index == 0 ? front.points.front().values[0] : front.points.back().values[1];
    const double joint =
        index == 0 ? c->report.joint->best->fleet_cost_usd : c->report.joint->best->field_time_s / 3600;
    EXPECT_NEAR(best, joint, 1e-9 * joint) << to_string(objective);
  }
}

TEST(ParetoJob, OutputsAreWrittenWhole) {
  const fs::path dir = fs::path(::testing::TempDir()) / "pareto-out";
  fs::remove_all(dir);
  auto w = shipped_front().write_outputs(dir.string());
  ASSERT_TRUE(w) << w.error().to_string();
  for (const char* name : {"front.json", "front.csv", "front.svg", "front.dat", "front.gp"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  }
  std::ifstream in(dir / "front.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"objectives", "points", "segments", "switch_points", "hypervolume", "knee"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["points"].size(), shipped_front().design.points.size());
  EXPECT_TRUE(j["points"][0]["design"].contains("constraints"));
  EXPECT_TRUE(j["hypervolume"].contains("reference"));
  std::ifstream svg(dir / "front.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("flight time [min]"), std::string::npos);
  EXPECT_NE(text.find("switch points"), std::string::npos);
  EXPECT_NE(text.find("knee"), std::string::npos);
  // Nothing left beside them (no staging folder, no gnuplot log).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() || e.is_directory();
  EXPECT_EQ(files, 5);
}

}  // namespace
}  // namespace heliodrone::jobs
