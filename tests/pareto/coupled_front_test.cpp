// The coupled front against every point of the joint search's grid, enumerated by the search
// itself with an observer that prunes nothing: every front point is an evaluated feasible point,
// no evaluated point dominates one, and every non-dominated evaluated point is on the front.
#include <gtest/gtest.h>

#include "catalog/catalog_io.hpp"
#include "formulation/field_section.hpp"
#include "formulation/formulation.hpp"
#include "jobs/coupled_job.hpp"
#include "pareto/coupled_front.hpp"
#include "pareto/front_math.hpp"

namespace heliodrone::pareto {
namespace {

TEST(CoupledFront, IsTheNonDominatedSetOfEveryEvaluatedPoint) {
  auto f = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-heliostat-cleaning.toml", {});
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_TRUE(f->field);
  std::optional<Catalog> catalog;
  if (auto c = load_catalog(f->catalog_dir)) catalog = std::move(*c);
  CoupledSpec spec = f->coupled.value_or(CoupledSpec{});
  spec.prices = f->prices;
  spec.max_drones = 2;
  auto sizer = jobs::make_coupled_sizer(*f, spec, catalog ? &*catalog : nullptr, jobs::CoupledJobOptions{});
  const Field field = build_field(*f->field);
  const std::vector<ParetoObjective> objs{ParetoObjective::kFleetCost, ParetoObjective::kFieldTime};
  const CoupledFront front = coupled_front(field, f->field->path, spec, *sizer, objs);
  ASSERT_EQ(front.status, FrontStatus::kFront) << front.message;

  // The enumeration: each fleet size's whole grid, every feasible point kept.
  std::vector<Vec> all;
  JointObserver observer;
  observer.evaluate_all = true;
  observer.on_point = [&](const PointEvaluation& p) {
    if (p.feasible && p.drone) all.push_back({coupled_value(objs[0], p), coupled_value(objs[1], p)});
  };
  for (int n = 1; n <= spec.max_drones; ++n) {
    CoupledSpec s = spec;
    s.max_drones = n;
    s.joint = true;
    s.joint_objective = JointObjective::kMinFieldTime;
    s.design_objective = DesignObjective::kMinCost;
    CoupledEvaluator ev(field, f->field->path, s, *sizer);
    (void)run_joint_search(ev, nullptr, {}, &observer);
  }
  ASSERT_GT(all.size(), front.points.size());
  EXPECT_EQ(front.feasible, static_cast<long>(all.size()));

  const Vec tol{1e-9, 1e-9};
  std::vector<Vec> ours;
  for (const auto& p : front.points) ours.push_back(p.values);
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_TRUE(std::any_of(
        all.begin(), all.end(),
        [&](const Vec& a) { return weakly_dominates(a, ours[i], tol) && weakly_dominates(ours[i], a, tol); }))
        << "front point " << i << " is an evaluated point";
    for (const auto& a : all) EXPECT_FALSE(dominates(a, ours[i], tol)) << "front point " << i;
  }
  for (std::size_t k : nondominated(all, Vec{0.0, 0.0})) {
    EXPECT_TRUE(std::any_of(ours.begin(), ours.end(), [&](const Vec& y) { return weakly_dominates(y, all[k], tol); }))
        << "evaluated point " << all[k][0] << " USD, " << all[k][1] << " h is not covered";
  }
  // The stepped segments run through their points, in order (the plot draws their curves), and
  // cover the front once.
  std::size_t at = 0;
  for (const auto& seg : front.segments) {
    ASSERT_EQ(seg.curve.size(), static_cast<std::size_t>(seg.points)) << seg.combination;
    for (const auto& v : seg.curve) {
      ASSERT_LT(at, ours.size());
      EXPECT_EQ(v, ours[at]) << seg.combination;
      EXPECT_EQ(front.points[at].point.drone->label, seg.combination);
      // Its capacity range spans its own points' packs.
      EXPECT_GE(front.points[at].point.drone->capacity_mAh, seg.capacity_from_mAh) << seg.combination;
      EXPECT_LE(front.points[at].point.drone->capacity_mAh, seg.capacity_to_mAh) << seg.combination;
      ++at;
    }
  }
  EXPECT_EQ(at, ours.size());
  EXPECT_NEAR(front.hypervolume.value,
              hypervolume(ours,
                          [&] {
                            Vec r;
                            for (std::size_t j = 0; j < objs.size(); ++j) r.push_back(front.hypervolume.reference[j]);
                            return r;
                          }()),
              1e-9 * front.hypervolume.value);
}

}  // namespace
}  // namespace heliodrone::pareto
