#include "sensitivity/ranging.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "core/error.hpp"

namespace heliodrone::sensitivity {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Re-solve options: one design, exact bounds, no caller's warm start, no progress.
bnb::SolverOptions resolve_options(bnb::SolverOptions o) {
  o.solver = bnb::SolverKind::kBranchAndBound;
  o.top = 1;
  o.cutoff.reset();
  o.incumbents.clear();
  o.progress = nullptr;
  o.verify_leaves_with_nlp = false;
  return o;
}

}  // namespace

const char* to_string(RangeEnd::Reason r) {
  switch (r) {
    case RangeEnd::Reason::kSwitch:
      return "switch";
    case RangeEnd::Reason::kInfeasible:
      return "infeasible";
    case RangeEnd::Reason::kParameterLimit:
      return "parameter limit";
    case RangeEnd::Reason::kSearchLimit:
      return "search limit";
  }
  return "?";
}

Ranger::Ranger(const bnb::Problem& problem, const bnb::DesignPoint& optimum, RangingOptions options)
    : work_(problem), base_(problem.parameters()), optimum_(optimum), options_(std::move(options)) {
  options_.solver = resolve_options(options_.solver);
}

Probe Ranger::probe(const std::string& path, double value) {
  Probe out;
  out.objective = out.chosen_objective = kNaN;
  DesignParameters params = base_;
  if (!set_parameter(params, path, value).empty() || !validate(params).empty()) return out;
  if (!work_.set_parameters(params)) return out;
  out.valid = true;
  const bnb::RelaxedSolution own = work_.solve_leaf(optimum_.leaf);
  bnb::SolverOptions o = options_.solver;
  o.incumbents.push_back(optimum_);
  if (last_other_) o.incumbents.push_back(*last_other_);
  if (own.feasible) {
    out.chosen_objective = own.objective;
    // Only a strictly better design unseats the chosen one: better by more than rounding (1e-12
    // relative), so that two designs equal to the last bit (a device count that changes nothing,
    // say) do not end the range.
    const double slack = 1e-12 * std::max(std::abs(own.objective), 1.0);
    o.cutoff = own.objective + (is_maximised(work_.setup().objective) ? slack : -slack);
  }
  const bnb::Summary s = bnb::solve(work_, o);
  ++solves_;
  if (s.status == bnb::SolveStatus::kLimit) {
    throw HeliodroneError(Error{ErrorCode::kSolverFailure,
                                "ranging " + path + ": the branch-and-bound stopped without an answer: " + s.message,
                                {}});
  }
  if (own.feasible && s.status == bnb::SolveStatus::kCutoff) {
    out.same = out.feasible = true;
    out.objective = own.objective;
    out.winner = bnb::DesignPoint{optimum_.leaf, own.capacity_mAh, own.extra_payload_kg, own.objective};
    return out;
  }
  if (s.best) {
    out.feasible = true;
    out.objective = s.objective;
    out.winner = *s.best;
    out.design = s.design;
    last_other_ = *s.best;
  }
  return out;
}

Probe Ranger::chosen_only(const std::string& path, double value) {
  Probe out;
  out.objective = out.chosen_objective = kNaN;
  DesignParameters params = base_;
  if (!set_parameter(params, path, value).empty() || !validate(params).empty()) return out;
  if (!work_.set_parameters(params)) return out;
  out.valid = true;
  ++leaf_solves_;
  const bnb::RelaxedSolution own = work_.solve_leaf(optimum_.leaf);
  if (!own.feasible) return out;
  out.same = out.feasible = true;
  out.objective = out.chosen_objective = own.objective;
  out.winner = bnb::DesignPoint{optimum_.leaf, own.capacity_mAh, own.extra_payload_kg, own.objective};
  return out;
}

