// The optimiser under the data, motor and lipo models: branch-and-bound against enumeration on
// random synthetic instances of each model (both use the certified leaf solve), and the
// returned designs re-checked under the model.
#include <cmath>

#include <gtest/gtest.h>

#include "bnb/random_instances.hpp"
#include "bnb/solver.hpp"

namespace heliodrone::bnb {
namespace {

TEST(FlightModels, BranchAndBoundAgreesWithEnumeration) {
  for (const auto& m : testing::kModelChoices) {
    if (m.propulsion == PropulsionKind::kMomentum && m.battery == BatteryKind::kThesis) continue;  // bnb_test
    int optimal = 0, infeasible = 0;
    double t_enum = 0, t_bnb = 0;
    long leaves_enum = 0, leaves_bnb = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const auto inst = testing::with_models(testing::random_instance(seed, 4, 2), m);
      auto problem = testing::build_problem(inst);
      ASSERT_TRUE(problem) << problem.error().to_string();
      const auto [truth, found] = testing::enumerate_and_branch(*problem);
      t_enum += truth.seconds_total;
      t_bnb += found.seconds_total;
      leaves_enum += truth.leaf_solves;
      leaves_bnb += found.leaf_solves;
      ASSERT_EQ(to_string(found.status), std::string(to_string(truth.status))) << inst.label << "\n"
                                                                               << found.full_report();
      if (truth.status == SolveStatus::kInfeasible) {
        ++infeasible;
        continue;
      }
      ++optimal;
      EXPECT_NEAR(found.objective, truth.objective, 1e-6 * std::max(1.0, std::abs(truth.objective)))
          << inst.label << "\nbnb: " << problem->describe(found.best->leaf)
          << "\nenum: " << problem->describe(truth.best->leaf);
      for (const Summary* s : {&truth, &found}) {
        const DesignCheck check = check_design(*problem, *s->best);
        ASSERT_TRUE(check.ok) << check.message;
        EXPECT_LE(check.worst_violation, 1e-7) << inst.label;
      }
      EXPECT_EQ(truth.uncertified_leaves, 0) << inst.label;
    }
    std::printf("[ %s ] %d optimal, %d infeasible; enumerate %.3f s (%ld leaves), bnb %.3f s (%ld leaves)\n", m.name,
                optimal, infeasible, t_enum, leaves_enum, t_bnb, leaves_bnb);
  }
}

}  // namespace
}  // namespace heliodrone::bnb
