#include "sensitivity/flight_leaf_nlp.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "bnb/leaf_solve.hpp"
#include "core/dual.hpp"
#include "model/objectives.hpp"

namespace heliodrone::sensitivity {

// The leaf NLP with what it refers to: FlightLeafNlp keeps a reference to its FlightLeaf, and
// the FlightLeaf a raw pointer to the pair's propulsion model, which the next set_parameters of
// the work problem replaces; so each NLP owns its leaf and shares the model it was made with.
class FlightLeafParametricNlp::Owned final : public nlp::NlpProblem {
 public:
  Owned(std::shared_ptr<const PropulsionModel> model, FlightLeaf leaf, bnb::SolveSetup setup,
        const bnb::FlightLeafNlp::Scales* scales)
      : model_(std::move(model)), leaf_(std::move(leaf)), setup_(std::move(setup)) {
    leaf_.propulsion = model_.get();
    nlp_ = scales
               ? std::make_unique<bnb::FlightLeafNlp>(leaf_, setup_, setup_.capacity_min_mAh, setup_.capacity_max_mAh,
                                                      *scales)
               : std::make_unique<bnb::FlightLeafNlp>(leaf_, setup_, setup_.capacity_min_mAh, setup_.capacity_max_mAh);
  }
  const FlightLeaf& leaf() const { return leaf_; }
  const bnb::SolveSetup& setup() const { return setup_; }
  const bnb::FlightLeafNlp& nlp() const { return *nlp_; }

  int num_variables() const override { return nlp_->num_variables(); }
  int num_constraints() const override { return nlp_->num_constraints(); }
  void bounds(std::span<double> xl, std::span<double> xu, std::span<double> gl, std::span<double> gu) const override {
    nlp_->bounds(xl, xu, gl, gu);
  }
  bool objective(std::span<const double> x, double& f) const override { return nlp_->objective(x, f); }
  bool objective_gradient(std::span<const double> x, std::span<double> g) const override {
    return nlp_->objective_gradient(x, g);
  }
  bool constraints(std::span<const double> x, std::span<double> g) const override { return nlp_->constraints(x, g); }
  bool constraint_jacobian(std::span<const double> x, std::span<double> j) const override {
    return nlp_->constraint_jacobian(x, j);
  }
  std::string constraint_name(int i) const override { return nlp_->constraint_name(i); }
  std::string variable_name(int i) const override { return nlp_->variable_name(i); }