bool Ranger::holds_against(const std::string& path, double value, const std::optional<bnb::Leaf>& challenger) {
  DesignParameters params = base_;
  if (!set_parameter(params, path, value).empty() || !validate(params).empty()) return false;
  if (!work_.set_parameters(params)) return false;
  ++leaf_solves_;
  const bnb::RelaxedSolution own = work_.solve_leaf(optimum_.leaf);
  if (!own.feasible) return false;
  if (!challenger) return true;
  ++leaf_solves_;
  const bnb::RelaxedSolution other = work_.solve_leaf(*challenger);
  if (!other.feasible) return true;
  const auto objective = work_.setup().objective;
  // Ties (to rounding, as in probe()) keep the chosen.
  return to_score(objective, own.objective) >=
         to_score(objective, other.objective) - 1e-12 * std::max(std::abs(own.objective), 1.0);
}

double Ranger::own_capacity(const std::string& path, double value) {
  DesignParameters params = base_;
  if (!set_parameter(params, path, value).empty() || !validate(params).empty()) return kNaN;
  if (!work_.set_parameters(params)) return kNaN;
  ++leaf_solves_;
  const bnb::RelaxedSolution own = work_.solve_leaf(optimum_.leaf);
  return own.feasible ? own.capacity_mAh : kNaN;
}

Ranger::Walk Ranger::walk(const std::string& path, double from, int dir, double edge, double first_step, double tol,
                          bool stop_when_chosen_wins) {
  Walk w;
  w.last = from;
  // The exit is looked for at every step of the chosen capacity; a return only on the growing
  // steps (a probe costs a branch-and-bound solve, and the return is a fact to report, not an end).
  const bool stepped = base_.capacity_step_mAh > 0 && !stop_when_chosen_wins;
  auto same_cap = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  // True when the probe at x ends the walk.
  auto stops = [&](double x) {
    Probe pr = probe(path, x);
    const bool wins = pr.valid && pr.same;
    if (wins != stop_when_chosen_wins) {
      w.last = x;
      return false;
    }
    w.hit = true;
    w.at = x;
    w.probe = std::move(pr);
    return true;
  };
  double cap_last = stepped ? own_capacity(path, from) : kNaN;
  double step = first_step;
  while (true) {
    double t = from + dir * step;
    const bool at_edge = dir * (t - edge) >= 0;
    if (at_edge) t = edge;
    if (stepped) {
      // The chosen design's capacity steps between w.last and t: each step is located to tol by
      // bisection on its own leaf solve (its capacity is monotone in the parameter), and the
      // branch-and-bound is asked on both sides of it.
      const double cap_t = own_capacity(path, t);
      if (!same_cap(cap_last, cap_t)) {
        std::vector<std::pair<double, double>> events;
        std::vector<std::tuple<double, double, double, double>> todo{{w.last, cap_last, t, cap_t}};
        while (!todo.empty()) {
          auto [a, ca, b, cb] = todo.back();
          todo.pop_back();
          if (std::abs(b - a) <= tol) {
            events.emplace_back(a, b);
            continue;
          }
          const double mid = 0.5 * (a + b);
          if (mid == a || mid == b) {
            events.emplace_back(a, b);
            continue;
          }
          const double cm = own_capacity(path, mid);
          // Far half first onto the stack, so the near half is taken next.
          if (!same_cap(cm, cb)) todo.emplace_back(mid, cm, b, cb);
          if (!same_cap(ca, cm)) todo.emplace_back(a, ca, mid, cm);
        }
        for (const auto& [a, b] : events) {
          if (stops(a) || stops(b)) return w;
        }
      }
      cap_last = cap_t;
    }
    if (stops(t)) return w;
    if (at_edge) return w;
    step *= options_.growth;
  }
}

