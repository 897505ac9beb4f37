#include "pareto/design_front.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

#include <fmt/format.h>

#include "bnb/leaf_solve.hpp"
#include "core/error.hpp"
#include "core/options.hpp"
#include "nlp/nlp.hpp"
#include "pareto/front_math.hpp"

namespace heliodrone::pareto {

const char* to_string(FrontStatus s) {
  switch (s) {
    case FrontStatus::kFront:
      return "front";
    case FrontStatus::kInfeasible:
      return "infeasible";
    case FrontStatus::kFailed:
      return "failed";
  }
  return "?";
}

std::string FrontOptions::validate() const {
  for (auto why :
       {check_option("pareto.points", max_points), check_option("pareto.hv_tolerance", hv_tolerance),
        check_option("pareto.switch_tolerance", switch_tolerance), check_option("pareto.time_limit_s", time_limit_s),
        check_option("pareto.nlp", nlp), check_option("pareto.active_tolerance", active_tolerance)}) {
    if (!why.empty()) return why;
  }
  for (const auto& r : ranges) {
    if ((r.lo && !std::isfinite(*r.lo)) || (r.hi && !std::isfinite(*r.hi)) || (r.lo && r.hi && *r.lo > *r.hi)) {
      return fmt::format("range of {}: needs finite numbers with lo <= hi", to_string(r.objective));
    }
  }
  return "";
}

std::vector<double> objective_values(const bnb::Problem& problem, const bnb::DesignPoint& point,
                                     const std::vector<ParetoObjective>& objectives) {
  DesignProperties<double> props;
  std::vector<double> out;
  if (!problem.leaf_properties(point.leaf, props)) {
    out.assign(objectives.size(), std::numeric_limits<double>::quiet_NaN());
    return out;
  }
  DesignState<double> s;
  if (problem.closed_form()) {
    s = bnb::state_at(props, problem.leaf_setup(point.leaf), problem.constants(), point.capacity_mAh,
                      point.extra_payload_kg);
  } else {
    // The state the certified leaf solve scores (model/flight_model.hpp), with its full-throttle
    // thrust at the end-of-flight voltage.
    const auto fp = flight_point<double>(problem.flight_leaf(point.leaf, props, problem.setup().limits),
                                         point.capacity_mAh, point.extra_payload_kg);
    if (!fp.ok) {
      out.assign(objectives.size(), std::numeric_limits<double>::quiet_NaN());
      return out;
    }
    props = fp.props;
    s = fp.state;
  }
  for (auto o : objectives) {
    const auto& d = pareto_objective_def(o);
    out.push_back(objective_value(d.design, props, s) * d.factor);
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A finite front's search stops here (the time limit usually comes first); what it found is
// then said to be incomplete.
constexpr int kFinitePointCap = 100000;

struct Pt {
  bnb::DesignPoint point;
  Vec y;  // minimisation form, internal order
  bnb::DesignRecord record;
  bnb::SolveStatus status = bnb::SolveStatus::kOptimal;
  double gap = 0;
  std::vector<std::pair<std::string, std::string>> reproduce;
  bool member = false;   // on the front (returned by a settled solve of the optimised objective)
  double e_max = -kInf;  // 2-D: the loosest epsilon it was returned at (it is optimal from its own value up to it)
};

enum class Outcome { kFound, kCutoff, kInfeasible, kLimit };
struct SolveResult {
  Outcome outcome = Outcome::kLimit;
  int index = -1;
  // Every leaf that could tie with the optimum (within 1e-9 relative, wider than settle()'s cut
  // for every objective's units) is known: the branch-and-bound's Summary::tied_leaves, when
  // the leaf has one design per value of the objective (so only other leaves can tie).
  bool ties_known = false;
  std::vector<bnb::Leaf> tied_leaves;
};

// Objectives where a leaf's designs differ in value (capacity <-> mass is one to one; equal
// flight times on both sides of the peak differ in mass): not cost (a free battery), payload
// (two variables) or the screening score.
bool one_design_per_value(DesignObjective o) {
  return o == DesignObjective::kMinMass || o == DesignObjective::kMinEmptyMass ||
         o == DesignObjective::kMaxFlightTime || o == DesignObjective::kMaxThrustMargin;
}

bool same_design(const bnb::DesignPoint& a, const bnb::DesignPoint& b) {
  auto near = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max({1.0, std::abs(x), std::abs(y)}); };
  return a.leaf == b.leaf && near(a.capacity_mAh, b.capacity_mAh) && near(a.extra_payload_kg, b.extra_payload_kg);
}

// A limit in a constraint's own direction, the tighter of `native` and what is there. False when
// the limit cannot be met by any design (outside the constraint's range on the strict side).
bool tighten(ConstraintLimits& limits, Constraint c, double native) {
  const auto& d = constraint_def(c);
  auto& s = limits.setting(c);
  double lim = native;
  if (s.enabled) lim = d.sense == Sense::kAtLeast ? std::max(s.limit, native) : std::min(s.limit, native);
  const Range& r = d.limit_range;
  if (!r.contains(lim)) {
    const bool below = lim < r.lo || (r.lo_open && lim <= r.lo);
    // ">= something below the range" and "<= something above it" bind nothing; the other way no design meets.
    if ((d.sense == Sense::kAtLeast && below) || (d.sense == Sense::kAtMost && !below)) return true;
    return false;
  }
  s.enabled = true;
  s.limit = lim;
  return true;
}

class Engine {
 public:
  Engine(bnb::Problem& pb, const std::vector<ParetoObjective>& user, const FrontOptions& o)
      : pb_(pb), user_(user), opt_(o), formulation_(pb.parameters()), start_(Clock::now()) {
    // The optimised objective: payload when listed (its extra payload is a variable of
    // max-payload only), else the first.
    int primary = 0;
    for (std::size_t i = 0; i < user.size(); ++i) {
      if (user[i] == ParetoObjective::kPayload) primary = static_cast<int>(i);
    }
    to_user_.push_back(primary);
    for (int i = 0; i < static_cast<int>(user.size()); ++i) {
      if (i != primary) to_user_.push_back(i);
    }
    for (int u : to_user_) obj_.push_back(user[static_cast<std::size_t>(u)]);
    m_ = obj_.size();
    base_ = formulation_;
    good_end_.assign(m_, -kInf);  // min-form: the sweep goes no further toward the ideal than this
    for (const auto& r : o.ranges) {
      const auto it = std::find(obj_.begin(), obj_.end(), r.objective);
      if (it == obj_.end()) {
        throw_input_error(SourcePos{"(options)", 0, 0, "range"},
                          fmt::format("range of {}: not an objective of this front", to_string(r.objective)));
      }
      const std::size_t j = static_cast<std::size_t>(it - obj_.begin());
      const auto& d = pareto_objective_def(r.objective);
      // The bound the constraint holds: lo for maximised objectives, hi for minimised ones.
      const std::optional<double> hard = d.maximised ? r.lo : r.hi;
      const std::optional<double> soft = d.maximised ? r.hi : r.lo;
      if (hard && !tighten(base_.limits, d.constraint, *hard)) {
        throw_input_error(
            SourcePos{"(options)", 0, 0, "range"},
            fmt::format("range of {}: {} is outside what its constraint {} allows ({})", d.name, *hard,
                        constraint_def(d.constraint).key, constraint_def(d.constraint).limit_range.to_string()));
      }
      if (soft) good_end_[j] = to_min_form(r.objective, *soft);
    }
    scale_.assign(m_, 0.0);
    continuous_ = !(formulation_.capacity_step_mAh > 0);
    // Stepped capacities make the front a finite set of points, unless payload is an objective
    // (its extra payload is continuous at every capacity).
    finite_ = !continuous_ && std::find(obj_.begin(), obj_.end(), ParetoObjective::kPayload) == obj_.end();
    // What varies along a stretch of a two-objective front: with a payload objective the extra
    // payload is continuous at every capacity (stepped or not), so stretches are curves.
    curves_ = !finite_;
    if (!pb.closed_form()) {
      // The leaf curves are solved as the branch-and-bound solves its leaves (same local NLP and
      // certified gap), so a curve and the front points on it agree.
      const bnb::SolverOptions defaults;
      leaf_options_.relative_tolerance = defaults.leaf_relative_gap;
      leaf_nlp_ = nlp::make_solver(defaults.leaf_nlp);
      leaf_options_.local = leaf_nlp_.get();
    }
  }

  ~Engine() { (void)pb_.set_parameters(formulation_); }

  DesignFront run();

 private:
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  bool out_of_time() const { return elapsed() > opt_.time_limit_s; }
  double tol(std::size_t j) const { return scale_[j] > 0 ? 1e-9 * scale_[j] : 1e-12; }

  // The scalarised problem: optimise obj_[p], each other objective j with a finite eps[j] held by
  // its constraint (min-form: y_j <= eps[j]).
  bool params_for(std::size_t p, const Vec& eps, DesignParameters& prm) const {
    prm = base_;
    prm.objective = pareto_objective_def(obj_[p]).design;
    for (std::size_t j = 0; j < m_; ++j) {
      if (j == p || !std::isfinite(eps[j])) continue;
      const auto& d = pareto_objective_def(obj_[j]);
      if (!tighten(prm.limits, d.constraint, from_min_form(obj_[j], eps[j]))) return false;
    }
    return true;
  }

  std::vector<std::pair<std::string, std::string>> reproduce(const DesignParameters& prm, const Pt& pt) const {
    std::vector<std::pair<std::string, std::string>> out;
    out.emplace_back("design.objective", fmt::format("\"{}\"", to_string(prm.objective)));
    for (auto o : obj_) {
      const Constraint c = pareto_objective_def(o).constraint;
      const auto& now = prm.limits.setting(c);
      const auto& was = formulation_.limits.setting(c);
      if (!now.enabled || (was.enabled && was.limit == now.limit)) continue;
      // The reader sets min_flight_time_min from required_flight_time_min last: use that key.
      const std::string key = c == Constraint::kMinFlightTime
                                  ? "design.required_flight_time_min"
                                  : std::string("design.constraints.") + constraint_def(c).key;
      out.emplace_back(key, fmt::format("{:.17g}", now.limit));
    }
    if (objective_def(prm.objective).needs_flight_time && !prm.limits.on(Constraint::kMinFlightTime)) {
      // The formulation reader wants a required flight time for this objective; one just below the
      // point's own keeps it optimal (it was optimal without one) and binds nothing it needs.
      const double ft = pt.record.check.flight_time_min;
      out.emplace_back("design.required_flight_time_min",
                       fmt::format("{:.6f}", std::floor(ft * 1e6 * (1 - 1e-9)) / 1e6));
    }
    return out;
  }

  SolveResult solve(std::size_t p, const Vec& eps, const std::vector<bnb::Leaf>& incumbents,
                    std::optional<double> cutoff_y) {
    SolveResult res;
    DesignParameters prm;
    if (!params_for(p, eps, prm)) {
      res.outcome = Outcome::kInfeasible;
      return res;
    }
    if (auto st = pb_.set_objective_and_limits(prm.objective, prm.limits); !st) throw HeliodroneError(st.error());
    bnb::SolverOptions so;
    so.nlp = opt_.nlp;
    // So that Summary::tied_leaves can spare settle() its solve (used under the closed form only:
    // elsewhere the extra leaves would be certified NLP solves for nothing).
    so.tie_enumerate_below = pb_.closed_form() ? 256 : 0;
    so.time_limit_s = std::max(1.0, opt_.time_limit_s - elapsed());
    so.active_tolerance = opt_.active_tolerance;
    so.describe_designs = false;  // described below, once per new point
    for (const auto& l : incumbents) so.incumbents.push_back(bnb::DesignPoint{l, 0, 0, 0});
    const auto& pd = pareto_objective_def(obj_[p]);
    if (cutoff_y && std::isfinite(*cutoff_y)) so.cutoff = from_min_form(obj_[p], *cutoff_y) / pd.factor;
    const bnb::Summary sum = bnb::solve(pb_, so);
    ++stats_.solves;
    stats_.nodes += sum.nodes;
    stats_.leaf_solves += sum.leaf_solves;
    stats_.node_solves += sum.node_solves;
    if (sum.best) {
      res.outcome = Outcome::kFound;
      if (pb_.closed_form() && one_design_per_value(prm.objective) && sum.status == bnb::SolveStatus::kOptimal &&
          sum.ties_known) {
        res.ties_known = true;
        res.tied_leaves = sum.tied_leaves;
      }
      for (std::size_t i = 0; i < pool_.size(); ++i) {
        if (same_design(pool_[i].point, *sum.best)) {
          res.index = static_cast<int>(i);
          return res;
        }
      }
      Pt pt;
      pt.point = *sum.best;
      pt.record = bnb::describe_design(pb_, pt.point, opt_.active_tolerance);
      pt.status = sum.status;
      pt.gap = sum.gap;
      const auto v = objective_values(pb_, pt.point, obj_);
      for (std::size_t j = 0; j < m_; ++j) pt.y.push_back(to_min_form(obj_[j], v[j]));
      pt.reproduce = reproduce(prm, pt);
      pool_.push_back(std::move(pt));
      res.index = static_cast<int>(pool_.size() - 1);
      return res;
    }
    if (sum.status == bnb::SolveStatus::kCutoff) {
      res.outcome = Outcome::kCutoff;
    } else if (sum.status == bnb::SolveStatus::kInfeasible) {
      res.outcome = Outcome::kInfeasible;
      if (infeasible_.empty()) infeasible_ = sum.infeasible_constraints;
    } else {
      res.outcome = Outcome::kLimit;
      limit_message_ = sum.message;
    }
    return res;
  }

  // The slack test's problem for held objective j (see the header): the epsilons with j tightened
  // just past the point's own value, and the cut on the optimised objective (as good as the point).
  Vec settle_eps(const Pt& pt, const Vec& eps, std::size_t j) const {
    const double scale = scale_[j] > 0 ? scale_[j] : std::max(std::abs(pt.y[j]), 1e-6);
    Vec e = eps;
    e[j] = std::min(eps[j], pt.y[j] - 1e-7 * scale);
    return e;
  }
  static double settle_cut(const Pt& pt) { return pt.y[0] + 1e-12 * std::max(std::abs(pt.y[0]), 1.0); }

  // The slack test: a design as good in the optimised objective and better in a constrained one
  // replaces the point.
  int settle(int idx, const Vec& eps, const SolveResult* found = nullptr) {
    if (found && found->ties_known && !could_settle(idx, eps, found->tied_leaves)) return idx;
    for (int round = 0; round < 4; ++round) {
      bool replaced = false;
      for (std::size_t j = 1; j < m_ && !replaced; ++j) {
        const Pt& pt = pool_[static_cast<std::size_t>(idx)];
        const auto r = solve(0, settle_eps(pt, eps, j), {pt.point.leaf}, settle_cut(pt));
        if (r.outcome == Outcome::kFound && r.index != idx) {
          idx = r.index;
          replaced = true;
        }
      }
      if (!replaced) break;
    }
    return idx;
  }

  // Whether settle()'s solves could find anything: only the point's own leaf and the leaves that
  // tie with it can meet its cut, so their exact leaf solves at its epsilons decide (the full
  // solve runs only when one of them meets the cut).
  bool could_settle(int idx, const Vec& eps, const std::vector<bnb::Leaf>& tied) {
    const Pt& pt = pool_[static_cast<std::size_t>(idx)];
    std::vector<bnb::Leaf> candidates = tied;
    candidates.push_back(pt.point.leaf);
    for (std::size_t j = 1; j < m_; ++j) {
      const Vec e = settle_eps(pt, eps, j);
      for (const auto& leaf : candidates) {
        if (leaf_value(leaf, e).y0 <= settle_cut(pt)) return true;
      }
    }
    return false;
  }

  // Solve the optimised objective at eps and settle; the front point (or -1) and the outcome.
  SolveResult front_solve(const Vec& eps, const std::vector<bnb::Leaf>& incumbents, std::optional<double> cutoff_y) {
    SolveResult r = solve(0, eps, incumbents, cutoff_y);
    if (r.outcome != Outcome::kFound) return r;
    r.index = settle(r.index, eps, &r);
    Pt& pt = pool_[static_cast<std::size_t>(r.index)];
    pt.member = true;
    if (m_ == 2) pt.e_max = std::max(pt.e_max, std::max(eps[1], pt.y[1]));
    return r;
  }

  // The exact leaf solve of the optimised objective at eps (min-form value; inf when infeasible),
  // under base_ with the optimised objective (set by prepare_leaf_solves).
  struct LeafValue {
    double y0 = kInf;
    bnb::DesignPoint point;
  };
  void prepare_leaf_solves() {
    DesignParameters prm;
    (void)params_for(0, Vec(m_, kInf), prm);
    if (auto st = pb_.set_objective_and_limits(prm.objective, prm.limits); !st) throw HeliodroneError(st.error());
  }
  LeafValue leaf_value(const bnb::Leaf& leaf, const Vec& eps) {
    LeafValue out;
    DesignProperties<double> props;
    ++stats_.leaf_curve_solves;
    if (!pb_.leaf_properties(leaf, props)) return out;
    bnb::SolveSetup s = pb_.leaf_setup(leaf);
    s.objective = pareto_objective_def(obj_[0]).design;
    s.limits = base_.limits;  // the last solve's epsilons are still in the problem's
    for (std::size_t j = 1; j < m_; ++j) {
      if (!std::isfinite(eps[j])) continue;
      if (!tighten(s.limits, pareto_objective_def(obj_[j]).constraint, from_min_form(obj_[j], eps[j]))) return out;
    }
    bnb::RelaxedSolution r;
    if (pb_.closed_form()) {
      r = bnb::relaxed_solve(props, s, pb_.constants());
    } else {
      bnb::LeafSolveStats st;
      r = bnb::certified_leaf_solve(pb_.flight_leaf(leaf, props, s.limits), s, leaf_options_, &st);
      if (!st.certified) ++uncertified_curve_solves_;
    }
    if (!r.feasible) return out;
    out.y0 = to_min_form(obj_[0], r.objective * pareto_objective_def(obj_[0]).factor);
    out.point = bnb::DesignPoint{leaf, r.capacity_mAh, r.extra_payload_kg, r.objective};
    return out;
  }
  Vec min_form_values(const bnb::DesignPoint& p) {
    const auto v = objective_values(pb_, p, obj_);
    Vec y;
    for (std::size_t j = 0; j < m_; ++j) y.push_back(to_min_form(obj_[j], v[j]));
    return y;
  }

  bool stop_requested(int points, double share) {
    if (!opt_.progress) return false;
    FrontProgress fp;
    fp.points = points;
    fp.solves = stats_.solves;
    fp.gap_share = share;
    fp.seconds = elapsed();
    return !opt_.progress(fp);
  }

  std::vector<int> members() const {
    std::vector<int> out;
    for (std::size_t i = 0; i < pool_.size(); ++i) {
      if (pool_[i].member) out.push_back(static_cast<int>(i));
    }
    return out;
  }
  // The front: members no other member dominates (within 1e-9 of each range).
  std::vector<int> nondominated_members() const {
    const auto idx = members();
    std::vector<Vec> ys;
    for (int i : idx) ys.push_back(pool_[static_cast<std::size_t>(i)].y);
    Vec t(m_);
    for (std::size_t j = 0; j < m_; ++j) t[j] = tol(j);
    std::vector<int> keep;
    for (auto k : nondominated(ys, t)) keep.push_back(idx[k]);
    return keep;
  }
  // Normalised hypervolume of the members (each objective over its range, reference 1.1).
  double normalised_hv(const std::vector<int>& idx) const {
    std::vector<Vec> pts;
    for (int i : idx) {
      Vec q(m_);
      for (std::size_t j = 0; j < m_; ++j) q[j] = (pool_[static_cast<std::size_t>(i)].y[j] - lo_[j]) / scale_[j];
      pts.push_back(q);
    }
    return hypervolume(pts, Vec(m_, 1.1));
  }

  void extremes(DesignFront& out);
  void sweep_2d(DesignFront& out);
  void switches_2d(DesignFront& out);
  void sweep_3d_regions(DesignFront& out);  // stepped capacities: exact
  void sweep_3d_grid(DesignFront& out);     // continuous capacities
  void finish(DesignFront& out);
  void count_curves(DesignFront& out, const std::vector<Vec>& hv_points, const Vec& ref);

  bnb::Problem& pb_;
  std::vector<ParetoObjective> user_;
  const FrontOptions& opt_;
  DesignParameters formulation_, base_;
  Clock::time_point start_;
  std::vector<int> to_user_;          // internal index -> user index
  std::vector<ParetoObjective> obj_;  // internal order (0: optimised)
  std::size_t m_ = 0;
  Vec good_end_;    // min-form
  Vec scale_, lo_;  // ranges of the extremes (min-form)
  bool continuous_ = true;
  bool finite_ = false;                // a finite front: searched to the end whatever the tolerance
  bool curves_ = true;                 // 2-D stretches are curves (switches bisected on leaf solves)
  long limited_gaps_ = 0;              // 2-D gaps whose solve hit a limit
  bool switches_out_of_time_ = false;  // switches_2d stopped by the time limit
  std::vector<Pt> pool_;
  std::vector<std::string> infeasible_;
  std::string limit_message_;
  FrontStats stats_;
  int a_ = -1;                   // the optimised objective's best (lexicographic)
  std::vector<int> best_of_;     // per internal objective j >= 1: the front point best in j
  Vec best_value_;               // per internal objective: its best value over every design (min-form)
  long unresolved_regions_ = 0;  // 3-D regions whose solve hit a limit
  // Leaf solves under the data, motor and lipo models (bnb/leaf_solve.hpp).
  std::unique_ptr<nlp::NlpSolver> leaf_nlp_;
  bnb::LeafSolveOptions leaf_options_;
  long uncertified_curve_solves_ = 0;
  // 2-D switch points, found by switches_2d: (left point, right point) -> switch.
  std::vector<std::pair<std::pair<int, int>, SwitchPoint>> found_switches_;
};

void Engine::extremes(DesignFront& out) {
  const Vec none(m_, kInf);
  auto r = front_solve(none, {}, std::nullopt);
  if (r.outcome != Outcome::kFound) {
    out.status = r.outcome == Outcome::kInfeasible ? FrontStatus::kInfeasible : FrontStatus::kFailed;
    out.message = r.outcome == Outcome::kInfeasible
                      ? "no design meets the formulation's constraints"
                      : "the branch-and-bound stopped without a design: " + limit_message_;
    out.infeasible_constraints = infeasible_;
    return;
  }
  a_ = r.index;
  best_value_.assign(m_, kInf);
  best_value_[0] = pool_[static_cast<std::size_t>(a_)].y[0];
  best_of_.assign(m_, a_);
  for (std::size_t j = 1; j < m_; ++j) {
    // The best of objective j over every design, then the best optimised objective there.
    const auto single = solve(j, none, {}, std::nullopt);
    if (single.outcome != Outcome::kFound) continue;  // a is feasible, so only a limit lands here
    double v = pool_[static_cast<std::size_t>(single.index)].y[j];
    Vec e = none;
    e[j] = std::max(v + 1e-12 * std::max(std::abs(v), 1.0), good_end_[j]);
    best_value_[j] = v;
    auto rj = front_solve(e, {pool_[static_cast<std::size_t>(single.index)].point.leaf}, std::nullopt);
    if (rj.outcome == Outcome::kFound) best_of_[j] = rj.index;
  }
  lo_.assign(m_, kInf);
  Vec hi(m_, -kInf);
  for (int i : members()) {
    for (std::size_t j = 0; j < m_; ++j) {
      lo_[j] = std::min(lo_[j], pool_[static_cast<std::size_t>(i)].y[j]);
      hi[j] = std::max(hi[j], pool_[static_cast<std::size_t>(i)].y[j]);
    }
  }
  for (std::size_t j = 0; j < m_; ++j) {
    scale_[j] = hi[j] - lo_[j];
    if (!(scale_[j] > 0)) scale_[j] = std::max(std::abs(hi[j]) * 1e-6, 1e-9);
  }
  out.status = FrontStatus::kFront;
}

void Engine::sweep_2d(DesignFront&) {
  std::set<std::pair<int, int>> mid_tried, limited;
  for (;;) {
    auto sorted = members();
    std::sort(sorted.begin(), sorted.end(), [&](int a, int b) {
      const auto &pa = pool_[static_cast<std::size_t>(a)], &pb = pool_[static_cast<std::size_t>(b)];
      return pa.y[1] != pb.y[1] ? pa.y[1] < pb.y[1] : pa.y[0] < pb.y[0];
    });
    // Gaps lie between non-dominated members only: a member within the branch-and-bound's gap of
    // another's optimum can be dominated by it, and a gap next to it would never close.
    std::vector<int> front;
    for (int i : sorted) {
      if (front.empty() ||
          pool_[static_cast<std::size_t>(i)].y[0] < pool_[static_cast<std::size_t>(front.back())].y[0]) {
        front.push_back(i);
      }
    }
    const double hv = std::max(normalised_hv(front), 1e-12);
    double best = 0;
    int gap = -1;
    for (std::size_t i = 0; i + 1 < front.size(); ++i) {
      const Pt& l = pool_[static_cast<std::size_t>(front[i])];
      const Pt& r = pool_[static_cast<std::size_t>(front[i + 1])];
      if (limited.count({front[i], front[i + 1]})) continue;
      const double width = r.y[1] - std::max(l.e_max, l.y[1]);
      const double height = l.y[0] - r.y[0];
      if (width <= tol(1) || height <= tol(0)) continue;  // closed
      const double bound = (width / scale_[1]) * (height / scale_[0]);
      if (bound > best) {
        best = bound;
        gap = static_cast<int>(i);
      }
    }
    stats_.largest_gap_share = best / hv;
    // A finite front is searched until every gap is closed: a tolerance on the hypervolume would
    // drop points that exist (the points limit only thins what is listed, in finish()).
    if (gap < 0 || (!finite_ && best < opt_.hv_tolerance * hv)) {
      stats_.converged = true;
      stats_.complete = finite_ && limited_gaps_ == 0;
      return;
    }
    if (static_cast<int>(front.size()) >= (finite_ ? kFinitePointCap : opt_.max_points)) {
      stats_.stopped_by = "points";
      return;
    }
    if (out_of_time()) {
      stats_.stopped_by = "time";
      return;
    }
    if (stop_requested(static_cast<int>(front.size()), best / hv)) {
      stats_.stopped_by = "progress";
      return;
    }
    const int li = front[static_cast<std::size_t>(gap)], ri = front[static_cast<std::size_t>(gap) + 1];
    const Pt& l = pool_[static_cast<std::size_t>(li)];
    const Pt& r = pool_[static_cast<std::size_t>(ri)];
    const bool closure = mid_tried.count({li, ri}) > 0;
    Vec eps(m_, kInf);
    eps[1] = closure ? r.y[1] - 0.5 * tol(1) : 0.5 * (std::max(l.e_max, l.y[1]) + r.y[1]);
    const double cut = l.y[0] - 1e-12 * std::max(std::abs(l.y[0]), 1.0);
    const bnb::Leaf ll = l.point.leaf, rl = r.point.leaf;
    const std::vector<int> before = members();
    const auto res = front_solve(eps, {ll, rl}, cut);
    Pt& left = pool_[static_cast<std::size_t>(li)];
    switch (res.outcome) {
      case Outcome::kCutoff:
      case Outcome::kInfeasible:  // (the left point is feasible there; only a re-check can land here)
        left.e_max = std::max(left.e_max, eps[1]);
        mid_tried.insert({li, ri});
        break;
      case Outcome::kFound:
        if (res.index == li) {
          mid_tried.insert({li, ri});
        } else if (std::find(before.begin(), before.end(), res.index) != before.end()) {
          // A point already on the front (the cutoff let a tie within the solver's gap through):
          // no progress, so the bisection of this gap is over after its closure test.
          (closure ? limited : mid_tried).insert({li, ri});
        }
        break;
      case Outcome::kLimit:
        limited.insert({li, ri});
        ++limited_gaps_;
        break;
    }
  }
}

void Engine::switches_2d(DesignFront&) {
  prepare_leaf_solves();
  std::set<std::pair<int, int>> done;
  for (int round = 0; round < 200; ++round) {
    if (out_of_time()) {
      switches_out_of_time_ = true;
      break;
    }
    // Neighbours on the front finish() returns: a member another dominates (a solve within the
    // branch-and-bound's or a leaf's certified gap) would key a switch to a point left out there.
    auto front = nondominated_members();
    std::sort(front.begin(), front.end(), [&](int a, int b) {
      const auto &pa = pool_[static_cast<std::size_t>(a)], &pb = pool_[static_cast<std::size_t>(b)];
      return pa.y[1] != pb.y[1] ? pa.y[1] < pb.y[1] : pa.y[0] < pb.y[0];
    });
    bool changed = false;
    for (std::size_t i = 0; i + 1 < front.size() && !changed; ++i) {
      const int li = front[i], ri = front[i + 1];
      if (done.count({li, ri})) continue;
      // What the bisection needs of the two points, copied: the solves below can grow the pool
      // (a whole Pt would copy its design record too).
      struct Side {
        bnb::Leaf leaf;
        Vec y;
        double e_max;
      };
      const auto side = [&](int at) {
        const Pt& p = pool_[static_cast<std::size_t>(at)];
        return Side{p.point.leaf, p.y, p.e_max};
      };
      const Side l = side(li), r = side(ri);
      if (l.leaf == r.leaf) continue;
      SwitchPoint sw;
      sw.objective = obj_[1];
      sw.from = pb_.describe(l.leaf);
      sw.to = pb_.describe(r.leaf);
      double lo = std::max(l.e_max, l.y[1]), hi = r.y[1];
      if (!curves_) {
        // A finite front: the left point is optimal up to lo, the right one from hi on.
        const bool closed = hi - lo <= tol(1);
        sw.resolved = closed;
        sw.value = from_min_form(obj_[1], closed ? hi : 0.5 * (lo + hi));
        sw.tolerance = closed ? 0.0 : 0.5 * (hi - lo);
        sw.jump = true;
        Vec bl = l.y, br = r.y;
        for (std::size_t j = 0; j < m_; ++j) sw.before.push_back(from_min_form(obj_[j], bl[j]));
        for (std::size_t j = 0; j < m_; ++j) sw.after.push_back(from_min_form(obj_[j], br[j]));
        found_switches_.push_back({{li, ri}, sw});
        done.insert({li, ri});
        continue;
      }
      // Continuous: bisect on the two combinations' exact leaf solves. cond(e): the left one is
      // at least as good at e (ties go to the left, as at lo).
      Vec e(m_, kInf);
      auto cond = [&](double x) {
        e[1] = x;
        const auto a = leaf_value(l.leaf, e), b = leaf_value(r.leaf, e);
        return a.y0 <= b.y0 + 1e-12 * std::max(std::abs(b.y0), 1.0);
      };
      const double stop = opt_.switch_tolerance * scale_[1];
      if (hi - lo <= stop) {
        // Already closed by the sweep: the left point was returned (so is optimal) up to lo and
        // the right one is optimal at its own value hi; full solves at lo and hi would add nothing
        // (and at lo == hi both would return the same point).
        sw.value = from_min_form(obj_[1], 0.5 * (lo + hi));
        sw.tolerance = 0.5 * std::max(hi - lo, 0.0);
        e[1] = hi;
        const auto va = leaf_value(l.leaf, e), vb = leaf_value(r.leaf, e);
        sw.jump = !(std::isfinite(va.y0) && std::isfinite(vb.y0)) || std::abs(va.y0 - vb.y0) > 1e-6 * scale_[0];
        for (std::size_t j = 0; j < m_; ++j) sw.before.push_back(from_min_form(obj_[j], l.y[j]));
        for (std::size_t j = 0; j < m_; ++j) sw.after.push_back(from_min_form(obj_[j], r.y[j]));
        found_switches_.push_back({{li, ri}, sw});
        done.insert({li, ri});
        continue;
      }
      if (cond(hi)) {
        lo = hi;  // tied curves: the right one wins only from its own point on
      } else {
        while (hi - lo > stop) {
          const double mid = 0.5 * (lo + hi);
          (cond(mid) ? lo : hi) = mid;
        }
      }
      // Check both sides with full solves: a third combination there is a new point.
      Vec el(m_, kInf), er(m_, kInf);
      el[1] = lo;
      er[1] = std::max(hi, lo);
      const std::size_t members_before = members().size();
      const auto rl = front_solve(el, {l.leaf, r.leaf}, std::nullopt);
      const auto rr = front_solve(er, {l.leaf, r.leaf}, std::nullopt);
      const bool added = members().size() > members_before;
      if (rl.outcome != Outcome::kFound || rr.outcome != Outcome::kFound) {
        done.insert({li, ri});
        continue;
      }
      const Pt& pl = pool_[static_cast<std::size_t>(rl.index)];
      const Pt& pr = pool_[static_cast<std::size_t>(rr.index)];
      const bool third_left = !(pl.point.leaf == l.leaf) && pl.y[0] < leaf_value(l.leaf, el).y0 - tol(0);
      const bool third_right = !(pr.point.leaf == r.leaf) && pr.y[0] < leaf_value(r.leaf, er).y0 - tol(0);
      if (third_left || third_right) {
        if (added) {
          changed = true;  // the new point splits this boundary in two; start again
        } else {
          done.insert({li, ri});
        }
        continue;
      }
      sw.value = from_min_form(obj_[1], 0.5 * (lo + er[1]));
      sw.tolerance = 0.5 * (er[1] - lo);
      e[1] = 0.5 * (lo + er[1]);
      const auto va = leaf_value(l.leaf, e), vb = leaf_value(r.leaf, e);
      sw.jump = !(std::isfinite(va.y0) && std::isfinite(vb.y0)) || std::abs(va.y0 - vb.y0) > 1e-6 * scale_[0];
      for (std::size_t j = 0; j < m_; ++j) sw.before.push_back(from_min_form(obj_[j], pl.y[j]));
      for (std::size_t j = 0; j < m_; ++j) sw.after.push_back(from_min_form(obj_[j], pr.y[j]));
      // Keyed by the two points beside it (they are now neighbours on the front); when both
      // full solves return one point (the two curves within the solver's gap of each other
      // there), by the pair bisected.
      const std::pair<int, int> key = rl.index != rr.index ? std::pair{rl.index, rr.index} : std::pair{li, ri};
      found_switches_.push_back({key, sw});
      done.insert(key);
      done.insert({li, ri});
      changed = true;
    }
    if (!changed) break;
  }
}

void Engine::sweep_3d_regions(DesignFront&) {
  // Search regions in (y1, y2), min-form (Kirlik & Sayin 2014's rectangles, for the epsilon-
  // constraint over our branch-and-bound): a region [l1, u1) x [l2, u2) holds the part of the
  // criterion space no found point dominates. Its solve at its upper corner (strict, by one
  // tolerance; u = inf: unconstrained) either proves it empty (infeasible, or the optimum dominates
  // all of it) or returns a point q, whose dominated box [y(q), inf) is cut out: what remains is at
  // most two regions, where every non-dominated point has y0 >= y0(q). Exact for finite fronts
  // (every region closes); for continuous ones the region with the largest bound (its area times
  // the y0 it could still gain) is solved first until the bound is below the tolerance.
  struct Region {
    double l1, u1, l2, u2;
    double y0_floor;
    int known = -1;  // the optimum at (about) its upper corner, when already solved there
  };
  struct Solved {
    Vec e;
    int point;  // -1: infeasible
  };
  std::vector<Solved> cache;
  auto solve_at = [&](double e1, double e2, const std::vector<bnb::Leaf>& inc) -> int {
    Vec e(m_, kInf);
    e[1] = e1;
    e[2] = e2;
    auto within = [&](const Vec& a, const Vec& b) { return a[1] <= b[1] && a[2] <= b[2]; };
    for (const auto& c : cache) {
      if (c.point >= 0) {
        if (within(pool_[static_cast<std::size_t>(c.point)].y, e) && within(e, c.e)) return c.point;  // the bypass
      } else if (within(e, c.e)) {
        return -1;  // tighter than an infeasible one
      }
    }
    const auto r = front_solve(e, inc, std::nullopt);
    const int p = r.outcome == Outcome::kFound ? r.index : -1;
    if (r.outcome != Outcome::kLimit) cache.push_back({e, p});
    if (r.outcome == Outcome::kLimit) return -2;
    return p;
  };
  auto cap = [&](std::size_t j) {
    double hi = lo_[j] + scale_[j];
    for (int i : members()) hi = std::max(hi, pool_[static_cast<std::size_t>(i)].y[j]);
    return hi + 0.1 * scale_[j];
  };
  auto bound = [&](const Region& r) {
    const double w1 = std::min(r.u1, cap(1)) - r.l1, w2 = std::min(r.u2, cap(2)) - r.l2;
    const double h = cap(0) - r.y0_floor;
    if (!(w1 > 0 && w2 > 0 && h > 0)) return 0.0;
    return (w1 / scale_[1]) * (w2 / scale_[2]) * (h / scale_[0]);
  };
  std::vector<Region> open;
  const double s1 = std::max(lo_[1], good_end_[1]), s2 = std::max(lo_[2], good_end_[2]);
  open.push_back({s1 - tol(1), kInf, s2 - tol(2), kInf, pool_[static_cast<std::size_t>(a_)].y[0]});
  for (;;) {
    const auto front = members();
    const double hv = std::max(normalised_hv(front), 1e-12);
    std::size_t pick = open.size();
    double best = 0;
    for (std::size_t i = 0; i < open.size(); ++i) {
      const double b = bound(open[i]);
      if (pick == open.size() || b > best) {
        best = b;
        pick = i;
      }
    }
    stats_.largest_gap_share = pick == open.size() ? 0 : best / hv;
    // As in 2-D, a finite front closes every region (regions are empty or cut by a point).
    if (pick == open.size() || (!finite_ && best < opt_.hv_tolerance * hv)) {
      stats_.converged = true;
      stats_.complete = finite_ && unresolved_regions_ == 0;
      return;
    }
    if (static_cast<int>(front.size()) >= (finite_ ? kFinitePointCap : opt_.max_points)) {
      stats_.stopped_by = "points";
      return;
    }
    if (out_of_time()) {
      stats_.stopped_by = "time";
      return;
    }
    if (stop_requested(static_cast<int>(front.size()), stats_.largest_gap_share)) {
      stats_.stopped_by = "progress";
      return;
    }
    const Region r = open[pick];
    open.erase(open.begin() + static_cast<long>(pick));
    auto quarters = [&](const Region& piece, int known) {
      const double h1 = std::min(piece.u1, cap(1)), h2 = std::min(piece.u2, cap(2));
      const double m1 = 0.5 * (piece.l1 + h1), m2 = 0.5 * (piece.l2 + h2);
      open.push_back({piece.l1, m1, piece.l2, m2, piece.y0_floor, -1});
      open.push_back({m1, piece.u1, piece.l2, m2, piece.y0_floor, -1});
      open.push_back({piece.l1, m1, m2, piece.u2, piece.y0_floor, -1});
      open.push_back({m1, piece.u1, m2, piece.u2, piece.y0_floor, known});  // same upper corner
    };
    if (r.known >= 0) {
      // Its corner's optimum lies on its edge (a continuous front): split it, so that the next
      // solves are at the quarters' corners rather than one tolerance along the edge.
      quarters(r, r.known);
      continue;
    }
    const double e1 = std::isfinite(r.u1) ? r.u1 - tol(1) : kInf, e2 = std::isfinite(r.u2) ? r.u2 - tol(2) : kInf;
    std::vector<bnb::Leaf> inc;
    for (int i : front) inc.push_back(pool_[static_cast<std::size_t>(i)].point.leaf);
    if (inc.size() > 8) inc.erase(inc.begin(), inc.end() - 8);  // the most recent ones
    const int q = solve_at(e1, e2, inc);
    if (q == -2) {  // a limit: the region is left unresolved, and said so
      ++unresolved_regions_;
      continue;
    }
    if (q < 0) continue;  // empty
    const Vec& y = pool_[static_cast<std::size_t>(q)].y;
    if (y[1] <= r.l1 && y[2] <= r.l2) continue;  // q dominates the whole region
    const double floor = std::max(r.y0_floor, y[0]);
    std::vector<Region> pieces;
    if (y[1] > r.l1) pieces.push_back({r.l1, y[1], r.l2, r.u2, floor, -1});
    if (y[2] > r.l2) pieces.push_back({std::max(r.l1, y[1]), r.u1, r.l2, y[2], floor, -1});
    for (auto& piece : pieces) {
      // A piece whose upper corner is the region's (q sits on the corner, its constraints bind)
      // has q as its corner's optimum, to a tolerance: not solved again but split when its turn comes.
      const bool same1 = !std::isfinite(r.u1) ? !std::isfinite(piece.u1) : std::abs(piece.u1 - r.u1) <= 2 * tol(1);
      const bool same2 = !std::isfinite(r.u2) ? !std::isfinite(piece.u2) : std::abs(piece.u2 - r.u2) <= 2 * tol(2);
      if (same1 && same2) piece.known = q;
      open.push_back(piece);
    }
  }
}

void Engine::sweep_3d_grid(DesignFront&) {
  // Continuous capacities: the front is a surface (or curves in space), so there is no "next"
  // point to step to. Rectangles of (e1, e2) are split in four where the box between their
  // corners' optima is largest (the bypass as cache); a rectangle is closed when the optimum at
  // its loosest corner lies inside its tightest one (optimal over all of it) or both corners'
  // optima are as good.
  struct Corner {
    Vec e;
    int point = -1;  // -1: infeasible
  };
  struct Solved {
    Vec e;
    int point;
  };
  std::vector<Solved> cache;
  auto corner = [&](double e1, double e2, const std::vector<bnb::Leaf>& inc) -> int {
    Vec e(m_, kInf);
    e[1] = e1;
    e[2] = e2;
    auto within = [&](const Vec& a, const Vec& b) {  // a <= b componentwise (epsilons 1, 2)
      return a[1] <= b[1] + tol(1) && a[2] <= b[2] + tol(2);
    };
    for (const auto& s : cache) {
      if (s.point >= 0) {
        const Vec& y = pool_[static_cast<std::size_t>(s.point)].y;
        if (within(y, e) && within(e, s.e)) return s.point;  // the bypass
      } else if (within(e, s.e)) {
        return -1;  // tighter than an infeasible one
      }
    }
    const auto r = front_solve(e, inc, std::nullopt);
    const int p = r.outcome == Outcome::kFound ? r.index : -1;
    if (r.outcome != Outcome::kLimit) cache.push_back({e, p});
    return p;
  };
  const double u1 = lo_[1] + scale_[1], u2 = lo_[2] + scale_[2];
  struct Rect {
    double a1, b1, a2, b2;
    double bound;
  };
  auto y0_of = [&](int p) { return p < 0 ? lo_[0] + 1.1 * scale_[0] : pool_[static_cast<std::size_t>(p)].y[0]; };
  auto e_of = [&](double v, double top) { return v >= top - 1e-12 * std::abs(top) ? kInf : v; };
  auto leaves = [&](std::initializer_list<int> ps) {
    std::vector<bnb::Leaf> out;
    for (int p : ps) {
      if (p >= 0) out.push_back(pool_[static_cast<std::size_t>(p)].point.leaf);
    }
    return out;
  };
  auto make = [&](double a1, double b1, double a2, double b2, std::vector<bnb::Leaf> inc) {
    const int pb = corner(e_of(b1, u1), e_of(b2, u2), inc);
    const int pa = corner(a1, a2, leaves({pb}));
    Rect r{a1, b1, a2, b2, 0};
    if (pb < 0) return r;  // nothing feasible inside
    const Vec& yb = pool_[static_cast<std::size_t>(pb)].y;
    if (yb[1] <= a1 + tol(1) && yb[2] <= a2 + tol(2)) return r;  // pb optimal over the whole rectangle
    const double h = y0_of(pa) - yb[0];
    if (h <= tol(0)) return r;
    r.bound = ((b1 - a1) / scale_[1]) * ((b2 - a2) / scale_[2]) * (h / scale_[0]);
    return r;
  };
  auto cmp = [](const Rect& x, const Rect& y) { return x.bound < y.bound; };
  std::priority_queue<Rect, std::vector<Rect>, decltype(cmp)> open(cmp);
  const double s1 = std::max(lo_[1], good_end_[1]), s2 = std::max(lo_[2], good_end_[2]);
  open.push(make(s1, u1, s2, u2, leaves({a_})));
  for (;;) {
    const auto front = members();
    const double hv = std::max(normalised_hv(front), 1e-12);
    if (open.empty() || open.top().bound < opt_.hv_tolerance * hv) {
      stats_.largest_gap_share = open.empty() ? 0 : open.top().bound / hv;
      stats_.converged = true;
      return;
    }
    stats_.largest_gap_share = open.top().bound / hv;
    if (static_cast<int>(front.size()) >= opt_.max_points) {
      stats_.stopped_by = "points";
      return;
    }
    if (out_of_time()) {
      stats_.stopped_by = "time";
      return;
    }
    if (stop_requested(static_cast<int>(front.size()), stats_.largest_gap_share)) {
      stats_.stopped_by = "progress";
      return;
    }
    const Rect r = open.top();
    open.pop();
    const double m1 = 0.5 * (r.a1 + r.b1), m2 = 0.5 * (r.a2 + r.b2);
    const std::vector<bnb::Leaf> inc;
    for (const Rect& c : {make(r.a1, m1, r.a2, m2, inc), make(m1, r.b1, r.a2, m2, inc), make(r.a1, m1, m2, r.b2, inc),
                          make(m1, r.b1, m2, r.b2, inc)}) {
      if (c.bound > 0) open.push(c);
    }
  }
}

void Engine::finish(DesignFront& out) {
  out.objectives = user_;
  out.optimised = obj_[0];
  out.continuous = continuous_;
  std::vector<int> keep = nondominated_members();
  auto user_values = [&](const Vec& y) {
    std::vector<double> v(m_);
    for (std::size_t j = 0; j < m_; ++j) v[static_cast<std::size_t>(to_user_[j])] = from_min_form(obj_[j], y[j]);
    return v;
  };
  // By the values in the user's order (each computed once, not per comparison).
  std::vector<std::pair<std::vector<double>, int>> sorted;
  for (int i : keep) sorted.emplace_back(user_values(pool_[static_cast<std::size_t>(i)].y), i);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) keep[k] = sorted[k].second;
  std::set<bnb::Leaf> leaves;
  for (int i : keep) leaves.insert(pool_[static_cast<std::size_t>(i)].point.leaf);
  out.combinations = static_cast<int>(leaves.size());

  // Hypervolume and knee over every point found (min-form, user's order).
  std::vector<Vec> hv_points;
  for (const auto& [values, i] : sorted) {
    Vec y(m_);
    for (std::size_t u = 0; u < m_; ++u) y[u] = to_min_form(user_[u], values[u]);
    hv_points.push_back(y);
  }
  Vec ref;
  if (opt_.reference) {
    for (std::size_t u = 0; u < m_; ++u) ref.push_back(to_min_form(user_[u], (*opt_.reference)[u]));
  } else {
    ref = default_reference(hv_points);
  }
  out.hypervolume.value = pagmo_hypervolume(hv_points, ref, &out.hypervolume.by);
  out.hypervolume.ours = hypervolume(hv_points, ref);
  out.hypervolume.points = out.hypervolume.upper = out.hypervolume.value;
  for (std::size_t u = 0; u < m_; ++u) out.hypervolume.reference.push_back(from_min_form(user_[u], ref[u]));
  const int knee_all = knee_index(hv_points);

  // The points listed: all of them, or for a finite front with more than max_points, a spread
  // (the knee, each objective's best, the points beside each change of combination, then
  // farthest-point fill in normalised objective space).
  std::vector<char> listed(sorted.size(), 1);
  out.listing.found = static_cast<int>(sorted.size());
  if (finite_ && static_cast<int>(sorted.size()) > opt_.max_points) {
    listed.assign(sorted.size(), 0);
    std::size_t count = 0;
    auto take = [&](std::size_t k) {
      if (!listed[k] && static_cast<int>(count) < opt_.max_points) {
        listed[k] = 1;
        ++count;
      }
    };
    if (knee_all >= 0) take(static_cast<std::size_t>(knee_all));
    for (std::size_t u = 0; u < m_; ++u) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < hv_points.size(); ++k) {
        if (hv_points[k][u] < hv_points[best][u]) best = k;
      }
      take(best);
    }
    for (std::size_t k = 0; k + 1 < sorted.size(); ++k) {
      const auto& la = pool_[static_cast<std::size_t>(sorted[k].second)].point.leaf;
      const auto& lb = pool_[static_cast<std::size_t>(sorted[k + 1].second)].point.leaf;
      if (!(la == lb)) {
        take(k);
        take(k + 1);
      }
    }
    Vec lo(m_, kInf), hi(m_, -kInf);
    for (const auto& y : hv_points) {
      for (std::size_t u = 0; u < m_; ++u) {
        lo[u] = std::min(lo[u], y[u]);
        hi[u] = std::max(hi[u], y[u]);
      }
    }
    auto dist2 = [&](std::size_t a, std::size_t b) {
      double d = 0;
      for (std::size_t u = 0; u < m_; ++u) {
        const double w = hi[u] > lo[u] ? (hv_points[a][u] - hv_points[b][u]) / (hi[u] - lo[u]) : 0.0;
        d += w * w;
      }
      return d;
    };
    std::vector<double> nearest(sorted.size(), kInf);
    std::vector<std::size_t> chosen;
    for (std::size_t q = 0; q < sorted.size(); ++q) {
      if (listed[q]) chosen.push_back(q);
    }
    for (std::size_t k = 0; k < sorted.size(); ++k) {
      if (listed[k]) continue;
      for (std::size_t q : chosen) nearest[k] = std::min(nearest[k], dist2(k, q));
    }
    while (static_cast<int>(count) < opt_.max_points) {
      std::size_t far = sorted.size();
      for (std::size_t k = 0; k < sorted.size(); ++k) {
        if (!listed[k] && (far == sorted.size() || nearest[k] > nearest[far])) far = k;
      }
      if (far == sorted.size()) break;
      take(far);
      for (std::size_t k = 0; k < sorted.size(); ++k) {
        if (!listed[k]) nearest[k] = std::min(nearest[k], dist2(k, far));
      }
    }
  }
  out.knee = -1;
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    if (!listed[k]) continue;
    const Pt& p = pool_[static_cast<std::size_t>(sorted[k].second)];
    if (static_cast<int>(k) == knee_all) out.knee = static_cast<int>(out.points.size());
    FrontPoint fp;
    fp.values = sorted[k].first;
    fp.design = p.record;
    fp.status = p.status;
    fp.gap = p.gap;
    fp.reproduce = p.reproduce;
    out.points.push_back(std::move(fp));
  }
  out.listing.listed = static_cast<int>(out.points.size());
  out.listing.largest_gap.assign(m_, 0.0);
  for (std::size_t u = 0; u < m_; ++u) {
    std::vector<double> v;
    for (const auto& p : out.points) v.push_back(p.values[u]);
    std::sort(v.begin(), v.end());
    for (std::size_t k = 0; k + 1 < v.size(); ++k)
      out.listing.largest_gap[u] = std::max(out.listing.largest_gap[u], v[k + 1] - v[k]);
  }

  // Segments (2-D): runs of one combination along the epsilon objective.
  if (m_ == 2 && !keep.empty()) {
    prepare_leaf_solves();
    std::vector<int> order = keep;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return pool_[static_cast<std::size_t>(a)].y[1] < pool_[static_cast<std::size_t>(b)].y[1];
    });
    auto switch_between = [&](int a, int b) -> const SwitchPoint* {
      for (const auto& [key, sw] : found_switches_) {
        if (key.first == a && key.second == b) return &sw;
      }
      // A switch keyed to a point the front leaves out (weakly dominated within the tolerance:
      // where the left curve is flat, the right one starts level with its end) belongs to the
      // neighbours whose combinations it names and whose stretch holds it.
      const Pt& pa = pool_[static_cast<std::size_t>(a)];
      const Pt& pz = pool_[static_cast<std::size_t>(b)];
      const std::string from = pb_.describe(pa.point.leaf), to = pb_.describe(pz.point.leaf);
      for (const auto& [key, sw] : found_switches_) {
        const double v = to_min_form(obj_[1], sw.value);
        if (sw.from == from && sw.to == to && v >= pa.y[1] - sw.tolerance - tol(1) &&
            v <= pz.y[1] + sw.tolerance + tol(1)) {
          return &sw;
        }
      }
      return nullptr;
    };
    std::size_t start = 0;
    while (start < order.size()) {
      std::size_t end = start;
      const bnb::Leaf leaf = pool_[static_cast<std::size_t>(order[start])].point.leaf;
      while (end + 1 < order.size() && pool_[static_cast<std::size_t>(order[end + 1])].point.leaf == leaf) ++end;
      Segment s;
      s.leaf = leaf;
      s.combination = pb_.describe(leaf);
      s.points = static_cast<int>(end - start + 1);
      s.continuous = curves_;
      const Pt& p0 = pool_[static_cast<std::size_t>(order[start])];
      const Pt& p1 = pool_[static_cast<std::size_t>(order[end])];
      Vec y_from = p0.y, y_to = p1.y;
      double c_from = p0.point.capacity_mAh, c_to = p1.point.capacity_mAh;
      if (curves_) {
        // The curve runs on to the switch points (exact leaf solves there).
        const SwitchPoint* before = start > 0 ? switch_between(order[start - 1], order[start]) : nullptr;
        const SwitchPoint* after = end + 1 < order.size() ? switch_between(order[end], order[end + 1]) : nullptr;
        const double e_from = before ? to_min_form(obj_[1], before->value) : p0.y[1];
        const double e_to = after ? to_min_form(obj_[1], after->value) : p1.y[1];
        auto at = [&](double eps, Vec& y, double& cap) {
          Vec e(m_, kInf);
          e[1] = eps;
          const auto v = leaf_value(leaf, e);
          if (!std::isfinite(v.y0)) return false;
          y = min_form_values(v.point);
          cap = v.point.capacity_mAh;
          return true;
        };
        if (before) at(e_from, y_from, c_from);
        if (after) at(e_to, y_to, c_to);
        constexpr int kSamples = 24;
        for (int k = 0; k <= kSamples; ++k) {
          Vec y;
          double cap = 0;
          if (at(e_from + (e_to - e_from) * k / kSamples, y, cap)) s.curve.push_back(user_values(y));
        }
      } else {
        for (std::size_t k = start; k <= end; ++k)
          s.curve.push_back(user_values(pool_[static_cast<std::size_t>(order[k])].y));
      }
      s.from = user_values(y_from);
      s.to = user_values(y_to);
      s.capacity_from_mAh = c_from;
      s.capacity_to_mAh = c_to;
      if (s.to.front() < s.from.front()) {
        std::swap(s.from, s.to);
        std::swap(s.capacity_from_mAh, s.capacity_to_mAh);
      }
      out.segments.push_back(std::move(s));
      start = end + 1;
    }
    std::sort(out.segments.begin(), out.segments.end(),
              [](const Segment& a, const Segment& b) { return a.from.front() < b.from.front(); });
    for (std::size_t i = 0; i + 1 < order.size(); ++i) {
      if (const SwitchPoint* sw = switch_between(order[i], order[i + 1])) {
        SwitchPoint s = *sw;
        std::vector<double> b(m_), a(m_);
        for (std::size_t j = 0; j < m_; ++j) {
          b[static_cast<std::size_t>(to_user_[j])] = s.before[j];
          a[static_cast<std::size_t>(to_user_[j])] = s.after[j];
        }
        s.before = b;
        s.after = a;
        if (s.after.front() < s.before.front()) {
          std::swap(s.before, s.after);
          std::swap(s.from, s.to);
        }
        out.switches.push_back(s);
      }
    }
    std::sort(out.switches.begin(), out.switches.end(),
              [](const SwitchPoint& a, const SwitchPoint& b) { return a.before.front() < b.before.front(); });
    if (curves_) count_curves(out, hv_points, ref);
  }

  // Where the front ends: each objective's best over every design meeting the constraints.
  for (std::size_t j = 0; j < m_; ++j) {
    FrontEnd e;
    e.objective = obj_[j];
    e.value = from_min_form(obj_[j], best_value_[j]);
    const auto& d = pareto_objective_def(obj_[j]);
    e.reason = fmt::format("no design meeting the constraints has {} {} {:.6g} {}", d.name,
                           d.maximised ? "above" : "below", e.value, d.unit);
    const auto r = std::find_if(opt_.ranges.begin(), opt_.ranges.end(),
                                [&](const ObjectiveRange& x) { return x.objective == obj_[j]; });
    if (r != opt_.ranges.end()) {
      const std::optional<double> soft = d.maximised ? r->hi : r->lo;
      if (soft && (d.maximised ? *soft > e.value : *soft < e.value)) {
        e.reason +=
            fmt::format(": the requested {} {} {} is out of reach", d.name, d.maximised ? "up to" : "down to", *soft);
      }
    }
    out.ends.push_back(e);
  }
  if (m_ == 3)
    out.notes.push_back(
        "segments and switch points are given for two-objective fronts; a three-objective "
        "front is a set of points");
  if (finite_) {
    out.notes.push_back(fmt::format("capacities in {:g} mAh steps: the front is a finite set of points",
                                    formulation_.capacity_step_mAh));
  } else if (!continuous_) {
    out.notes.push_back(fmt::format(
        "capacities in {:g} mAh steps, payload continuous at each: the front's stretches are curves (at one capacity "
        "the "
        "payload grows with the mass limit until another constraint binds), with jumps where the capacity steps",
        formulation_.capacity_step_mAh));
  }
  if (formulation_.objective == DesignObjective::kMaxScreeningScore) {
    out.notes.push_back(
        "the formulation's max-screening-score objective is replaced by each point's own; its "
        "screening capacities make the reproduce overrides refused by the reader");
  }
  if (!pb_.closed_form()) {
    const auto& fm = pb_.flight_model();
    out.notes.push_back(fmt::format(
        "propulsion {}, battery {}: each leaf's continuous optimum (points, curves, the bisections of switch points) "
        "is certified to a relative gap of {:g}, so two curves closer than that cannot be told apart",
        propulsion_model_name(fm.propulsion), to_string(fm.battery), leaf_options_.relative_tolerance));
    if (uncertified_curve_solves_ > 0) {
      out.notes.push_back(
          fmt::format("{} leaf solves of the curves stopped short of their certificate", uncertified_curve_solves_));
    }
  }
  if (unresolved_regions_ > 0) {
    out.notes.push_back(
        fmt::format("{} search regions were left unresolved: their solves hit a limit", unresolved_regions_));
  }
  out.finite = finite_;
  if (stats_.stopped_by == "points" && !finite_) {
    out.notes.push_back(
        fmt::format("stopped at {} points with a gap of {:.2g} of the hypervolume still open (raise --points)",
                    opt_.max_points, stats_.largest_gap_share));
  }
  if (out.listing.listed < out.listing.found) {
    std::string gaps;
    for (std::size_t u = 0; u < m_; ++u) {
      const auto& d = pareto_objective_def(user_[u]);
      gaps += fmt::format("{}{} {:.6g} {}", u ? ", " : "", d.name, out.listing.largest_gap[u], d.unit);
    }
    out.notes.push_back(
        fmt::format("{} of the {} points of the front are listed (--points {}); the largest gaps between "
                    "listed neighbours: {}",
                    out.listing.listed, out.listing.found, opt_.max_points, gaps));
  }
  // Partial: the search ended before its own end, so points may be missing.
  auto& part = out.partial;
  if (stats_.stopped_by == "time" || stats_.stopped_by == "progress" || (finite_ && stats_.stopped_by == "points") ||
      limited_gaps_ > 0 || unresolved_regions_ > 0 || switches_out_of_time_) {
    part.partial = true;
    part.stopped_by = stats_.stopped_by == "time" || switches_out_of_time_ ? "time limit"
                      : stats_.stopped_by == "progress"                    ? "caller"
                      : stats_.stopped_by == "points"                      ? "point cap"
                                                                           : "solver limit";
    std::vector<std::string> what;
    if (stats_.stopped_by == "time" || stats_.stopped_by == "progress" || stats_.stopped_by == "points") {
      what.push_back(finite_ ? "the gaps between points not yet closed (points may exist there)"
                             : fmt::format("open gaps holding {:.2g} of the hypervolume", stats_.largest_gap_share));
    }
    if (limited_gaps_ > 0) what.push_back(fmt::format("{} gaps whose solves hit a limit", limited_gaps_));
    if (unresolved_regions_ > 0)
      what.push_back(fmt::format("{} search regions whose solves hit a limit", unresolved_regions_));
    if (switches_out_of_time_) what.push_back("switch points not all located");
    for (const auto& w : what) part.missing += (part.missing.empty() ? "" : "; ") + w;
    stats_.complete = false;
  }
  stats_.seconds = elapsed();
  out.stats = stats_;
}

