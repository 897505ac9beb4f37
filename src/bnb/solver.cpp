#include "bnb/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include <fmt/format.h>

#include "bnb/box.hpp"
#include "bnb/node_queue.hpp"
#include "bnb/progress.hpp"
#include "bnb/propagation.hpp"
#include "bnb/relaxation_nlp.hpp"
#include "core/options.hpp"

namespace heliodrone::bnb {

const char* to_string(SolverKind k) { return k == SolverKind::kEnumerate ? "enumerate" : "bnb"; }

const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kLimit:
      return "limit";
    case SolveStatus::kCutoff:
      return "cutoff";
  }
  return "?";
}

nlp::NlpOptions default_node_nlp_options() {
  nlp::NlpOptions o;
  o.max_iterations = 200;
  o.max_cpu_seconds = 1.0;
  o.tolerance = 1e-10;
  // Rows are scaled to O(1); Ipopt 3.11 meets its constraint tolerance on its internally scaled
  // problem, which can leave ~1e-6 on ours. The exact bracketing solve guards the bound anyway.
  o.feasibility_tolerance = 1e-5;
  return o;
}

std::string SolverOptions::validate() const {
  for (auto why : {check_option("bnb.nlp", nlp), check_option("bnb.leaf_nlp", leaf_nlp),
                   check_option("bnb.leaf_relative_gap", leaf_relative_gap),
                   check_option("design.max_nodes", static_cast<double>(max_nodes)),
                   check_option("design.time_limit_s", time_limit_s), check_option("bnb.relative_gap", relative_gap),
                   check_option("bnb.absolute_gap", absolute_gap),
                   check_option("bnb.enumerate_below", static_cast<double>(enumerate_below)),
                   check_option("bnb.propagation_rounds", propagation_rounds),
                   check_option("bnb.progress_interval_s", progress_interval_s), check_option("design.top", top),
                   check_option("design.active_tolerance", active_tolerance)}) {
    if (!why.empty()) return why;
  }
  if (cutoff && !std::isfinite(*cutoff)) return fmt::format("cutoff = {}: must be finite", *cutoff);
  return "";
}

namespace {

class Search {
 public:
  Search(const Problem& problem, const SolverOptions& options, Summary& summary)
      : pb_(problem),
        opt_(options),
        sum_(summary),
        start_(Clock::now()),
        progress_(options.progress, options.progress_interval_s, start_) {
    if (options.cutoff) cutoff_score_ = to_score(problem.setup().objective, *options.cutoff);
    leaf_options_.relative_tolerance = options.leaf_relative_gap;
    if (!problem.closed_form() && options.leaf_nlp != "none") {
      leaf_nlp_ = nlp::make_solver(options.leaf_nlp);
      leaf_options_.local = leaf_nlp_.get();
    }
  }

  void run_enumeration();
  void run_branch_and_bound();
  void finish();
  // The best designs found, best first (at most options.top).
  std::vector<DesignPoint> designs() const {
    std::vector<DesignPoint> out;
    for (const auto& e : best_) out.push_back(e.point);
    return out;
  }

 private:
  struct Entry {
    double score;
    DesignPoint point;
  };
  // Best first; ties by catalogue order (the leaf's indices), so bnb and enumeration list the same.
  static bool before(const Entry& a, const Entry& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.point.leaf < b.point.leaf;
  }
  double objective_of(double score) const { return is_maximised(pb_.setup().objective) ? score : -score; }
  double tolerance() const {
    return std::max(opt_.absolute_gap, opt_.relative_gap * std::max(std::abs(inc_score_), 1e-12));
  }
  bool full() const { return static_cast<int>(best_.size()) >= opt_.top; }
  // The score a leaf must beat: the N-th best once N are known, else the external cutoff.
  double threshold() const {
    if (full()) return best_.back().score;
    return cutoff_score_;
  }
  double cutoff() const {
    if (full() && opt_.top == 1) return inc_score_ + tolerance();
    return threshold();
  }
  // Safe: every leaf below has score <= bound. With one design sought, a bound within the gap
  // tolerance of the incumbent cannot improve it enough; with N, nothing that could tie the
  // N-th is pruned (exactly enumeration's N best); below the external cutoff nothing is wanted.
  bool prunable(double bound) {
    bool prune = false;
    if (full()) {
      prune = opt_.top == 1 ? bound <= inc_score_ + tolerance() : bound < best_.back().score;
    }
    if (!prune && cutoff_score_ != kNoScore && bound <= cutoff_score_) prune = true;
    if (!prune) return false;
    pruned_bound_max_ = std::max(pruned_bound_max_, bound);
    return true;
  }
  void consider_leaf(const Leaf& leaf);
  void consider_incumbents();
  void enumerate(const Sets& sets);
  double probe_score(const BoxSummaries& s) const;
  bool limits_hit();
  void process(Node node);
  std::optional<double> relaxation_nlp(const Box& box, const Node& node, const RelaxedSolution& exact_cont,
                                       std::vector<double>& x_out);
  // base: the summaries of node.sets after propagation.
  void branch(Node& node, const BoxSummaries& base, double bound, const std::vector<double>& x,
              const std::array<std::vector<double>, kNumDomains>& probes);
  void report_progress(bool force);
  void verify_leaf_with_nlp(const DesignProperties<double>& props, const SolveSetup& setup, double exact_objective);

