#include "bnb/leaf_solve.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

#include "bnb/leaf_nlp.hpp"

namespace heliodrone::bnb {

nlp::NlpOptions LeafSolveOptions::default_leaf_nlp_options() {
  nlp::NlpOptions o;
  o.max_iterations = 100;
  o.max_cpu_seconds = 0.5;
  o.tolerance = 1e-10;
  o.feasibility_tolerance = 1e-9;
  o.use_exact_hessian = false;
  return o;
}

void LeafSolveStats::add(const LeafSolveStats& o) {
  intervals += o.intervals;
  evaluations += o.evaluations;
  nlp_solves += o.nlp_solves;
  nlp_optimal += o.nlp_optimal;
  certified = certified && o.certified;
}

bool meets_all(const FlightPoint<double>& point, const ConstraintLimits& limits) {
  if (!point.ok) return false;
  for (const auto& d : constraint_table()) {
    if (d.id == Constraint::kCellVoltage || !limits.on(d.id) || !applies(d.id, point.props)) continue;
    if (!meets(d.id, constraint_value(d.id, point.props, point.state), limits)) return false;
  }
  return true;
}

namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

struct Interval {
  double a = 0, b = 0;   // capacity [mAh], or step indices when the capacity is stepped
  double bound = kNone;  // score (maximised)
  long order = 0;        // creation order: ties go to the older (determinism)
};

struct IntervalOrder {
  bool operator()(const Interval& x, const Interval& y) const {
    if (x.bound != y.bound) return x.bound < y.bound;
    return x.order > y.order;
  }
};

class LeafSearch {
 public:
  LeafSearch(const FlightLeaf& leaf, const SolveSetup& setup, const LeafSolveOptions& options, LeafSolveStats& stats)
      : leaf_(leaf), setup_(setup), opt_(options), stats_(stats) {
    payload_ = setup.objective == DesignObjective::kMaxPayload;
    step_ = setup.capacity_step_mAh > 0 ? setup.capacity_step_mAh : 0.0;
    x_lo_ = payload_ ? setup.extra_payload_min_kg : 0.0;
    x_hi_ = payload_ ? setup.extra_payload_max_kg : 0.0;
  }

  RelaxedSolution run();

 private:
  double capacity(double u) const { return step_ > 0 ? u * step_ : u; }
  double tolerance() const {
    return std::max(opt_.absolute_tolerance, opt_.relative_tolerance * std::max(std::abs(inc_value_), 1e-12));
  }
  FlightPoint<double> point(double cap, double x) {
    ++stats_.evaluations;
    return flight_point<double>(leaf_, cap, x);
  }
  FlightPoint<double> optimistic(double ca, double cb, double xa, double xb) {
    ++stats_.evaluations;
    return optimistic_point(leaf_, ca, cb, xa, xb);
  }
  // The largest payload x in [x_lo, x_hi] for which the optimistic state over capacities
  // [ca, cb] and payloads [x, x_hi] meets the constraints (non-increasing in x: a heavier drone
  // is worse in every field, and the payload floor is held at x_hi). `feasible_x` meets it,
  // nothing above `bound_x` does.
  struct PayloadRange {
    bool any = false;
    double feasible_x = 0, bound_x = 0;
  };
  PayloadRange largest_payload(double ca, double cb, double known_ok = -1);
  double bound_of(double ua, double ub);
  void candidate(double cap);
  void offer(double score, double value, double cap, double x) {
    if (have_inc_ && !(score > inc_score_)) return;
    have_inc_ = true;
    inc_score_ = score;
    inc_value_ = value;
    inc_cap_ = cap;
    inc_x_ = x;
  }
  void local_phase(double ua, double ub);
  RelaxedSolution screening();
  void lightest_at_full_payload();