 private:
  std::shared_ptr<const PropulsionModel> model_;
  FlightLeaf leaf_;
  bnb::SolveSetup setup_;
  std::unique_ptr<bnb::FlightLeafNlp> nlp_;
};

FlightLeafParametricNlp::FlightLeafParametricNlp(const bnb::Problem& problem, const bnb::Leaf& leaf,
                                                 std::vector<std::string> paths, std::vector<double> steps)
    : StudyLeafNlp(problem, leaf, std::move(paths), std::move(steps)) {
  for (const auto& path : paths_) {
    const auto v = get_parameter(base_, path);
    if (!v || !std::isfinite(*v)) {
      throw_input_error(SourcePos{"", 0, 0, path}, fmt::format("'{}' has no value in this problem", path));
    }
    p0_.push_back(*v);
  }
  nlp0_ = make(p0_, nullptr);
  if (!nlp0_) throw_input_error(SourcePos{}, "the leaf's items cannot fly together (cell count)");
  scales_ = nlp0_->nlp().scales();
}

FlightLeafParametricNlp::~FlightLeafParametricNlp() = default;

std::unique_ptr<FlightLeafParametricNlp::Owned> FlightLeafParametricNlp::make(
    std::span<const double> p, const bnb::FlightLeafNlp::Scales* scales) const {
  DesignParameters params = base_;
  // Only the parameters that differ from p0 (key paths may overlap: see LeafNlp::state_at).
  for (std::size_t k = 0; k < paths_.size(); ++k) {
    if (p[k] != p0_[k] && !set_parameter(params, paths_[k], p[k]).empty()) return nullptr;
  }
  if (!work_.set_parameters(params)) return nullptr;
  DesignProperties<double> props;
  if (!work_.leaf_properties(leaf_, props)) return nullptr;
  bnb::SolveSetup setup = work_.leaf_setup(leaf_);
  setup.capacity_step_mAh = 0;
  FlightLeaf fl = work_.flight_leaf(leaf_, props, setup.limits);
  auto model = work_.pairs()[static_cast<std::size_t>(leaf_[bnb::kPairs])].propulsion;
  if (!model) return nullptr;
  return std::make_unique<Owned>(std::move(model), std::move(fl), std::move(setup), scales);
}

const nlp::NlpProblem& FlightLeafParametricNlp::problem() const { return *nlp0_; }

std::unique_ptr<nlp::NlpProblem> FlightLeafParametricNlp::at(std::span<const double> p) const {
  auto nlp = make(p, &scales_);
  if (!nlp || nlp->num_constraints() != nlp0_->num_constraints()) return nullptr;  // a rating appeared or vanished
  for (int i = 0; i < nlp->num_constraints(); ++i) {
    if (nlp->nlp().row_constraint(i) != nlp0_->nlp().row_constraint(i)) return nullptr;
  }
  return nlp;
}

bool FlightLeafParametricNlp::outputs(std::span<const double> p, std::span<const double> x, std::span<double> q,
                                      std::span<double> dq_dx) const {
  using D = Dual<3>;
  const auto owned = make(p, &scales_);
  if (!owned) return false;
  const int n = nlp0_->num_variables();
  const int ip = nlp0_->nlp().payload_index(), iv = nlp0_->nlp().speed_index();
  const D cap_mAh = D::variable(x[0], 0) * 1000.0;
  const D payload = ip > 0 ? D::variable(x[static_cast<std::size_t>(ip)], ip) : D(0.0);
  const D speed = iv > 0 ? D::variable(x[static_cast<std::size_t>(iv)], iv) : D(0.0);
  const auto pt = flight_point<D>(owned->leaf(), cap_mAh, payload, iv > 0 ? &speed : nullptr);
  if (!pt.ok) return false;
  // Hover power: what the pack delivers (rotors, avionics and payload electronics).
  const D values[kNumOutputs] = {objective_value(owned->setup().objective, pt.props, pt.state), cap_mAh,
                                 pt.state.auw_kg * 1000.0, pt.power_w};
  for (int r = 0; r < kNumOutputs; ++r) {
    q[static_cast<std::size_t>(r)] = values[r].v;
    for (int j = 0; j < n; ++j) dq_dx[static_cast<std::size_t>(r * n + j)] = values[r].d[static_cast<std::size_t>(j)];
  }
  return std::isfinite(q[0]);
}

std::optional<std::vector<double>> FlightLeafParametricNlp::exact_solution() const {
  const auto owned = make(p0_, &scales_);
  if (!owned) return std::nullopt;
  auto slsqp = nlp::make_solver("nlopt");
  bnb::LeafSolveOptions lo;
  lo.relative_tolerance = 1e-7;
  lo.max_intervals = 200000;
  lo.local = slsqp.get();
  bnb::LeafSolveStats stats;
  const bnb::RelaxedSolution r = bnb::certified_leaf_solve(owned->leaf(), owned->setup(), lo, &stats);
  if (!r.feasible) return std::nullopt;
  std::vector<double> x{r.capacity_mAh / 1000.0};
  if (owned->nlp().payload_index() > 0) x.push_back(r.extra_payload_kg);
  if (owned->nlp().speed_index() > 0) {
    // The cruise at the certified point: its best-range speed (the range row's best case).
    const auto pt = flight_point<double>(owned->leaf(), r.capacity_mAh, r.extra_payload_kg);
    if (!pt.ok) return std::nullopt;
    const auto& leaf = owned->leaf();
    const auto best = cruise_range(leaf, pt.state.auw_kg);
    if (!best.ok) return std::nullopt;
    x.push_back(best.speed_m_s);
  }
  method_ = fmt::format("certified leaf solve (relative gap {:g}{})", lo.relative_tolerance,
                        stats.certified ? "" : ", NOT certified");
  // Polish: the certified point is within the gap of the optimum, not on it (a bisection's end
  // next to a binding constraint, an interval's middle near a flat maximum).
  nlp::NlpOptions no;
  no.tolerance = 1e-12;
  no.feasibility_tolerance = 1e-10;
  no.max_iterations = 200;
  no.start_near_optimum = true;
  const nlp::NlpResult polished = slsqp->solve(*owned, x, no);
  if (polished.x.size() != x.size()) return x;
  double f_cert = 0, f_pol = 0;
  std::vector<double> g(static_cast<std::size_t>(owned->num_constraints()));
  if (!owned->objective(x, f_cert) || !owned->objective(polished.x, f_pol) || !owned->constraints(polished.x, g))
    return x;
  const double worst = g.empty() ? -1.0 : *std::max_element(g.begin(), g.end());
  if (worst > 1e-9 || f_pol > f_cert + 1e-12 * std::max(1.0, std::abs(f_cert))) return x;
  method_ += ", polished by NLopt SLSQP";
  return polished.x;
}

}  // namespace heliodrone::sensitivity