  const Problem& pb_;
  std::optional<SolveSetup> leaf_setup_;  // the problem's setup, with the current leaf's capacities
  const SolverOptions& opt_;
  Summary& sum_;
  Clock::time_point start_;
  ProgressReporter progress_;
  std::unique_ptr<nlp::NlpSolver> nlp_;
  std::unique_ptr<nlp::NlpSolver> leaf_nlp_;  // the certified leaf solve's local phase
  LeafSolveOptions leaf_options_;
  bool have_inc_ = false;
  double inc_score_ = kNoScore;  // best_.front()'s
  std::vector<Entry> best_;
  double cutoff_score_ = kNoScore;
  double pruned_bound_max_ = kNoScore;
  // Leaves solved and boxes pruned within near_band() of the incumbent of their time (the
  // incumbent only improves, so finish() filters them by the final one): what could tie with the
  // optimum (Summary::tied_leaves).
  double near_band() const { return 1e-9 * std::max(std::abs(inc_score_), 1.0); }
  // Scores below this are pruned without a second look, and are not near() the incumbent: a
  // node solve may stop at a bound below it (relaxed_solve's prune_below_score).
  double prune_threshold() const {
    if (opt_.top != 1) return kNoScore;
    return std::max(have_inc_ ? inc_score_ - near_band() : kNoScore, cutoff_score_);
  }
  bool near(double score) const { return have_inc_ && score >= inc_score_ - near_band(); }
  std::vector<std::pair<double, Leaf>> near_leaves_;  // solved, or a single-leaf box's bound
  double crowded_bound_ = kNoScore;                   // the best bound of a larger box pruned near the incumbent
  // A leaf solved at `score`: kept when it could come near the final incumbent (which is above
  // the current one, or above the cutoff while there is none). Past kMaxNear kept, the ties are
  // given up as unknown (a search with a cutoff and no incumbent can solve millions of leaves).
  static constexpr std::size_t kMaxNear = 4096;
  void note_leaf(double score, const Leaf& leaf) {
    const double ref = have_inc_ ? inc_score_ : cutoff_score_;
    if (ref != kNoScore && score < ref - 1e-9 * std::max(std::abs(ref), 1.0)) return;
    if (near_leaves_.size() >= kMaxNear) {
      crowded_bound_ = kUnlimited;
      return;
    }
    near_leaves_.emplace_back(score, leaf);
  }
  // A box pruned at `bound`: node.sets with domain d (if >= 0) narrowed to `items`.
  void note_pruned(double bound, const Sets& sets, int d = -1, const std::vector<int>* items = nullptr) {
    if (!near(bound) || bound <= crowded_bound_) return;
    Leaf leaf{};
    double leaves = 1;
    for (int k = 0; k < kNumDomains; ++k) {
      const auto& set = k == d ? *items : sets[static_cast<std::size_t>(k)];
      leaves *= static_cast<double>(set.size());
      leaf.index[static_cast<std::size_t>(k)] = set.empty() ? -1 : set.front();
    }
    if (leaves == 1) {
      note_leaf(bound, leaf);
    } else if (leaves <= static_cast<double>(opt_.tie_enumerate_below)) {
      Sets box = sets;
      if (d >= 0) box[static_cast<std::size_t>(d)] = *items;
      enumerate(box);  // its leaves' exact values join near_leaves_
    } else {
      crowded_bound_ = bound;
    }
  }
  bool stopped_ = false;
  std::string stop_reason_;
  OpenNodes open_;                                              // the dive and the queue
  std::array<std::vector<double>, kNumDomains> probe_scratch_;  // process()'s item scores
  std::vector<std::vector<double>> key_scratch_;                // branch()'s buffers
  std::vector<std::size_t> order_scratch_;
  std::vector<char> in_low_scratch_;
  long next_id_ = 0;
};

void Search::consider_leaf(const Leaf& leaf) {
  DesignProperties<double> props;
  if (!pb_.leaf_properties(leaf, props)) return;  // incompatible cell counts: no solve needed
  if (!leaf_setup_) leaf_setup_ = pb_.setup();
  pb_.set_leaf_capacities(leaf, *leaf_setup_);
  const SolveSetup& setup = *leaf_setup_;
  RelaxedSolution r;
  if (pb_.closed_form()) {
    r = relaxed_solve(props, setup, pb_.constants());
  } else {
    LeafSolveStats st;
    r = certified_leaf_solve(pb_.flight_leaf(leaf, props, setup.limits), setup, leaf_options_, &st);
    sum_.leaf_nlps += st.nlp_solves;
    sum_.leaf_nlps_optimal += st.nlp_optimal;
    sum_.leaf_intervals += st.intervals;
    if (!st.certified) ++sum_.uncertified_leaves;
  }
  ++sum_.leaf_solves;
  if (!r.feasible) return;
  const double score = to_score(setup.objective, r.objective);
  note_leaf(score, leaf);
  if (cutoff_score_ != kNoScore && !(score > cutoff_score_)) return;
  Entry e{score, DesignPoint{leaf, r.capacity_mAh, r.extra_payload_kg, r.objective}};
  if (full() && !before(e, best_.back())) return;
  for (const auto& x : best_) {
    if (x.point.leaf == leaf) return;  // already listed (an incumbent met again)
  }
  best_.insert(std::upper_bound(best_.begin(), best_.end(), e, before), e);
  if (static_cast<int>(best_.size()) > opt_.top) best_.pop_back();
  const bool improved = !have_inc_ || best_.front().score > inc_score_;
  have_inc_ = true;
  inc_score_ = best_.front().score;
  if (improved && opt_.verify_leaves_with_nlp && nlp_ && pb_.closed_form())
    verify_leaf_with_nlp(props, setup, r.objective);
}

void Search::consider_incumbents() {
  for (const auto& d : opt_.incumbents) {
    bool valid = true;
    for (int k = 0; k < kNumDomains; ++k) {
      const int i = d.leaf.index[static_cast<std::size_t>(k)];
      if (i < 0 || i >= pb_.domain_size(static_cast<Domain>(k))) valid = false;
    }
    if (valid) consider_leaf(d.leaf);
  }
}

void Search::verify_leaf_with_nlp(const DesignProperties<double>& props, const SolveSetup& setup_in,
                                  double exact_objective) {
  if (setup_in.objective == DesignObjective::kMaxScreeningScore) return;
  SolveSetup setup = setup_in;
  setup.capacity_step_mAh = 0;
  const RelaxedSolution exact = relaxed_solve(props, setup, pb_.constants());
  (void)exact_objective;
  RelaxationNlp problem(props, setup, pb_.constants());
  const auto t0 = Clock::now();
  auto res = nlp_->solve(problem, problem.default_start(), opt_.nlp_options);
  sum_.seconds_nlp += seconds_since(t0);
  switch (res.outcome) {
    case nlp::NlpOutcome::kOptimal:
      ++sum_.relaxation_nlps.optimal;
      break;
    case nlp::NlpOutcome::kInfeasible:
      ++sum_.relaxation_nlps.infeasible;
      break;
    case nlp::NlpOutcome::kLimit:
      ++sum_.relaxation_nlps.limit;
      break;
    case nlp::NlpOutcome::kFailed:
      ++sum_.relaxation_nlps.failed;
      break;
  }
  if (res.outcome != nlp::NlpOutcome::kOptimal ||
      std::abs(problem.objective_in_units(res.x) - exact.objective) > 1e-6 * std::max(1.0, std::abs(exact.objective))) {
    ++sum_.nlp_disagreements;
  }
}

void Search::enumerate(const Sets& sets) {
  const auto t0 = Clock::now();
  Leaf leaf;
  for (int a : sets[kPairs]) {
    leaf[kPairs] = a;
    for (int b : sets[kEscs]) {
      leaf[kEscs] = b;
      for (int c : sets[kFamilies]) {
        leaf[kFamilies] = c;
        for (int d : sets[kRotors]) {
          leaf[kRotors] = d;
          for (int e : sets[kDevices]) {
            leaf[kDevices] = e;
            consider_leaf(leaf);
          }
        }
      }
    }
  }
  sum_.seconds_leaves += seconds_since(t0);
}

void Search::run_enumeration() {
  Sets all;
  for (int d = 0; d < kNumDomains; ++d) {
    all[static_cast<std::size_t>(d)].resize(static_cast<std::size_t>(pb_.domain_size(static_cast<Domain>(d))));
    std::iota(all[static_cast<std::size_t>(d)].begin(), all[static_cast<std::size_t>(d)].end(), 0);
  }
  if (opt_.verify_leaves_with_nlp) nlp_ = opt_.nlp_factory ? opt_.nlp_factory() : nlp::make_solver(opt_.nlp);
  consider_incumbents();
  enumerate(all);
  sum_.nodes = static_cast<long>(leaves_in(all));
}

double Search::probe_score(const BoxSummaries& s) const {
  const Box box = combine(pb_, s);
  if (!box.compatible) return kNoScore;
  const RelaxedSolution r = relaxed_solve(box, pb_.node_constants(), prune_threshold());
  ++sum_.node_solves;
  return r.feasible ? to_score(box.objective(), r.objective) : kNoScore;
}

bool Search::limits_hit() {
  if (stopped_) return true;
  if (sum_.nodes >= opt_.max_nodes) {
    stopped_ = true;
    stop_reason_ = fmt::format("node limit ({}) reached", opt_.max_nodes);
  } else if (seconds_since(start_) > opt_.time_limit_s) {
    stopped_ = true;
    stop_reason_ = fmt::format("time limit ({} s) reached", opt_.time_limit_s);
  }
  return stopped_;
}

void Search::report_progress(bool force) {
  if (!progress_.due(force)) return;
  const double bound = std::max(have_inc_ ? inc_score_ : kNoScore, open_.best_bound());
  const double incumbent = have_inc_ ? objective_of(inc_score_) : std::numeric_limits<double>::quiet_NaN();
  if (!progress_.report(sum_.nodes, open_.size(), incumbent, objective_of(bound))) {
    stopped_ = true;
    stop_reason_ = "stopped by the progress callback";
  }
}

std::optional<double> Search::relaxation_nlp(const Box& box, const Node& node, const RelaxedSolution& exact_cont,
                                             std::vector<double>& x_out) {
  SolveSetup setup = box.setup();
  setup.capacity_step_mAh = 0;  // the NLP relaxes the capacity step too
  RelaxationNlp problem(box.props, setup, pb_.node_constants());
  std::vector<std::vector<double>> starts;
  // First from the exact bracketing solution of the same problem (Ipopt then converges in a few
  // iterations); the retry starts cold from the parent's point or the middle of the range, so a
  // start the backend dislikes cannot fail the node by itself.
  const bool near_start = exact_cont.feasible;
  if (near_start) starts.push_back(problem.start_at(exact_cont));
  if (static_cast<int>(node.warm_x.size()) == problem.num_variables()) starts.push_back(node.warm_x);
  starts.push_back(problem.default_start());
  std::vector<double> low{problem.capacity_lower_ah()};
  if (problem.num_variables() == 2) low.push_back(setup.extra_payload_min_kg);
  starts.push_back(low);
  int attempts = 0;
  for (const auto& x0 : starts) {
    if (attempts == 2) break;
    if (attempts == 1) ++sum_.nlp_retries;
    ++attempts;
    nlp::NlpOptions options = opt_.nlp_options;
    options.start_near_optimum = near_start && attempts == 1;
    const auto t0 = Clock::now();
    auto res = nlp_->solve(problem, x0, options);
    sum_.seconds_nlp += seconds_since(t0);
    switch (res.outcome) {
      case nlp::NlpOutcome::kOptimal:
        ++sum_.relaxation_nlps.optimal;
        break;
      case nlp::NlpOutcome::kInfeasible:
        ++sum_.relaxation_nlps.infeasible;
        break;
      case nlp::NlpOutcome::kLimit:
        ++sum_.relaxation_nlps.limit;
        break;
      case nlp::NlpOutcome::kFailed:
        ++sum_.relaxation_nlps.failed;
        break;
    }
    if (res.outcome == nlp::NlpOutcome::kOptimal && !res.x.empty()) {
      x_out = res.x;
      return to_score(setup.objective, problem.objective_in_units(res.x));
    }
  }
  return std::nullopt;
}

void Search::process(Node node) {
  ++sum_.nodes;
  auto& probes = probe_scratch_;  // process() does not nest: one set of buffers serves every node
  // Propagation: probe each item with the rest of the node at its optimistic corner; drop items
  // that cannot be feasible or cannot beat the incumbent.
  const auto t0 = Clock::now();
  Propagation how;
  how.probe = [&](const BoxSummaries& s) { return probe_score(s); };
  how.drop = [&](double score, const Sets& sets, int d, int item) {
    if (score != kNoScore && !prunable(score)) return false;
    if (score != kNoScore && near(score)) {
      const std::vector<int> one{item};
      note_pruned(score, sets, d, &one);
    }
    return true;
  };
  how.rounds = opt_.propagation_rounds;
  BoxSummaries base;
  if (!propagate(pb_, how, node.sets, probes, base, sum_.items_removed)) {
    ++sum_.infeasible_nodes;
    sum_.seconds_propagation += seconds_since(t0);
    return;
  }
  const Box box = combine(pb_, base);
  sum_.seconds_propagation += seconds_since(t0);
  if (!box.compatible) {
    ++sum_.infeasible_nodes;
    return;
  }
  const RelaxedSolution exact = relaxed_solve(box, pb_.node_constants(), prune_threshold());
  ++sum_.node_solves;
  if (!exact.feasible) {
    ++sum_.infeasible_nodes;
    return;
  }
  double bound = std::min(node.bound, to_score(box.objective(), exact.objective));
  if (prunable(bound)) {
    note_pruned(bound, node.sets);
    ++sum_.pruned_nodes;
    return;
  }
  if (leaves_in(node.sets) <= static_cast<double>(opt_.enumerate_below)) {
    enumerate(node.sets);
    return;
  }

  // Rounding first (cheap): the best-probing item of every domain, as a leaf.
  {
    Leaf leaf;
    for (int d = 0; d < kNumDomains; ++d) {
      const auto& set = node.sets[static_cast<std::size_t>(d)];
      const auto& scores = probes[static_cast<std::size_t>(d)];
      std::size_t best = 0;
      for (std::size_t k = 1; k < set.size() && k < scores.size(); ++k) {
        if (scores[k] > scores[best]) best = k;
      }
      leaf.index[static_cast<std::size_t>(d)] = set[best];
    }
    const auto t1 = Clock::now();
    consider_leaf(leaf);
    sum_.seconds_leaves += seconds_since(t1);
  }
  if (prunable(bound)) {
    note_pruned(bound, node.sets);
    ++sum_.pruned_nodes;  // the rounded leaf meets the node's bound: no NLP needed
    return;
  }
  // The node NLP (none for the screening objective: it has no continuous variable).
  std::vector<double> x;
  if (nlp_ && box.objective() != DesignObjective::kMaxScreeningScore) {
    SolveSetup cont = box.setup();
    cont.capacity_step_mAh = 0;
    const RelaxedSolution exact_cont = cont.capacity_step_mAh == box.capacity_step_mAh()
                                           ? exact
                                           : relaxed_solve(box.props, cont, pb_.node_constants());
    auto nlp_score = relaxation_nlp(box, node, exact_cont, x);
    if (!nlp_score) {
      ++sum_.failed_nodes;
      bound = node.bound;  // kept with its parent's bound, reported in the summary
    } else {
      const double exact_score = to_score(cont.objective, exact_cont.objective);
      if (std::abs(*nlp_score - exact_score) > 1e-6 * std::max(1.0, std::abs(exact_score))) ++sum_.nlp_disagreements;
      // Both are bounds of this node; with a capacity step the exact stepped value is tighter.
      if (box.capacity_step_mAh() <= 0) bound = std::min(node.bound, std::max(bound, *nlp_score));
    }
    if (limits_hit()) {
      node.bound = bound;
      open_.push(std::move(node));
      return;
    }
  }
  if (prunable(bound)) {
    note_pruned(bound, node.sets);
    ++sum_.pruned_nodes;
    return;
  }
  branch(node, base, bound, x, probes);
}

void Search::branch(Node& node, const BoxSummaries& base, double bound, const std::vector<double>& x,
                    const std::array<std::vector<double>, kNumDomains>& probes) {
  struct Choice {
    int domain = -1;
    std::vector<int> low, high;
    double low_bound = kNoScore, high_bound = kNoScore;
    double metric = std::numeric_limits<double>::infinity();
  } best;
  std::vector<char> best_in_low;  // the best split so far, by position in its domain's set
  // A scratch copy of the base (the summaries are about a kilobyte): a child replaces one domain's
  // summary and puts the base's back after its probe. The child is the items of the set at the
  // positions where in_low equals `low` (no item lists are built for the splits not taken).
  BoxSummaries s = base;
  auto child_score = [&](int d, const std::vector<int>& set, const std::vector<char>& in_low, bool low) {
    auto each = [&](auto&& add) {
      for (std::size_t k = 0; k < set.size(); ++k) {
        if ((in_low[k] != 0) == low) add(static_cast<std::size_t>(set[k]));
      }
    };
    double score = kNoScore;
    for_domain(d, [&](auto D) {
      auto& sum = s.get<D>();
      const auto& items = domain_items<D>(pb_);
      sum = {};
      each([&](std::size_t i) { sum.add(items[i]); });
      score = probe_score(s);
      sum = base.get<D>();
    });
    return score;
  };
  for (int d = 0; d < kNumDomains; ++d) {
    const auto& set = node.sets[static_cast<std::size_t>(d)];
    if (set.size() <= 1) continue;
    // Candidate properties of this domain (value per position in the set), in buffers kept from
    // node to node (allocation was a tenth of a front's time).
    auto& keys = key_scratch_;
    std::size_t nkeys = 0;
    auto next_key = [&]() -> std::vector<double>& {
      if (keys.size() <= nkeys) keys.emplace_back();
      auto& k = keys[nkeys++];
      k.clear();
      return k;
    };
    next_key() = probes[static_cast<std::size_t>(d)];  // the item's own bound
    auto add_key = [&](auto f) {
      auto& k = next_key();
      for (int i : set) k.push_back(f(i));
    };
    const auto cells_of = [&](unsigned mask) { return static_cast<double>(mask); };
    switch (d) {
      case kPairs: {
        const auto& it = pb_.pairs();
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].mass_kg; });
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].disk_area_m2; });
        add_key([&](int i) {
          return *std::max_element(it[static_cast<std::size_t>(i)].max_thrust_n.begin(),
                                   it[static_cast<std::size_t>(i)].max_thrust_n.end());
        });
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].motor_max_current_a; });
        add_key([&](int i) { return cells_of(it[static_cast<std::size_t>(i)].cells_mask); });
        break;
      }
      case kEscs: {
        const auto& it = pb_.escs();
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].mass_kg; });
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].max_current_a; });
        add_key([&](int i) { return cells_of(it[static_cast<std::size_t>(i)].cells_mask); });
        break;
      }
      case kFamilies: {
        const auto& it = pb_.families();
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].voltage_v; });
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].family.slope_g_per_mAh; });
        add_key([&](int i) { return it[static_cast<std::size_t>(i)].family.max_discharge_c; });
        break;
      }
      default:
        add_key([&](int i) { return static_cast<double>(i); });
        break;  // sorted counts: bisect
    }
    auto& order = order_scratch_;
    auto& in_low = in_low_scratch_;
    order.resize(set.size());
    in_low.resize(set.size());
    for (std::size_t q = 0; q < nkeys; ++q) {
      const auto& key = keys[q];
      const auto [kmin, kmax] = std::minmax_element(key.begin(), key.end());
      if (*kmin == *kmax) continue;
      // The lower half by the key, ties by position (what a stable sort would put there), found
      // by a selection instead of a sort; both halves keep the set's ascending order.
      std::iota(order.begin(), order.end(), 0);
      const std::size_t half = set.size() / 2;
      std::nth_element(order.begin(), order.begin() + static_cast<long>(half), order.end(),
                       [&](std::size_t a, std::size_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
      std::fill(in_low.begin(), in_low.end(), 0);
      for (std::size_t k = 0; k < half; ++k) in_low[order[k]] = 1;
      const double lb = child_score(d, set, in_low, true), hb = child_score(d, set, in_low, false);
      // Prefer the split whose better child has the lowest bound (it tightens the search most).
      const double metric = std::max(lb, hb);
      if (metric < best.metric) {
        best = Choice{d, {}, {}, lb, hb, metric};
        best_in_low = in_low;
      }
    }
  }
  if (best.domain >= 0) {
    const auto& set = node.sets[static_cast<std::size_t>(best.domain)];
    for (std::size_t k = 0; k < set.size(); ++k) (best_in_low[k] ? best.low : best.high).push_back(set[k]);
  }
  if (best.domain < 0) {
    // Every domain's items look alike to the keys: split the largest domain by index.
    int d = 0;
    for (int k = 1; k < kNumDomains; ++k) {
      if (node.sets[static_cast<std::size_t>(k)].size() > node.sets[static_cast<std::size_t>(d)].size()) d = k;
    }
    const auto& set = node.sets[static_cast<std::size_t>(d)];
    const std::size_t half = set.size() / 2;
    best.domain = d;
    best.low.assign(set.begin(), set.begin() + static_cast<long>(half));
    best.high.assign(set.begin() + static_cast<long>(half), set.end());
    std::vector<char> in_low(set.size(), 0);
    std::fill(in_low.begin(), in_low.begin() + static_cast<long>(half), 1);
    best.low_bound = child_score(d, set, in_low, true);
    best.high_bound = child_score(d, set, in_low, false);
  }
  std::vector<Node> children;
  for (int side = 0; side < 2; ++side) {
    const double child_bound = std::min(bound, side == 0 ? best.low_bound : best.high_bound);
    if (child_bound == kNoScore) {
      ++sum_.infeasible_nodes;
      continue;
    }
    if (prunable(child_bound)) {
      note_pruned(child_bound, node.sets, best.domain, side == 0 ? &best.low : &best.high);
      ++sum_.pruned_nodes;
      continue;
    }
    Node child;
    if (side == 1) {
      child.sets = std::move(node.sets);  // the last use of the parent's sets
    } else {
      child.sets = node.sets;
    }
    child.sets[static_cast<std::size_t>(best.domain)] = side == 0 ? best.low : best.high;
    child.bound = child_bound;
    child.depth = node.depth + 1;
    child.id = ++next_id_;
    child.warm_x = x;
    children.push_back(std::move(child));
  }
  if (children.empty()) return;
  if (!have_inc_ && !open_.diving()) {
    // Dive: the better child next, the other waits in the queue.
    std::size_t better = children.size() == 2 && children[1].bound > children[0].bound ? 1 : 0;
    for (std::size_t k = 0; k < children.size(); ++k) {
      if (k != better) open_.push(std::move(children[k]));
    }
    open_.dive(std::move(children[better]));
    return;
  }
  for (auto& c : children) open_.push(std::move(c));
}