ParameterRange Ranger::range(const std::string& path, double p0, double scale, const Range& allowed) {
  ParameterRange out;
  const int solves_before = solves_;
  const double tol = options_.relative_tolerance * scale;
  out.tolerance = tol;
  for (int dir : {-1, +1}) {
    RangeEnd end;
    end.objective = kNaN;
    end.beyond = kNaN;
    end.chosen_objective = kNaN;
    // The window's edge, inside the allowed range (an open end is approached to within tol).
    double edge = p0 + dir * options_.search_factor * scale;
    bool edge_is_allowed_limit = false;
    if (dir < 0 && edge <= allowed.lo) {
      edge = allowed.lo_open ? allowed.lo + tol : allowed.lo;
      edge_is_allowed_limit = true;
    }
    if (dir > 0 && edge >= allowed.hi) {
      edge = allowed.hi_open ? allowed.hi - tol : allowed.hi;
      edge_is_allowed_limit = true;
    }
    double inside = p0;
    std::optional<double> outside;
    Probe outside_probe;
    if (dir * (edge - p0) > 0) {
      Walk w = walk(path, p0, dir, edge, options_.first_step * scale, tol, false);
      inside = w.last;
      if (w.hit) {
        outside = w.at;
        outside_probe = std::move(w.probe);
      }
    }
    if (!outside) {
      end.value = inside;
      end.reason = edge_is_allowed_limit ? RangeEnd::Reason::kParameterLimit : RangeEnd::Reason::kSearchLimit;
      if (dir * (edge - p0) <= 0) end.reason = RangeEnd::Reason::kParameterLimit;  // p0 sits on the limit
    } else {
      double far = *outside;
      // Bisect the last step. While a challenger is known (the design that wins at `far`, or
      // none there), the crossing of the chosen design and the challenger is bisected with two
      // exact leaf solves per step; the branch-and-bound then confirms both sides of it (the
      // chosen design wins just inside; it does not just outside). A third design found winning
      // just inside becomes the challenger on the narrower bracket. Without a challenger (the
      // value cannot be set past here), every step is a branch-and-bound probe.
      for (int round = 0; round < 32 && std::abs(far - inside) > tol; ++round) {
        if (!outside_probe.valid) {
          const double mid = 0.5 * (inside + far);
          if (mid == inside || mid == far) break;
          Probe pr = probe(path, mid);
          if (pr.valid && pr.same) {
            inside = mid;
          } else {
            far = mid;
            outside_probe = std::move(pr);
          }
          continue;
        }
        const std::optional<bnb::Leaf> challenger =
            outside_probe.winner ? std::optional<bnb::Leaf>(outside_probe.winner->leaf) : std::nullopt;
        double a = inside, b = far;
        while (std::abs(b - a) > tol) {
          const double mid = 0.5 * (a + b);
          if (mid == a || mid == b) break;
          (holds_against(path, mid, challenger) ? a : b) = mid;
        }
        if (a != inside) {
          Probe pa = probe(path, a);
          if (!(pa.valid && pa.same)) {  // another design wins before the crossing
            far = a;
            outside_probe = std::move(pa);
            continue;
          }
          inside = a;
        }
        if (b != far) {
          Probe pb = probe(path, b);
          if (pb.valid && pb.same) {  // a tie the leaf solves saw differently: keep bisecting
            inside = b;
            continue;
          }
          far = b;
          outside_probe = std::move(pb);
        }
      }
      end.value = inside;
      if (!outside_probe.valid) {
        end.reason = RangeEnd::Reason::kParameterLimit;
      } else {
        end.beyond = far;
        end.reason = outside_probe.feasible ? RangeEnd::Reason::kSwitch : RangeEnd::Reason::kInfeasible;
        end.objective = outside_probe.objective;
        end.chosen_objective = outside_probe.chosen_objective;
        end.design = outside_probe.design;
        // Past the first exit the chosen design can win again (stepped capacities jump): look
        // on to the window's edge, as the exit was looked for.
        if (dir * (edge - far) > 0) {
          Walk back = walk(path, far, dir, edge, options_.first_step * scale, tol, true);
          if (back.hit) end.returns_at = back.at;
        }
      }
    }
    (dir < 0 ? out.low : out.high) = std::move(end);
  }
  out.solves = solves_ - solves_before;
  return out;
}

}  // namespace heliodrone::sensitivity