// The hypervolume with the curves (Hypervolume): every sample of a curve is a design optimal at
// its limit, so the points with the samples dominate no more than the front does. Along the front
// the best value of the optimised objective only improves as the other's limit relaxes, so
// between two neighbouring designs the front lies inside the box they span: those boxes bound
// what the samples leave out.
void Engine::count_curves(DesignFront& out, const std::vector<Vec>& hv_points, const Vec& ref) {
  std::vector<Vec> all = hv_points;
  for (const auto& s : out.segments) {
    if (!s.continuous) continue;
    for (const auto& v : s.curve) {
      Vec y(m_);
      for (std::size_t u = 0; u < m_; ++u) y[u] = to_min_form(user_[u], v[u]);
      all.push_back(y);
    }
  }
  out.hypervolume.value = pagmo_hypervolume(all, ref, &out.hypervolume.by);
  out.hypervolume.ours = hypervolume(all, ref);
  // The non-dominated designs inside the reference, along the first objective.
  std::vector<Vec> inside;
  for (const auto& y : all) {
    if (y[0] < ref[0] && y[1] < ref[1]) inside.push_back(y);
  }
  std::sort(inside.begin(), inside.end());
  double boxes = 0, best1 = kInf;
  const Vec* last = nullptr;
  for (const auto& y : inside) {
    if (y[1] >= best1) continue;
    if (last) boxes += (y[0] - (*last)[0]) * ((*last)[1] - y[1]);
    best1 = y[1];
    last = &y;
  }
  out.hypervolume.upper = out.hypervolume.value + boxes;
  out.hypervolume.counts_curves = true;
}