void Search::run_branch_and_bound() {
  if (opt_.nlp_factory) {
    nlp_ = opt_.nlp_factory();
  } else if (opt_.nlp != "none") {
    nlp_ = nlp::make_solver(opt_.nlp);
    if (!nlp_) {
      stopped_ = true;
      stop_reason_ = fmt::format("unknown NLP backend '{}'", opt_.nlp);
      return;
    }
  }
  Node root;
  for (int d = 0; d < kNumDomains; ++d) {
    root.sets[static_cast<std::size_t>(d)].resize(static_cast<std::size_t>(pb_.domain_size(static_cast<Domain>(d))));
    std::iota(root.sets[static_cast<std::size_t>(d)].begin(), root.sets[static_cast<std::size_t>(d)].end(), 0);
  }
  if (leaves_in(root.sets) == 0) return;
  consider_incumbents();
  open_.dive(std::move(root));
  while (!stopped_) {
    Node node;
    if (!open_.next(node)) break;
    if (prunable(node.bound)) {
      note_pruned(node.bound, node.sets);
      ++sum_.pruned_nodes;
      continue;
    }
    process(std::move(node));
    report_progress(false);
    if (limits_hit()) break;
  }
}

void Search::finish() {
  const double open_bound = open_.best_bound();
  if (have_inc_) {
    sum_.best = best_.front().point;
    sum_.objective = best_.front().point.objective;
  } else {
    sum_.objective = std::numeric_limits<double>::quiet_NaN();
  }
  // Open nodes that cannot beat the incumbent do not keep the search from being finished.
  const bool no_backend = stop_reason_.rfind("unknown NLP", 0) == 0;
  const bool unfinished =
      stopped_ && (no_backend || (open_bound != kNoScore && !(have_inc_ && open_bound <= cutoff())));
  if (unfinished) {
    sum_.status = SolveStatus::kLimit;
    sum_.message = stop_reason_;
    const double bound = std::max({open_bound, pruned_bound_max_, inc_score_});
    sum_.best_bound = bound == kNoScore ? std::numeric_limits<double>::quiet_NaN() : objective_of(bound);
    sum_.gap = have_inc_ ? (bound - inc_score_) / std::max(std::abs(inc_score_), 1e-12)
                         : std::numeric_limits<double>::infinity();
  } else if (have_inc_) {
    sum_.status = SolveStatus::kOptimal;
    const double bound = std::max({inc_score_, pruned_bound_max_, open_bound});
    sum_.best_bound = objective_of(bound);
    sum_.gap = (bound - inc_score_) / std::max(std::abs(inc_score_), 1e-12);
    sum_.message = sum_.solver == SolverKind::kEnumerate ? "every leaf solved"
                                                         : "search finished: every node pruned or enumerated";
    if (opt_.top == 1 && !near(crowded_bound_) && !(open_bound != kNoScore && near(open_bound))) {
      const Leaf& inc = best_.front().point.leaf;
      sum_.ties_known = true;
      for (const auto& [score, leaf] : near_leaves_) {
        if (leaf == inc || !near(score)) continue;
        if (std::find(sum_.tied_leaves.begin(), sum_.tied_leaves.end(), leaf) == sum_.tied_leaves.end()) {
          sum_.tied_leaves.push_back(leaf);
        }
      }
    }
  } else if (cutoff_score_ != kNoScore) {
    sum_.status = SolveStatus::kCutoff;
    sum_.gap = std::numeric_limits<double>::infinity();
    sum_.best_bound = std::numeric_limits<double>::quiet_NaN();
    sum_.message = fmt::format("no design is better than the cutoff {}", *opt_.cutoff);
  } else {
    sum_.status = SolveStatus::kInfeasible;
    sum_.gap = std::numeric_limits<double>::infinity();
    sum_.best_bound = std::numeric_limits<double>::quiet_NaN();
    sum_.message = "no design meets the constraints";
  }
  if (sum_.failed_nodes > 0) {
    sum_.message += fmt::format("; {} node NLPs failed twice (kept with their parent's bound)", sum_.failed_nodes);
  }
}

