#include "pareto/coupled_front.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <set>

#include <fmt/format.h>

#include "core/error.hpp"
#include "pareto/front_math.hpp"

namespace heliodrone::pareto {

double coupled_value(ParetoObjective o, const PointEvaluation& p) {
  switch (o) {
    case ParetoObjective::kFleetCost:
      return p.fleet_cost_usd;
    case ParetoObjective::kFieldTime:
      return p.field_time_s / 3600.0;
    case ParetoObjective::kDrones:
      return p.drones;
    case ParetoObjective::kDevices:
      return static_cast<double>(p.drones) * p.devices;
    default:
      break;
  }
  throw_input_error(SourcePos{"(options)", 0, 0, "objectives"},
                    fmt::format("{} is a design objective, not one of the coupled model's", to_string(o)));
}

CoupledFront coupled_front(const Field& field, const PathParams& path, const CoupledSpec& spec_in, DroneSizer& sizer,
                           const std::vector<ParetoObjective>& objectives,
                           const std::optional<std::vector<double>>& reference,
                           const std::function<void(const JointProgress&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  CoupledFront out;
  out.objectives = objectives;
  const std::size_t m = objectives.size();
  if (m < 2 || m > 3)
    throw_input_error(SourcePos{"(options)", 0, 0, "objectives"}, "a front needs two or three objectives");
  for (auto o : objectives) (void)coupled_value(o, PointEvaluation{});
  if (reference && reference->size() != m) {
    throw_input_error(SourcePos{"(options)", 0, 0, "reference"}, "the reference point needs one value per objective");
  }

  // Every feasible point is scored, but only the ones no other beats are kept in full: a point
  // holds its two flight-path runs, and a plant with hundreds of drones evaluates some 10^5 of them.
  // Exact dominance is transitive, so pruning between the searches keeps the final front's members.
  std::vector<PointEvaluation> seen;
  std::vector<Vec> ys;
  long feasible = 0;
  Vec lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
  JointObserver observer;
  observer.evaluate_all = true;
  observer.on_point = [&](const PointEvaluation& p) {
    if (!p.feasible || !p.drone) return;
    ++feasible;
    Vec y;
    for (std::size_t j = 0; j < m; ++j) {
      y.push_back(to_min_form(objectives[j], coupled_value(objectives[j], p)));
      lo[j] = std::min(lo[j], y[j]);
      hi[j] = std::max(hi[j], y[j]);
    }
    seen.push_back(p);
    ys.push_back(std::move(y));
  };
  const auto prune = [&] {
    const auto keep = nondominated(ys, Vec(m, 0.0));
    std::vector<PointEvaluation> s;
    std::vector<Vec> y;
    for (auto k : keep) s.push_back(std::move(seen[k])), y.push_back(std::move(ys[k]));
    seen = std::move(s);
    ys = std::move(y);
  };
  JointResult joint;
  for (int n = 1; n <= spec_in.max_drones; ++n) {
    // Exactly n drones at every point (the min-field-time search flies max_drones), the cheapest
    // drone for each (the loop's objective serves min-field-time).
    CoupledSpec spec = spec_in;
    spec.max_drones = n;
    spec.joint = true;
    spec.joint_objective = JointObjective::kMinFieldTime;
    spec.design_objective = DesignObjective::kMinCost;
    CoupledEvaluator ev(field, path, spec, sizer);
    const JointResult r = run_joint_search(ev, nullptr, progress, &observer);
    joint.evaluated += r.evaluated;
    joint.path_runs += r.path_runs;
    joint.drone_solves += r.drone_solves;
    if (n == spec_in.max_drones) joint.notes = r.notes;
    prune();
  }
  out.evaluated = joint.evaluated;
  out.feasible = feasible;
  out.path_runs = joint.path_runs;
  out.drone_solves = joint.drone_solves;
  for (const auto& n : joint.notes) out.notes.push_back(n);
  if (seen.empty()) {
    out.status = FrontStatus::kInfeasible;
    out.message = fmt::format("none of the {} points of the coupled model the joint search evaluated is feasible",
                              joint.evaluated);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }

  Vec tol(m);
  for (std::size_t j = 0; j < m; ++j) tol[j] = 1e-9 * std::max(hi[j] - lo[j], 1e-9);
  auto keep = nondominated(ys, tol);
  std::sort(keep.begin(), keep.end(), [&](std::size_t a, std::size_t b) {
    for (std::size_t j = 0; j < m; ++j) {
      const double va = from_min_form(objectives[j], ys[a][j]), vb = from_min_form(objectives[j], ys[b][j]);
      if (va != vb) return va < vb;
    }
    return false;
  });
  std::set<std::string> drones;
  std::vector<Vec> front_y;
  for (auto k : keep) {
    CoupledFrontPoint fp;
    for (std::size_t j = 0; j < m; ++j) fp.values.push_back(from_min_form(objectives[j], ys[k][j]));
    fp.point = seen[k];
    drones.insert(seen[k].drone->label);
    out.points.push_back(std::move(fp));
    front_y.push_back(ys[k]);
  }
  out.combinations = static_cast<int>(drones.size());
  Vec ref;
  if (reference) {
    for (std::size_t j = 0; j < m; ++j) ref.push_back(to_min_form(objectives[j], (*reference)[j]));
  } else {
    ref = default_reference(front_y);
  }
  out.hypervolume.value = pagmo_hypervolume(front_y, ref, &out.hypervolume.by);
  out.hypervolume.ours = hypervolume(front_y, ref);
  out.hypervolume.points = out.hypervolume.upper = out.hypervolume.value;  // a finite set: no curves
  for (std::size_t j = 0; j < m; ++j) out.hypervolume.reference.push_back(from_min_form(objectives[j], ref[j]));
  out.knee = knee_index(front_y);

  if (m == 2) {
    // Runs of one drone along the first objective; the grid is enumerated, so each switch lies
    // exactly at the first point of the next run.
    std::size_t start = 0;
    while (start < out.points.size()) {
      std::size_t end = start;
      const std::string label = out.points[start].point.drone->label;
      while (end + 1 < out.points.size() && out.points[end + 1].point.drone->label == label) ++end;
      Segment s;
      s.combination = label;
      s.continuous = false;
      s.points = static_cast<int>(end - start + 1);
      s.from = out.points[start].values;
      s.to = out.points[end].values;
      // The capacities its own points span (a run of one drone can resize its pack from point to point).
      s.capacity_from_mAh = s.capacity_to_mAh = out.points[start].point.drone->capacity_mAh;
      for (std::size_t k = start; k <= end; ++k) {
        s.capacity_from_mAh = std::min(s.capacity_from_mAh, out.points[k].point.drone->capacity_mAh);
        s.capacity_to_mAh = std::max(s.capacity_to_mAh, out.points[k].point.drone->capacity_mAh);
      }
      // Drawn through its points (from and to alone would cut the corners of the steps).
      for (std::size_t k = start; k <= end; ++k) s.curve.push_back(out.points[k].values);
      out.segments.push_back(s);
      if (end + 1 < out.points.size()) {
        SwitchPoint sw;
        sw.objective = objectives[0];
        sw.value = out.points[end + 1].values[0];
        sw.tolerance = 0;
        sw.from = label;
        sw.to = out.points[end + 1].point.drone->label;
        sw.before = out.points[end].values;
        sw.after = out.points[end + 1].values;
        sw.jump = true;
        out.switches.push_back(sw);
      }
      start = end + 1;
    }
  } else {
    out.notes.push_back("segments and switch points are given for two-objective fronts");
  }
  out.notes.push_back(
      fmt::format("every point of the joint search's grid was evaluated with 1 to {} drones ({} points, "
                  "{} feasible); the front is exact over that grid (water between its steps is not "
                  "searched)",
                  spec_in.max_drones, joint.evaluated, feasible));
  out.status = FrontStatus::kFront;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace heliodrone::pareto