  const FlightLeaf& leaf_;
  const SolveSetup& setup_;
  const LeafSolveOptions& opt_;
  LeafSolveStats& stats_;
  bool payload_ = false;
  double step_ = 0, x_lo_ = 0, x_hi_ = 0;
  long intervals_ = 0;
  bool have_inc_ = false;
  double inc_score_ = kNone, inc_value_ = 0, inc_cap_ = 0, inc_x_ = 0;
};

LeafSearch::PayloadRange LeafSearch::largest_payload(double ca, double cb, double known_ok) {
  PayloadRange r;
  auto ok = [&](double x) { return meets_all(optimistic(ca, cb, x, x_hi_), setup_.limits); };
  if (!(known_ok >= x_lo_) && !ok(x_lo_)) return r;
  r.any = true;
  if (ok(x_hi_)) {
    r.feasible_x = r.bound_x = x_hi_;
    return r;
  }
  // Resolution well inside the certified gap at the smallest objective the leaf can have (the
  // gap at x_hi would be wider than tolerance() at the incumbent: never certified).
  const double dev = leaf_.props.device_payload_kg;
  const double tol =
      0.25 * std::max(opt_.absolute_tolerance, opt_.relative_tolerance * std::max(std::abs(dev + x_lo_), 1e-12));
  double lo = std::max(x_lo_, known_ok), hi = x_hi_;
  if (known_ok >= x_lo_) {
    // Galloping up from a payload known to pass: near the incumbent the bound is a few
    // tolerances above it, found in a few steps instead of a bisection of the whole range.
    for (double step = tol; lo + step < hi; step *= 4) {
      if (!ok(lo + step)) {
        hi = lo + step;
        break;
      }
      lo += step;
    }
  }
  for (int it = 0; it < 200 && hi - lo > tol; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  r.feasible_x = lo;
  r.bound_x = hi;
  return r;
}

double LeafSearch::bound_of(double ua, double ub) {
  ++stats_.intervals;
  ++intervals_;
  const double ca = capacity(ua), cb = capacity(ub);
  if (payload_) {
    // An interval matters only if it can beat the incumbent by the tolerance: one optimistic
    // state at that payload decides most of them (the bisection for the bound's value is for
    // those that can, starting from there).
    double known_ok = -1;
    if (have_inc_) {
      const double needed = inc_value_ + tolerance() - leaf_.props.device_payload_kg;
      if (needed > x_hi_) return kNone;
      if (needed > x_lo_) {
        if (!meets_all(optimistic(ca, cb, needed, x_hi_), setup_.limits)) return kNone;
        known_ok = needed;
      }
    }
    const auto r = largest_payload(ca, cb, known_ok);
    return r.any ? to_score(setup_.objective, leaf_.props.device_payload_kg + r.bound_x) : kNone;
  }
  const auto pt = optimistic(ca, cb, 0.0, 0.0);
  if (!meets_all(pt, setup_.limits)) return kNone;
  return to_score(setup_.objective, objective_value(setup_.objective, pt.props, pt.state));
}

void LeafSearch::candidate(double cap) {
  if (payload_) {
    // Only a payload above the incumbent's can improve it (the same test as bound_of's).
    double known_ok = -1;
    if (have_inc_) {
      const double needed = inc_value_ - leaf_.props.device_payload_kg;
      if (needed > x_hi_) return;
      if (needed > x_lo_) {
        if (!meets_all(optimistic(cap, cap, needed, x_hi_), setup_.limits)) return;
        known_ok = needed;
      }
    }
    const auto r = largest_payload(cap, cap, known_ok);
    if (!r.any) return;
    const auto pt = point(cap, r.feasible_x);
    if (!meets_all(pt, setup_.limits)) return;  // only the payload floor can fail here
    const double value = objective_value(setup_.objective, pt.props, pt.state);
    offer(to_score(setup_.objective, value), value, cap, r.feasible_x);
    return;
  }
  const auto pt = point(cap, 0.0);
  if (!meets_all(pt, setup_.limits)) return;
  const double value = objective_value(setup_.objective, pt.props, pt.state);
  offer(to_score(setup_.objective, value), value, cap, 0.0);
}

void LeafSearch::local_phase(double ua, double ub) {
  if (!opt_.local) return;
  FlightLeafNlp problem(leaf_, setup_, capacity(ua), capacity(ub));
  const auto res = opt_.local->solve(problem, problem.default_start(), opt_.nlp_options);
  ++stats_.nlp_solves;
  if (res.outcome == nlp::NlpOutcome::kOptimal) ++stats_.nlp_optimal;
  if (res.x.empty()) return;
  // Whatever the outcome, its capacity is a candidate (re-checked exactly; the payload is found
  // again by bisection, so an NLP point a hair outside a constraint still helps).
  const double cap = std::clamp(res.x[0] * 1000.0, capacity(ua), capacity(ub));
  if (step_ > 0) {
    candidate(capacity(std::clamp(std::floor(cap / step_), ua, ub)));
    candidate(capacity(std::clamp(std::ceil(cap / step_), ua, ub)));
  } else {
    // An NLP point on an active constraint is often a hair outside it (SLSQP's feasibility
    // tolerance, NLopt 2.7's success with small violations): nudged capacities either side keep
    // the incumbent on the boundary instead of leaving it to the interval search's coarser points.
    const bool had = have_inc_;
    const double before = inc_score_;
    candidate(cap);
    for (double rel : {1e-10, 1e-8, 1e-6}) {
      if (have_inc_ && (!had || inc_score_ > before)) break;
      for (double c : {cap * (1 + rel), cap * (1 - rel)}) {
        if (c >= capacity(ua) && c <= capacity(ub)) candidate(c);
      }
    }
  }
}

RelaxedSolution LeafSearch::screening() {
  // No continuous variable: every listed capacity must be feasible; the score is the mean time.
  RelaxedSolution out;
  if (setup_.screening_capacities_mAh.empty()) return out;
  double sum = 0, longest = -1;
  for (double cap : setup_.screening_capacities_mAh) {
    const auto pt = point(cap, 0.0);
    if (!meets_all(pt, setup_.limits)) return out;
    const double t = pt.state.flight_time_s / 60.0;
    sum += t;
    if (t > longest) {
      longest = t;
      out.capacity_mAh = cap;
    }
  }
  out.feasible = true;
  out.objective = sum / static_cast<double>(setup_.screening_capacities_mAh.size());
  return out;
}

// Max-payload with the payload at the top of its range: every capacity that carries it is
// optimal, so take the lightest (as the closed form does; a Pareto front of payload against mass
// would otherwise hold a heavier design than needed). It is the min-mass solve of the leaf with
// that payload on board, over capacities up to the incumbent's.
void LeafSearch::lightest_at_full_payload() {
  FlightLeaf loaded = leaf_;
  loaded.props.mass_fixed_kg += x_hi_;
  loaded.props.device_payload_kg += x_hi_;
  SolveSetup s = setup_;
  s.objective = DesignObjective::kMinMass;
  s.capacity_max_mAh = inc_cap_;
  s.extra_payload_min_kg = s.extra_payload_max_kg = 0;
  LeafSearch inner(loaded, s, opt_, stats_);
  const RelaxedSolution r = inner.run();
  if (r.feasible && r.capacity_mAh < inc_cap_) inc_cap_ = r.capacity_mAh;
}

RelaxedSolution LeafSearch::run() {
  if (setup_.objective == DesignObjective::kMaxScreeningScore) return screening();
  RelaxedSolution out;
  double ua = setup_.capacity_min_mAh, ub = setup_.capacity_max_mAh;
  if (!(ua > 0) || !(ub >= ua) || !std::isfinite(ub)) return out;
  if (payload_ && !(x_hi_ >= x_lo_)) return out;
  if (step_ > 0) {
    ua = std::ceil(ua / step_ - 1e-12);
    ub = std::floor(ub / step_ + 1e-12);
    if (ua > ub) return out;
  }
  std::priority_queue<Interval, std::vector<Interval>, IntervalOrder> open;
  long order = 0;
  const double root_bound = bound_of(ua, ub);
  if (root_bound == kNone) return out;
  local_phase(ua, ub);
  // Min-mass and min-cost: the smallest capacity decides when it is feasible.
  if (!is_maximised(setup_.objective)) candidate(capacity(ua));
  open.push({ua, ub, root_bound, order++});
  const double min_width = 1e-13 * std::max(1.0, std::abs(capacity(ub)));
  double unresolved = kNone;
  while (!open.empty()) {
    const Interval top = open.top();
    if (have_inc_ && top.bound <= inc_score_ + tolerance()) break;  // certified: nothing left beats it
    open.pop();
    if (intervals_ >= opt_.max_intervals) {
      unresolved = std::max(unresolved, top.bound);
      break;
    }
    if (step_ > 0 && top.a == top.b) {
      candidate(capacity(top.a));  // one capacity: exact
      continue;
    }
    if (step_ <= 0 && top.b - top.a <= min_width) {
      candidate(0.5 * (top.a + top.b));
      unresolved = std::max(unresolved, top.bound);
      continue;
    }
    double mid_lo, mid_hi;
    if (step_ > 0) {
      mid_lo = std::floor(0.5 * (top.a + top.b));
      mid_hi = mid_lo + 1;
      candidate(capacity(mid_lo));
    } else {
      mid_lo = mid_hi = 0.5 * (top.a + top.b);
      candidate(mid_lo);
    }
    for (const auto& [a, b] : {std::pair<double, double>{top.a, mid_lo}, {mid_hi, top.b}}) {
      const double bound = std::min(top.bound, bound_of(a, b));
      if (bound == kNone || (have_inc_ && bound <= inc_score_ + tolerance())) continue;
      open.push({a, b, bound, order++});
    }
  }
  if (unresolved != kNone && (!have_inc_ || unresolved > inc_score_ + tolerance())) {
    stats_.certified = false;
    stats_.unresolved_bound = is_maximised(setup_.objective) ? unresolved : -unresolved;
  }
  if (!have_inc_) return out;
  if (payload_ && inc_x_ >= x_hi_ && step_ <= 0) lightest_at_full_payload();
  out.feasible = true;
  out.objective = inc_value_;
  out.capacity_mAh = inc_cap_;
  out.extra_payload_kg = inc_x_;
  return out;
}

}  // namespace

RelaxedSolution certified_leaf_solve(const FlightLeaf& leaf, const SolveSetup& setup, const LeafSolveOptions& options,
                                     LeafSolveStats* stats) {
  LeafSolveStats local;
  LeafSearch search(leaf, setup, options, stats ? *stats : local);
  return search.run();
}

}  // namespace heliodrone::bnb
