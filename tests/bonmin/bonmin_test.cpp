// Bonmin (the peer baseline) against exhaustive enumeration on small synthetic instances.
//
// What Bonmin can guarantee here: it is an NLP branch-and-bound on a nonconvex one-hot model, so
// its "optimal" is local. It must never return a design that breaks the constraints or beats the
// enumerated optimum (beyond solver tolerances), and never call an infeasible instance optimal.
// It may miss the best leaf or wrongly "prove" infeasibility (its root NLP can be locally
// infeasible); on most small instances it agrees, which the last assertion checks as a rate.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "bnb/problem.hpp"
#include "bnb/solver.hpp"
#include "bonmin/bonmin_solver.hpp"
#include "catalog/catalog_io.hpp"
#include "formulation/formulation.hpp"
#include "synth/synth.hpp"

namespace heliodrone::bonmin {
namespace {

struct Instance {
  Catalog catalog;
  DesignSpec spec;
  std::string label;
};

// Seeded, varied and small (48-96 leaves): objectives in turn, two rotor counts, sometimes two
// device counts, a capacity step, or an unreachable flight time (infeasible).
Instance small_instance(int seed) {
  Instance in;
  SynthOptions so;
  so.motors = 3;
  so.propellers = 4;
  so.propellers_per_motor = 2;
  so.escs = 2;
  so.seed = static_cast<std::uint64_t>(seed);
  in.catalog = synthesize_catalog(so);
  DesignSpec& d = in.spec;
  d.objective = static_cast<DesignObjective>(seed % 5);
  d.rotors = {4, 6};
  if (seed % 3 == 0) d.payload.devices = {1, 2};
  if (d.objective == DesignObjective::kMaxScreeningScore) {
    for (int k = 0; k < 5; ++k) d.screening_capacities_mAh.push_back(4000.0 + 4000.0 * k);
  }
  if (d.objective == DesignObjective::kMinMass || d.objective == DesignObjective::kMinCost ||
      d.objective == DesignObjective::kMaxPayload) {
    (void)d.constraints.enable(Constraint::kMinFlightTime, seed % 7 == 0 ? 400.0 : 15.0 + seed % 4 * 5.0);
  }
  if (seed % 4 == 0) d.batteries.capacity_step_mAh = 500;
  d.batteries.allow_extrapolation = true;  // as these instances were made before capacities were held to the packs
  in.label = "seed " + std::to_string(seed) + " " + to_string(d.objective);
  return in;
}

bnb::Summary enumerate(const bnb::Problem& problem) {
  bnb::SolverOptions options;
  options.solver = bnb::SolverKind::kEnumerate;
  options.nlp = "none";
  return bnb::solve(problem, options);
}

double relative_difference(double a, double b) { return std::abs(a - b) / std::max(1e-12, std::abs(b)); }

TEST(BonminBaseline, NeverBeatsOrContradictsEnumerationAndUsuallyAgrees) {
  constexpr int kInstances = 30;
  int agree = 0, bonmin_optimal = 0;
  std::ostringstream disagreements;
  for (int seed = 1; seed <= kInstances; ++seed) {
    const Instance in = small_instance(seed);
    auto problem = bnb::Problem::build(in.spec, design_parameters(in.spec, PhysicsConstants{}, PriceRules{}),
                                       in.catalog, in.label);
    ASSERT_TRUE(problem) << in.label << ": " << problem.error().message;
    const bnb::Summary truth = enumerate(*problem);
    ASSERT_NE(truth.status, bnb::SolveStatus::kLimit) << in.label;
    const bnb::Summary b = solve_with_bonmin(*problem);
    SCOPED_TRACE(in.label + ": bonmin " + b.message);

    if (truth.status == bnb::SolveStatus::kInfeasible) {
      EXPECT_NE(b.status, bnb::SolveStatus::kOptimal);
      EXPECT_FALSE(b.best.has_value());
    }
    if (b.best) {
      // Feasible for our model, and no better than the true optimum.
      EXPECT_LE(bnb::check_design(*problem, *b.best).worst_violation, 1e-6);
      ASSERT_TRUE(truth.best.has_value());
      const auto sense = problem->setup().objective;
      EXPECT_LE(to_score(sense, b.objective), to_score(sense, truth.objective) + 1e-6 * std::abs(truth.objective));
    }
    if (b.status == bnb::SolveStatus::kOptimal) ++bonmin_optimal;
    const bool same = b.status == truth.status && (truth.status != bnb::SolveStatus::kOptimal ||
                                                   relative_difference(b.objective, truth.objective) <= 1e-6);
    if (same)
      ++agree;
    else
      disagreements << "\n  " << in.label << ": enumeration " << to_string(truth.status) << " " << truth.objective
                    << ", bonmin " << to_string(b.status) << " " << b.objective << " (" << b.message << ")";
  }
  std::printf("[ bonmin   ] %d of %d agree with enumeration, %d reported optimal%s\n", agree, kInstances,
              bonmin_optimal, disagreements.str().c_str());
  // Observed with Debian's Bonmin 1.8.9: 27 of 30 agree; the other three are local optima (two
  // max-payload, one min-cost). Allow some slack for other builds, not much.
  EXPECT_GE(agree, 24) << "disagreements:" << disagreements.str();
  EXPECT_GE(bonmin_optimal, 20);
}

TEST(BonminBaseline, AgreesWithEnumerationOnAFlightTimeInstanceWithSos1) {
  const Instance in = small_instance(5);  // max flight time, 48 leaves
  auto problem =
      bnb::Problem::build(in.spec, design_parameters(in.spec, PhysicsConstants{}, PriceRules{}), in.catalog, in.label);
  ASSERT_TRUE(problem);
  const bnb::Summary truth = enumerate(*problem);
  ASSERT_EQ(truth.status, bnb::SolveStatus::kOptimal);
  for (bool sos1 : {false, true}) {
    BonminOptions options;
    options.sos1 = sos1;
    const bnb::Summary b = solve_with_bonmin(*problem, options);
    ASSERT_EQ(b.status, bnb::SolveStatus::kOptimal) << b.message;
    ASSERT_TRUE(b.best.has_value());
    EXPECT_NEAR(b.objective, truth.objective, 1e-6 * truth.objective) << "sos1 " << sos1;
    EXPECT_EQ(b.best->leaf.index, truth.best->leaf.index) << "sos1 " << sos1;
    EXPECT_NEAR(b.best->capacity_mAh, truth.best->capacity_mAh, 1e-3 * truth.best->capacity_mAh);
  }
}

TEST(BonminBaseline, AnAbortInsideBonminEndsOnlyTheChildProcess) {
  // B-BB's implicit nlp-strong-branching trips a Cbc assertion (abort) on this pure-binary
  // screening model with Debian's Bonmin 1.8.9; the isolation must turn that into kLimit.
  const Instance in = small_instance(1);
  auto problem =
      bnb::Problem::build(in.spec, design_parameters(in.spec, PhysicsConstants{}, PriceRules{}), in.catalog, in.label);
  ASSERT_TRUE(problem);
  BonminOptions options;
  options.variable_selection = "nlp-strong-branching";
  options.fallback_variable_selections.clear();
  const bnb::Summary b = solve_with_bonmin(*problem, options);
  if (b.message.find("aborted") != std::string::npos) {
    EXPECT_EQ(b.status, bnb::SolveStatus::kLimit);
    EXPECT_FALSE(b.best.has_value());
    EXPECT_NE(b.message.find("signal 6"), std::string::npos) << b.message;
  } else {
    // Another Bonmin build that does not abort: then it must agree with enumeration.
    const bnb::Summary truth = enumerate(*problem);
    ASSERT_EQ(b.status, truth.status) << b.message;
    EXPECT_NEAR(b.objective, truth.objective, 1e-6 * std::abs(truth.objective));
  }
}

TEST(BonminBaseline, FallsBackToAnotherBranchingRuleAfterAnAbort) {
  const Instance in = small_instance(1);
  auto problem =
      bnb::Problem::build(in.spec, design_parameters(in.spec, PhysicsConstants{}, PriceRules{}), in.catalog, in.label);
  ASSERT_TRUE(problem);
  const bnb::Summary truth = enumerate(*problem);
  BonminOptions options;
  options.variable_selection = "nlp-strong-branching";  // aborts here (see above)
  const bnb::Summary b = solve_with_bonmin(*problem, options);
  ASSERT_EQ(b.status, truth.status) << b.message;
  EXPECT_NEAR(b.objective, truth.objective, 1e-6 * std::abs(truth.objective)) << b.message;
}

TEST(BonminBaseline, AgreesWithEnumerationOnTheThesisFormulations) {
  // thesis-40min also exercises the fallback: strong-branching segfaults in Cbc there.
  for (const char* name : {"thesis-reference", "thesis-40min"}) {
    const std::string path = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/" + name + ".toml";
    auto f = load_formulation(path);
    ASSERT_TRUE(f) << path << ": " << f.error().message;
    auto catalog = load_catalog(f->catalog_dir);
    ASSERT_TRUE(catalog) << catalog.error().message;
    auto problem = bnb::Problem::build(*f, *catalog);
    ASSERT_TRUE(problem) << problem.error().message;
    const bnb::Summary truth = enumerate(*problem);
    ASSERT_EQ(truth.status, bnb::SolveStatus::kOptimal) << name;
    const bnb::Summary b = solve_with_bonmin(*problem);
    ASSERT_EQ(b.status, bnb::SolveStatus::kOptimal) << name << ": " << b.message;
    EXPECT_NEAR(b.objective, truth.objective, 1e-6 * truth.objective) << name << ": " << b.message;
    EXPECT_LE(bnb::check_design(*problem, *b.best).worst_violation, 1e-6) << name;
  }
}

TEST(BonminBaseline, ReportsAnEmptyDomainAsInfeasibleWithoutRunningBonmin) {
  Instance in = small_instance(5);
  in.spec.motors.kv_min = 1e6;  // no motor passes the filter
  auto problem =
      bnb::Problem::build(in.spec, design_parameters(in.spec, PhysicsConstants{}, PriceRules{}), in.catalog, in.label);
  if (!problem) GTEST_SKIP() << "the builder refuses an empty domain itself: " << problem.error().message;
  const bnb::Summary b = solve_with_bonmin(*problem);
  EXPECT_EQ(b.status, bnb::SolveStatus::kInfeasible) << b.message;
  EXPECT_FALSE(b.best.has_value());
}

}  // namespace
}  // namespace heliodrone::bonmin
