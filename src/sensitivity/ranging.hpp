#pragma once
// Ranging: over which interval of one parameter the optimal catalogue choice stays optimal, and
// which design takes over past each end (what LP solvers call ranging; no NLP sensitivity tool
// gives it for a discrete choice).
//
// A parametric search over the branch-and-bound, not a grid. At a value v of the parameter the
// chosen leaf L0 is re-solved exactly (its own capacity optimum at v, with the formulation's
// capacity step); the branch-and-bound is then asked only for a design strictly better than
// that (SolverOptions::cutoff), warm-started with L0 and the last design that beat it
// (SolverOptions::incumbents). "Nothing better" (status cutoff) means L0 still wins at v. From
// the parameter's value p0 the search steps outward (first_step, growing by `growth`) until L0
// stops winning or the search window or the parameter's allowed range ends, then bisects the last
// step to `tolerance`: on the crossing of L0 with the design that beat it (exact leaf solves of the
// two, microseconds each), confirmed on both sides by the branch-and-bound, which also catches a
// third design taking over first (it then becomes the one bisected against). So each end found is
// bracketed and confirmed: L0 wins at `value`, another design (or none: infeasible) at `beyond`,
// and beyond - value <= tolerance. Ties keep L0 (another design
// must be strictly better).
// Stepped capacities: L0's optimum jumps where its capacity steps, and the choice can change
// there and come back. Every step of L0's capacity inside the window is located (bisection on its
// own leaf solve; its capacity is taken as monotone in the parameter) and probed on both sides,
// so the first exit on each side is found exactly where designs' objectives keep their order
// between L0's steps (for the mass and cost objectives: they move in parallel with a payload,
// mass or flight-time parameter at a fixed capacity; another design's own steps only make it
// worse in the tightening direction, and in the loosening one it keeps its lead up to L0's next
// step, which is probed). Past the first exit the walk goes on to say whether L0 wins again
// (RangeEnd::returns_at). Limitation, as for any search by steps: with continuous capacities a
// winner that takes over and gives way again within one step of the outward search is not seen;
// steps start at 1 % of the parameter's scale.

#include <optional>
#include <string>
#include <vector>

#include "../bnb/problem.hpp"
#include "../bnb/solver.hpp"
#include "../core/range.hpp"

namespace heliodrone::sensitivity {

struct RangeEnd {
  enum class Reason {
    kSwitch,          // another design wins at `beyond`
    kInfeasible,      // no design meets the constraints at `beyond`
    kParameterLimit,  // the parameter's allowed range (or the problem's consistency) ends here
    kSearchLimit,     // L0 still wins at the edge of the search window
  };
  Reason reason = Reason::kSearchLimit;
  double value = 0;                         // the farthest value found where the chosen design still wins
  double beyond = 0;                        // the nearest value found past it where it does not (NaN for the limits)
  std::optional<bnb::DesignRecord> design;  // the winner at `beyond` (kSwitch)
  double objective = 0;                     // its objective (NaN when none)
  // The chosen design's own optimum at `beyond`: NaN when it can no longer meet the constraints
  // there (it is then pushed out, not merely beaten).
  double chosen_objective = 0;
  // A value past `beyond`, inside the search window, where the chosen design wins again (the
  // first the outward steps from `beyond` find, not necessarily the first there is), when there
  // is one: with stepped capacities the choice can leave and come back.
  std::optional<double> returns_at;
};
const char* to_string(RangeEnd::Reason r);

struct ParameterRange {
  RangeEnd low, high;
  double tolerance = 0;  // |beyond - value| at a switch is at most this
  int solves = 0;        // branch-and-bound re-solves spent
};

struct RangingOptions {
  double relative_tolerance = 1e-6;  // of the parameter's scale
  double first_step = 0.01;          // of the scale
  double growth = 2;
  double search_factor = 10;  // the window: p0 +- search_factor x scale (within the allowed range)
  bnb::SolverOptions solver;  // for the re-solves (node NLP "none": exact bounds, as explain.hpp)
};

// The optimum at one value of one parameter (the others at the problem's values).
struct Probe {
  bool valid = false;           // the value could be set (allowed and consistent)
  bool same = false;            // the chosen leaf still wins
  bool feasible = false;        // some design meets the constraints
  double objective = 0;         // the winner's (NaN when none)
  double chosen_objective = 0;  // the chosen leaf's own optimum there (NaN when it is infeasible)
  std::optional<bnb::DesignPoint> winner;
  std::optional<bnb::DesignRecord> design;  // the winner, described (when not the chosen leaf)
};

class Ranger {
 public:
  // `optimum` is the problem's optimal design at its current parameters.
  Ranger(const bnb::Problem& problem, const bnb::DesignPoint& optimum, RangingOptions options = {});

  Probe probe(const std::string& path, double value);
  // The chosen design's own optimum at `value`, as a Probe that takes it as the winner without
  // asking the branch-and-bound (inside a range found by range()).
  Probe chosen_only(const std::string& path, double value);
  // The range of `path` around p0 (its value in the problem). `scale` sets the steps and the
  // tolerance (relative_tolerance x scale); `allowed` is the parameter's range.
  ParameterRange range(const std::string& path, double p0, double scale, const Range& allowed);
  int solves() const { return solves_; }
  int leaf_solves() const { return leaf_solves_; }

 private:
  // The chosen design is at least as good as `challenger` (none: as nothing) at `value`, by the
  // two leaves' exact solves (infeasible counts as worst).
  bool holds_against(const std::string& path, double value, const std::optional<bnb::Leaf>& challenger);

  // The chosen design's optimal capacity at `value` (NaN when it is infeasible or the value
  // cannot be set).
  double own_capacity(const std::string& path, double value);
  // From `from` outward (dir) to `edge`: steps growing from first_step, and with stepped
  // capacities a probe on each side of every step of the chosen design's capacity, until a
  // probe where the chosen design wins (stop_when_chosen_wins) or does not.
  struct Walk {
    bool hit = false;
    double last = 0;  // the last value probed before the hit (or the edge)
    double at = 0;    // the hit
    Probe probe;      // at the hit
  };
  Walk walk(const std::string& path, double from, int dir, double edge, double first_step, double tol,
            bool stop_when_chosen_wins);

  bnb::Problem work_;
  DesignParameters base_;
  bnb::DesignPoint optimum_;
  RangingOptions options_;
  std::optional<bnb::DesignPoint> last_other_;
  int solves_ = 0;
  int leaf_solves_ = 0;
};

}  // namespace heliodrone::sensitivity