DesignFront Engine::run() {
  DesignFront out;
  out.objectives = user_;
  extremes(out);
  if (out.status != FrontStatus::kFront) {
    stats_.seconds = elapsed();
    out.stats = stats_;
    return out;
  }
  if (m_ == 2) {
    sweep_2d(out);
    switches_2d(out);
  } else if (continuous_) {
    sweep_3d_grid(out);
  } else {
    sweep_3d_regions(out);
  }
  finish(out);
  return out;
}

}  // namespace

Expected<DesignFront> design_front(bnb::Problem& problem, const std::vector<ParetoObjective>& objectives,
                                   const FrontOptions& options) {
  return guarded([&]() -> Expected<DesignFront> {
    if (auto why = options.validate(); !why.empty()) throw_input_error(SourcePos{"(options)", 0, 0, ""}, why);
    if (objectives.size() < 2 || objectives.size() > 3) {
      throw_input_error(SourcePos{"(options)", 0, 0, "objectives"}, "a front needs two or three objectives");
    }
    for (auto o : objectives) {
      if (pareto_objective_def(o).coupled) {
        throw_input_error(
            SourcePos{"(options)", 0, 0, "objectives"},
            fmt::format("{} is an objective of the coupled job (a formulation with [field])", to_string(o)));
      }
    }
    if (options.reference && options.reference->size() != objectives.size()) {
      throw_input_error(SourcePos{"(options)", 0, 0, "reference"}, "the reference point needs one value per objective");
    }
    Engine engine(problem, objectives, options);
    return engine.run();
  });
}

}  // namespace heliodrone::pareto
