// The thesis's Table 4.4 (docs/model.md section 1), reproduced from the shipped formulation with no
// catalogue: capacity exact; battery mass, all-up mass and power within 0.5 %; rpm within 1 %;
// torque within 3 %.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "formulation/formulation.hpp"
#include "sweep/sweep.hpp"

namespace heliodrone {
namespace {

struct ThesisRow {
  double target_min, diameter_in, pitch_in, battery_mAh, battery_g, auw_g, rpm, power_w, torque_nm;
};

// docs/model.md, "Thesis Table 4.4, part".
constexpr ThesisRow kTable44[] = {
    {30, 24, 7.7, 22000, 6059, 14922, 3623, 436, 0.97},  {30, 26, 8.4, 19000, 5404, 14267, 3004, 376, 1.01},
    {30, 28, 9.0, 17000, 4968, 13831, 2560, 333, 1.05},  {30, 30, 9.7, 15000, 4531, 13394, 2185, 296, 1.09},
    {40, 24, 7.7, 45000, 11080, 19943, 4189, 673, 1.29}, {40, 26, 8.4, 35000, 8897, 17760, 3352, 522, 1.25},
    {40, 28, 9.0, 29000, 7587, 16450, 2791, 432, 1.25},  {40, 30, 9.7, 25000, 6714, 15577, 2356, 372, 1.27},
};

SweepProblem thesis_problem() {
  auto f = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-table-4-4.toml");
  if (!f) ADD_FAILURE() << f.error().to_string();
  EXPECT_FALSE(f->needs_catalog());
  auto p = build_sweep(*f, nullptr);
  if (!p) ADD_FAILURE() << p.error().to_string();
  return *p;
}

const SweepRow* find_row(const SweepResult& r, double target, double diameter) {
  for (const auto& row : r.rows) {
    if (row.target_min && *row.target_min == target && row.diameter_in == diameter) return &row;
  }
  return nullptr;
}

void expect_within(double got, double want, double rel, const char* what, const ThesisRow& t) {
  EXPECT_LE(std::abs(got / want - 1), rel) << what << ": got " << got << ", thesis " << want << " (target "
                                           << t.target_min << " min, " << t.diameter_in << " in)";
}

TEST(Table44, ShippedFormulationReproducesEveryThesisRow) {
  const auto result = run_sweep(thesis_problem());
  for (const auto& t : kTable44) {
    const SweepRow* row = find_row(result, t.target_min, t.diameter_in);
    ASSERT_NE(row, nullptr) << t.target_min << " min, " << t.diameter_in << " in";
    ASSERT_TRUE(row->reached);
    EXPECT_DOUBLE_EQ(row->pitch_in, t.pitch_in);
    EXPECT_EQ(row->battery_mAh, t.battery_mAh) << t.target_min << " min, " << t.diameter_in << " in";
    expect_within(row->battery_g, t.battery_g, 0.005, "battery mass", t);
    expect_within(row->auw_g, t.auw_g, 0.005, "all-up mass", t);
    expect_within(row->power_w, t.power_w, 0.005, "power per motor", t);
    expect_within(row->rpm, t.rpm, 0.01, "rpm", t);
    expect_within(row->torque_nm, t.torque_nm, 0.03, "torque", t);
    EXPECT_GE(row->flight_time_min, t.target_min);
    EXPECT_TRUE(row->feasible);
  }
}

TEST(Table44, EachChosenCapacityIsTheSmallestThatReachesItsTarget) {
  auto problem = thesis_problem();
  problem.curve = true;
  const auto curve = run_sweep(problem);
  problem.curve = false;
  const auto chosen = run_sweep(problem);
  for (const auto& row : chosen.rows) {
    if (!row.reached) continue;
    for (const auto& point : curve.rows) {
      if (point.diameter_in == row.diameter_in && point.battery_mAh == row.battery_mAh - 1000) {
        EXPECT_LT(point.flight_time_min, *row.target_min) << row.diameter_in << " in";
      }
    }
  }
}

TEST(Table44, CurveHasEveryCapacityForEveryPropellerAndRisesOverThisRange) {
  auto problem = thesis_problem();
  problem.curve = true;
  const auto curve = run_sweep(problem);
  ASSERT_EQ(curve.rows.size(), 4u * 49u);
  EXPECT_TRUE(curve.notes.empty());
  for (std::size_t i = 0; i < curve.rows.size(); ++i) {
    EXPECT_FALSE(curve.rows[i].target_min.has_value());
    if (i % 49 == 0) {
      EXPECT_EQ(curve.rows[i].battery_mAh, 2000);
    } else {
      EXPECT_EQ(curve.rows[i].battery_mAh, curve.rows[i - 1].battery_mAh + 1000);
      // Below ~93 000 mAh the extra capacity outweighs the extra mass on this drone.
      EXPECT_GT(curve.rows[i].flight_time_min, curve.rows[i - 1].flight_time_min);
    }
  }
  EXPECT_EQ(curve.rows.back().battery_mAh, 50000);
}

TEST(Table44, UnreachableTargetsAreRowsWithANoteNeverDropped) {
  const auto result = run_sweep(thesis_problem());
  ASSERT_EQ(result.rows.size(), 5u * 4u);
  const SweepRow* row = find_row(result, 50, 24);
  ASSERT_NE(row, nullptr);
  EXPECT_FALSE(row->reached);
  EXPECT_FALSE(row->feasible);
  bool noted = false;
  for (const auto& n : result.notes) {
    noted = noted || n == "target 50 min, propeller 24x7.7: unreachable with 2000 to 50000 mAh (longest 41.0 min at "
                          "50000 mAh)";
  }
  EXPECT_TRUE(noted);
  // 50 min is reached only by the 30 in propeller.
  EXPECT_TRUE(find_row(result, 50, 30)->reached);
  EXPECT_FALSE(find_row(result, 50, 28)->reached);
}

TEST(Table44, MaxThrustPerPropellerAppliesTheTwoToOneCheck) {
  auto f = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-table-4-4.toml");
  ASSERT_TRUE(f.has_value());
  // 30 min, 24 in: AUW 14922 g, 3730.5 g per rotor; 2:1 needs 7461 g.
  f->sweep->propellers[0].max_thrust_g = 7400;
  f->sweep->propellers[1].max_thrust_g = 9000;
  f->sweep->targets_min = {30};
  auto p = build_sweep(*f, nullptr);
  ASSERT_TRUE(p.has_value());
  const auto r = run_sweep(*p);
  EXPECT_FALSE(find_row(r, 30, 24)->thrust_ok);
  EXPECT_FALSE(find_row(r, 30, 24)->feasible);
  EXPECT_NEAR(*find_row(r, 30, 24)->thrust_to_weight, 7400.0 / (14922.0 / 4), 1e-3);
  EXPECT_TRUE(find_row(r, 30, 26)->feasible);
  EXPECT_FALSE(find_row(r, 30, 28)->thrust_to_weight.has_value());
}

}  // namespace
}  // namespace heliodrone