// What no remaining catalogue item could meet: each enabled constraint alone, at the root's
// optimistic corner.
std::vector<std::string> explain_infeasible(const Problem& pb) {
  std::vector<std::string> out;
  for (int d = 0; d < kNumDomains; ++d) {
    if (pb.domain_size(static_cast<Domain>(d)) == 0) {
      out.push_back(fmt::format("filters: no {} left in the catalogue after the [design] filters",
                                to_string(static_cast<Domain>(d))));
    }
  }
  if (!out.empty()) return out;
  Sets all;
  for (int d = 0; d < kNumDomains; ++d) {
    all[static_cast<std::size_t>(d)].resize(static_cast<std::size_t>(pb.domain_size(static_cast<Domain>(d))));
    std::iota(all[static_cast<std::size_t>(d)].begin(), all[static_cast<std::size_t>(d)].end(), 0);
  }
  const Box root = combine(pb, summarise(pb, all));
  if (!root.compatible) {
    out.push_back("cell_voltage: no battery family's cell count is within the range of a motor and an ESC");
    return out;
  }
  const SolveSetup root_setup = root.setup();
  SolveSetup none = root_setup;
  for (const auto& d : constraint_table()) none.limits.disable(d.id);
  if (!relaxed_solve(root.props, none, pb.node_constants()).feasible) {
    out.push_back("capacity bounds: no capacity in the allowed range (or screening list) can be flown");
    return out;
  }
  std::vector<std::string> enabled;
  for (const auto& d : constraint_table()) {
    if (!root_setup.limits.on(d.id) || d.id == Constraint::kCellVoltage) continue;
    enabled.push_back(d.key);
    SolveSetup one = none;
    one.limits.setting(d.id).enabled = true;
    one.limits.setting(d.id).limit = root_setup.limits.limit(d.id);
    if (!relaxed_solve(root.props, one, pb.node_constants()).feasible) {
      out.push_back(
          fmt::format("{} (limit {} {}): no catalogue item can meet it, even at the best end of every property", d.key,
                      root_setup.limits.limit(d.id), d.unit));
    }
  }
  if (out.empty()) {
    std::string list;
    for (const auto& e : enabled) list += (list.empty() ? "" : ", ") + e;
    out.push_back(fmt::format("no single constraint excludes every item; together {} exclude every combination", list));
  }
  return out;
}

}  // namespace

