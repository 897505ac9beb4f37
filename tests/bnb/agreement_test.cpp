// Branch-and-bound against enumeration (the ground truth) on random synthetic instances, and
// every returned design re-checked independently with physics/sizing.hpp evaluate_hover.
#include <cmath>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "bnb/solver.hpp"

namespace heliodrone::bnb {
namespace {

struct Outcome {
  int instances = 0, infeasible = 0, optimal = 0;
  long node_nlps = 0, disagreements = 0;
};

void expect_agreement(std::uint64_t seed, const std::string& nlp, Outcome& tally) {
  const auto inst = testing::random_instance(seed, 20, 5);
  auto problem = testing::build_problem(inst);
  ASSERT_TRUE(problem) << problem.error().to_string();
  SolverOptions truth_opt;
  truth_opt.solver = SolverKind::kEnumerate;
  truth_opt.nlp = "none";
  const Summary truth = solve(*problem, truth_opt);
  SolverOptions bnb_opt;
  bnb_opt.nlp = nlp;
  bnb_opt.enumerate_below = 8;  // small, so the instances really branch
  const Summary found = solve(*problem, bnb_opt);
  ++tally.instances;
  tally.node_nlps += found.relaxation_nlps.total();
  tally.disagreements += found.nlp_disagreements;
  ASSERT_EQ(to_string(found.status), std::string(to_string(truth.status))) << inst.label << "\n" << found.full_report();
  ASSERT_NE(truth.status, SolveStatus::kLimit);
  if (truth.status == SolveStatus::kInfeasible) {
    ++tally.infeasible;
    EXPECT_FALSE(found.best.has_value());
    EXPECT_FALSE(found.infeasible_constraints.empty()) << inst.label;
    return;
  }
  ++tally.optimal;
  ASSERT_TRUE(found.best && truth.best);
  EXPECT_NEAR(found.objective, truth.objective, 1e-6 * std::max(1.0, std::abs(truth.objective)))
      << inst.label << "\nbnb: " << problem->describe(found.best->leaf)
      << "\nenum: " << problem->describe(truth.best->leaf) << "\n"
      << found.full_report();
  // Independent re-check of both designs.
  for (const Summary* s : {&truth, &found}) {
    const DesignCheck check = check_design(*problem, *s->best);
    ASSERT_TRUE(check.ok) << check.message;
    EXPECT_LE(check.worst_violation, 1e-7) << inst.label << " " << problem->describe(s->best->leaf);
    for (const auto& c : check.constraints) EXPECT_LE(c.violation, 1e-7) << inst.label << " " << c.name;
  }
  EXPECT_EQ(found.failed_nodes, 0) << inst.label;
  EXPECT_LE(found.gap, 1e-6);
}

TEST(BranchAndBound, AgreesWithEnumerationOn200RandomInstancesWithIpopt) {
  Outcome tally;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(seed);
    expect_agreement(seed, "ipopt", tally);
  }
  // The generator must produce both kinds, or the test proves little.
  EXPECT_GE(tally.infeasible, 10);
  EXPECT_GE(tally.optimal, 100);
  // The nodes really ran Ipopt, and it found the exact relaxed optimum every time.
  EXPECT_GE(tally.node_nlps, 200);
  EXPECT_EQ(tally.disagreements, 0);
}

TEST(BranchAndBound, AgreesWithEnumerationOn200RandomInstancesWithNlopt) {
  Outcome tally;
  for (std::uint64_t seed = 1001; seed <= 1200; ++seed) {
    SCOPED_TRACE(seed);
    expect_agreement(seed, "nlopt", tally);
  }
  EXPECT_GE(tally.infeasible, 10);
  EXPECT_GE(tally.optimal, 100);
  // SLSQP sometimes ends a max-payload node slightly infeasible and the NLP layer falls back
  // to its best feasible point, below the exact relaxed optimum; the bound takes the larger of
  // the two, so the answer is unaffected. Such nodes must stay rare.
  EXPECT_GE(tally.node_nlps, 200);
  EXPECT_LE(tally.disagreements, tally.node_nlps / 20) << tally.disagreements << " of " << tally.node_nlps;
}

TEST(BranchAndBound, AgreesWithEnumerationWithoutNlpOn100Instances) {
  Outcome tally;
  for (std::uint64_t seed = 5001; seed <= 5100; ++seed) {
    SCOPED_TRACE(seed);
    expect_agreement(seed, "none", tally);
  }
  EXPECT_GE(tally.optimal, 50);
}

TEST(BranchAndBound, SameInputSameAnswer) {
  const auto inst = testing::random_instance(77, 30, 6);
  auto problem = testing::build_problem(inst);
  ASSERT_TRUE(problem);
  SolverOptions opt;
  opt.enumerate_below = 4;
  const Summary a = solve(*problem, opt);
  const Summary b = solve(*problem, opt);
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.leaf_solves, b.leaf_solves);
  EXPECT_EQ(a.relaxation_nlps.total(), b.relaxation_nlps.total());
  if (a.best) {
    EXPECT_EQ(a.best->leaf.index, b.best->leaf.index);
    EXPECT_EQ(a.objective, b.objective);
    EXPECT_EQ(a.best->capacity_mAh, b.best->capacity_mAh);
  }
}

}  // namespace
}  // namespace heliodrone::bnb
