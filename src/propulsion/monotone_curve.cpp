#include "propulsion/monotone_curve.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace heliodrone {

Expected<MonotoneCurve> MonotoneCurve::fit(const std::vector<double>& x, const std::vector<double>& y, Space space) {
  auto fail = [](std::string message) { return Error{ErrorCode::kInvalidInput, std::move(message), {}}; };
  if (x.size() != y.size()) return fail("interpolation needs as many y values as x values");
  if (x.size() < 2) return fail(fmt::format("interpolation needs at least two points, has {}", x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return fail("interpolation points must be finite");
    if (i > 0 && !(x[i] > x[i - 1])) {
      return fail(fmt::format("interpolation needs strictly increasing x, but {} follows {}", x[i], x[i - 1]));
    }
    if (space == Space::kLogLog && !(x[i] > 0 && y[i] > 0)) {
      return fail(fmt::format("log-log interpolation needs positive values, found ({}, {})", x[i], y[i]));
    }
  }
  MonotoneCurve c;
  c.space_ = space;
  c.x_ = x;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c.u_.push_back(space == Space::kLogLog ? std::log(x[i]) : x[i]);
    c.v_.push_back(space == Space::kLogLog ? std::log(y[i]) : y[i]);
  }
  const std::size_t n = x.size();
  std::vector<double> h(n - 1), d(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = c.u_[k + 1] - c.u_[k];
    d[k] = (c.v_[k + 1] - c.v_[k]) / h[k];
  }
  c.m_.assign(n, 0.0);
  c.m_.front() = d.front();
  c.m_.back() = d.back();
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (d[k - 1] * d[k] > 0) {
      // Weighted harmonic mean of the neighbouring secants: keeps alpha, beta <= 3, so monotone.
      const double w1 = 2 * h[k] + h[k - 1];
      const double w2 = h[k] + 2 * h[k - 1];
      c.m_[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
    }  // else a local extremum or flat stretch: slope 0 keeps it from overshooting
  }
  return c;
}

double MonotoneCurve::to_u(double x) const { return space_ == Space::kLogLog ? std::log(x) : x; }

void MonotoneCurve::eval(double u, double& v, double& dv, double* d2v) const {
  if (u <= u_.front()) {
    v = v_.front() + m_.front() * (u - u_.front());
    dv = m_.front();
    if (d2v) *d2v = 0;
    return;
  }
  const auto it = std::upper_bound(u_.begin(), u_.end(), u);
  std::size_t k = static_cast<std::size_t>(it - u_.begin());
  k = std::min(k, u_.size() - 1) - 1;
  const double h = u_[k + 1] - u_[k];
  const double t = (u - u_[k]) / h;
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
  const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  v = h00 * v_[k] + h10 * h * m_[k] + h01 * v_[k + 1] + h11 * h * m_[k + 1];
  const double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1;
  const double d01 = -6 * t2 + 6 * t, d11 = 3 * t2 - 2 * t;
  dv = (d00 * v_[k] + d01 * v_[k + 1]) / h + d10 * m_[k] + d11 * m_[k + 1];
  if (d2v) {
    *d2v = ((12 * t - 6) * v_[k] + (6 - 12 * t) * v_[k + 1]) / (h * h) +
           ((6 * t - 4) * m_[k] + (6 * t - 2) * m_[k + 1]) / h;
  }
}

double MonotoneCurve::operator()(double x) const {
  double v = 0, dv = 0;
  eval(to_u(x), v, dv);
  return space_ == Space::kLogLog ? std::exp(v) : v;
}

double MonotoneCurve::derivative(double x) const {
  double v = 0, dv = 0;
  eval(to_u(x), v, dv);
  // y = exp(V(log x)): dy/dx = y V' / x.
  return space_ == Space::kLogLog ? std::exp(v) * dv / x : dv;
}

double MonotoneCurve::second_derivative(double x) const {
  double v = 0, dv = 0, d2v = 0;
  eval(to_u(x), v, dv, &d2v);
  if (space_ == Space::kLinear) return d2v;
  // y = exp(V(u)), u = log x: y'' = y (V'^2 + V'' - V') / x^2.
  return std::exp(v) * (dv * dv + d2v - dv) / (x * x);
}

}  // namespace heliodrone