Summary solve(const Problem& problem, const SolverOptions& options) {
  Summary sum;
  sum.solver = options.solver;
  sum.nlp_backend = options.solver == SolverKind::kEnumerate && !options.verify_leaves_with_nlp ? "none" : options.nlp;
  sum.combinations = problem.combinations();
  sum.notes = problem.notes();
  {
    // What the leaves fly, with the settings the result depends on (no silent defaults).
    const FlightModel& fm = problem.flight_model();
    const PhysicsConstants& c = problem.constants();
    sum.models = fmt::format("propulsion {}, battery {}", propulsion_model_name(fm.propulsion), to_string(fm.battery));
    if (fm.propulsion == PropulsionKind::kMomentum) {
      sum.models +=
          fmt::format(" (figure of merit {:g}, motor current share {:g}", c.figure_of_merit, c.motor_current_share);
    } else {
      sum.models += fmt::format(" (ESC efficiency {:g}, max duty {:g}", fm.esc_efficiency, fm.max_duty);
    }
    sum.models += fmt::format(", usable share {:g}", c.depth_of_discharge);
    if (fm.battery == BatteryKind::kLipo) {
      sum.models += fmt::format(", cell resistance {:g} ohm, cut-off {:g} V a cell", fm.cell_resistance_ohm,
                                fm.cutoff_cell_voltage_v);
    }
    sum.models += fmt::format(", avionics {:g} W, payload electronics {:g} W, air {:.4g} kg/m^3)", fm.avionics_w,
                              fm.payload_electronics_w, c.air_density_kg_m3);
  }
  const auto start = Clock::now();
  if (auto why = options.validate(); !why.empty()) {
    sum.status = SolveStatus::kLimit;
    sum.message = "invalid options: " + why;
    sum.objective = std::numeric_limits<double>::quiet_NaN();
    sum.gap = std::numeric_limits<double>::infinity();
    return sum;
  }
  Search search(problem, options, sum);
  if (options.solver == SolverKind::kEnumerate) {
    search.run_enumeration();
  } else {
    search.run_branch_and_bound();
  }
  search.finish();
  if (!problem.closed_form()) {
    sum.notes.push_back(
        fmt::format("leaves solved by the certified leaf solve (relative gap {:g}, local NLP {}): {} "
                    "interval bounds, {} local NLPs",
                    options.leaf_relative_gap, options.leaf_nlp, sum.leaf_intervals, sum.leaf_nlps));
    if (sum.uncertified_leaves > 0) {
      sum.notes.push_back(
          fmt::format("WARNING: {} leaves stopped short of their certificate (interval cap): their "
                      "optimum may be missed",
                      sum.uncertified_leaves));
    }
  }
  if (sum.status == SolveStatus::kInfeasible) sum.infeasible_constraints = explain_infeasible(problem);
  const auto found = options.describe_designs ? search.designs() : std::vector<DesignPoint>{};
  for (const auto& d : found) {
    Alternative a;
    a.design = describe_design(problem, d, options.active_tolerance);
    a.objective = d.objective;
    a.loses_by = std::abs(d.objective - found.front().objective);
    sum.alternatives.push_back(std::move(a));
  }
  if (!sum.alternatives.empty()) {
    sum.design = sum.alternatives.front().design;
    sum.worst_violation = sum.design->check.worst_violation;
  }
  sum.seconds_total = seconds_since(start);
  return sum;
}

}  // namespace heliodrone::bnb
