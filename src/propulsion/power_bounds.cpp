#include "propulsion/power_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace heliodrone {

Expected<PowerLawBound> power_law_lower_bound(const PropulsionModel& model, const AirAndSupply& where,
                                              double thrust_lo_n, double thrust_hi_n, int pieces) {
  if (!(thrust_lo_n > 0) || !(thrust_hi_n > thrust_lo_n) || pieces < 1) {
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("power bound needs 0 < thrust_lo < thrust_hi and pieces >= 1 (got {}, {}, {})",
                             thrust_lo_n, thrust_hi_n, pieces),
                 {}};
  }
  PowerLawBound b;
  b.thrust_lo_n = thrust_lo_n;
  b.thrust_hi_n = thrust_hi_n;
  b.pieces = pieces;
  b.k = std::numeric_limits<double>::infinity();
  const double ratio = std::pow(thrust_hi_n / thrust_lo_n, 1.0 / pieces);
  double a = thrust_lo_n;
  for (int j = 0; j < pieces; ++j) {
    const double hi = j + 1 == pieces ? thrust_hi_n : a * ratio;
    auto p = model.power_at(a, where);
    if (!p) return p.error();
    b.k = std::min(b.k, p->battery_power_w / (hi * std::sqrt(hi)));
    a = hi;
  }
  return b;
}

Expected<PowerLawBound> refined_power_law_lower_bound(const PropulsionModel& model, const AirAndSupply& where,
                                                      double thrust_lo_n, double thrust_hi_n, double relative_gap,
                                                      int max_evaluations) {
  if (!(thrust_lo_n > 0) || !(thrust_hi_n > thrust_lo_n) || !(relative_gap > 0)) {
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("power bound needs 0 < thrust_lo < thrust_hi and a positive gap (got {}, {}, {})",
                             thrust_lo_n, thrust_hi_n, relative_gap),
                 {}};
  }
  // Nodes t_0 < t_1 < ... with P(t_j): piece j is [t_j, t_j+1], lower bound P(t_j) / t_j+1^1.5.
  std::vector<double> t, p;
  auto power = [&](double thrust) -> Expected<double> {
    auto r = model.power_curve_at(thrust, where);
    if (!r) return r.error();
    return r->battery_power_w;
  };
  constexpr int kStart = 32;
  const double ratio = std::pow(thrust_hi_n / thrust_lo_n, 1.0 / kStart);
  for (int j = 0; j <= kStart; ++j) {
    const double x = j == kStart ? thrust_hi_n : thrust_lo_n * std::pow(ratio, j);
    auto v = power(x);
    if (!v) return v.error();
    t.push_back(x);
    p.push_back(*v);
  }
  int evaluations = kStart + 1;
  auto ratio_at = [&](std::size_t j) { return p[j] / (t[j] * std::sqrt(t[j])); };
  PowerLawBound b;
  b.thrust_lo_n = thrust_lo_n;
  b.thrust_hi_n = thrust_hi_n;
  for (;;) {
    double upper = std::numeric_limits<double>::infinity();  // smallest P / T^1.5 seen
    for (std::size_t j = 0; j < t.size(); ++j) upper = std::min(upper, ratio_at(j));
    double k = std::numeric_limits<double>::infinity();
    std::vector<std::size_t> split;
    for (std::size_t j = 0; j + 1 < t.size(); ++j) {
      const double lower = p[j] / (t[j + 1] * std::sqrt(t[j + 1]));
      k = std::min(k, lower);
      if (lower < (1 - relative_gap) * upper) split.push_back(j);
    }
    b.k = k;
    b.pieces = static_cast<int>(t.size()) - 1;
    if (split.empty() || evaluations + static_cast<int>(split.size()) > max_evaluations) return b;
    // Halve the flagged pieces (geometric midpoints), from the back so indices stay valid.
    for (auto it = split.rbegin(); it != split.rend(); ++it) {
      const std::size_t j = *it;
      const double mid = std::sqrt(t[j] * t[j + 1]);
      auto v = power(mid);
      if (!v) return v.error();
      t.insert(t.begin() + static_cast<long>(j) + 1, mid);
      p.insert(p.begin() + static_cast<long>(j) + 1, *v);
      ++evaluations;
    }
  }
}

Expected<PowerLawBound> node_power_law_lower_bound(const std::vector<const PropulsionModel*>& models,
                                                   const AirAndSupply& where, double thrust_lo_n, double thrust_hi_n,
                                                   int pieces) {
  if (models.empty()) return Error{ErrorCode::kInvalidInput, "a node needs at least one propulsion model", {}};
  PowerLawBound node;
  node.k = std::numeric_limits<double>::infinity();
  for (const PropulsionModel* m : models) {
    auto b = power_law_lower_bound(*m, where, thrust_lo_n, thrust_hi_n, pieces);
    if (!b) return b.error();
    if (b->k < node.k) node = *b;
  }
  return node;
}

}  // namespace heliodrone
