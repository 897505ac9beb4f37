#include "nlp/nlp.hpp"

#include "nlp/nlp_detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <vector>

namespace heliodrone::nlp {

const char* to_string(NlpOutcome outcome) {
  switch (outcome) {
    case NlpOutcome::kOptimal:
      return "optimal";
    case NlpOutcome::kInfeasible:
      return "infeasible";
    case NlpOutcome::kLimit:
      return "limit";
    case NlpOutcome::kFailed:
      return "failed";
  }
  return "unknown";
}

std::unique_ptr<NlpSolver> make_solver(const std::string& name) {
  if (name == "ipopt") return make_ipopt_solver();
  if (name == "nlopt") return make_nlopt_solver("slsqp");
  const std::string prefix = "nlopt-";
  if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) {
    return make_nlopt_solver(name.substr(prefix.size()));
  }
  return nullptr;
}

namespace detail {

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

bool is_finite_bound(double bound) { return std::isfinite(bound) && std::abs(bound) < 0.5 * kInfinity; }

void clip_into_bounds(std::span<double> x, std::span<const double> x_lower, std::span<const double> x_upper) {
  for (std::size_t j = 0; j < x.size(); ++j) {
    const bool has_lower = is_finite_bound(x_lower[j]);
    const bool has_upper = is_finite_bound(x_upper[j]);
    if (!std::isfinite(x[j])) x[j] = has_lower ? x_lower[j] : (has_upper ? x_upper[j] : 0.0);
    if (has_lower) x[j] = std::max(x[j], x_lower[j]);
    if (has_upper) x[j] = std::min(x[j], x_upper[j]);
  }
}

std::string start_point_error(const NlpProblem& problem, std::span<const double> x0) {
  const int n = problem.num_variables();
  if (n > 0 && static_cast<int>(x0.size()) == n) return {};
  return "start point has " + std::to_string(x0.size()) + " entries, problem has " + std::to_string(n) + " variables";
}

}  // namespace detail

using detail::is_finite_bound;

double max_violation(const NlpProblem& problem, std::span<const double> x) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  if (static_cast<int>(x.size()) != n) return kInf;
  std::vector<double> x_lower(n), x_upper(n), g_lower(m), g_upper(m), g(m);
  try {
    problem.bounds(x_lower, x_upper, g_lower, g_upper);
    double worst = 0;
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(x[j])) return kInf;
      if (is_finite_bound(x_lower[j])) worst = std::max(worst, x_lower[j] - x[j]);
      if (is_finite_bound(x_upper[j])) worst = std::max(worst, x[j] - x_upper[j]);
    }
    if (m > 0 && !problem.constraints(x, g)) return kInf;
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(g[i])) return kInf;
      if (is_finite_bound(g_lower[i])) worst = std::max(worst, g_lower[i] - g[i]);
      if (is_finite_bound(g_upper[i])) worst = std::max(worst, g[i] - g_upper[i]);
    }
    return worst;
  } catch (...) {
    return kInf;  // callbacks must not throw; if one does, the point is unusable
  }
}

}  // namespace heliodrone::nlp
