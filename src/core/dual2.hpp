#pragma once
// Second-order forward-mode dual numbers: value, gradient and Hessian (lower triangle, row-major)
// in N variables, for exact Hessians of the hover model in the node NLP (bnb/relaxation_nlp.hpp).
// The operations of core/dual.hpp that physics/rotor.hpp and physics/hover_model.hpp use (atan is
// dual.hpp's alone: nothing differentiated twice calls it); found by ADL in namespace heliodrone.
// Kept apart from Dual rather than written as Dual<Dual>: that would order the operations
// differently and change the derivatives' last bits, and do N x N work for a symmetric Hessian.

#include <array>
#include <cmath>
#include <cstddef>

namespace heliodrone {

template <int N>
struct Dual2 {
  static constexpr int kHessianSize = N * (N + 1) / 2;
  double v = 0;
  std::array<double, N> d{};
  std::array<double, kHessianSize> h{};  // h[i (i + 1) / 2 + j] = d2/dxi dxj, j <= i

  Dual2() = default;
  Dual2(double value) : v(value) {}  // NOLINT: a constant promotes implicitly
  static Dual2 variable(double value, int i) {
    Dual2 x(value);
    x.d[static_cast<std::size_t>(i)] = 1.0;
    return x;
  }
};

// f(a) from f, f' and f'' at a.v: d = f' a.d, h = f' a.h + f'' a.d a.d^T.
template <int N>
Dual2<N> chain2(const Dual2<N>& a, double f, double f1, double f2) {
  Dual2<N> r(f);
  for (int i = 0, k = 0; i < N; ++i) {
    r.d[i] = f1 * a.d[i];
    for (int j = 0; j <= i; ++j, ++k) r.h[k] = f1 * a.h[k] + f2 * a.d[i] * a.d[j];
  }
  return r;
}

template <int N>
Dual2<N> operator-(const Dual2<N>& a) {
  return chain2(a, -a.v, -1.0, 0.0);
}
template <int N>
Dual2<N> operator+(const Dual2<N>& a, const Dual2<N>& b) {
  Dual2<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  for (int k = 0; k < Dual2<N>::kHessianSize; ++k) r.h[k] = a.h[k] + b.h[k];
  return r;
}
template <int N>
Dual2<N> operator-(const Dual2<N>& a, const Dual2<N>& b) {
  Dual2<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  for (int k = 0; k < Dual2<N>::kHessianSize; ++k) r.h[k] = a.h[k] - b.h[k];
  return r;
}
template <int N>
Dual2<N> operator*(const Dual2<N>& a, const Dual2<N>& b) {
  Dual2<N> r(a.v * b.v);
  for (int i = 0, k = 0; i < N; ++i) {
    r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    for (int j = 0; j <= i; ++j, ++k) {
      r.h[k] = a.h[k] * b.v + a.d[i] * b.d[j] + a.d[j] * b.d[i] + a.v * b.h[k];
    }
  }
  return r;
}
template <int N>
Dual2<N> operator/(const Dual2<N>& a, const Dual2<N>& b) {
  const double inv = 1.0 / b.v;
  return a * chain2(b, inv, -inv * inv, 2.0 * inv * inv * inv);
}
template <int N>
Dual2<N> operator+(const Dual2<N>& a, double b) {
  Dual2<N> r = a;
  r.v += b;
  return r;
}
template <int N>
Dual2<N> operator+(double a, const Dual2<N>& b) {
  return b + a;
}
template <int N>
Dual2<N> operator-(const Dual2<N>& a, double b) {
  return a + (-b);
}
template <int N>
Dual2<N> operator-(double a, const Dual2<N>& b) {
  return (-b) + a;
}
template <int N>
Dual2<N> operator*(const Dual2<N>& a, double b) {
  return chain2(a, a.v * b, b, 0.0);
}
template <int N>
Dual2<N> operator*(double a, const Dual2<N>& b) {
  return b * a;
}
template <int N>
Dual2<N> operator/(const Dual2<N>& a, double b) {
  return a * (1.0 / b);
}
template <int N>
Dual2<N> operator/(double a, const Dual2<N>& b) {
  return Dual2<N>(a) / b;
}

template <int N>
Dual2<N> sqrt(const Dual2<N>& a) {
  const double s = std::sqrt(a.v);
  return chain2(a, s, 0.5 / s, -0.25 / (s * a.v));
}
template <int N>
Dual2<N> pow(const Dual2<N>& a, double p) {
  return chain2(a, std::pow(a.v, p), p * std::pow(a.v, p - 1.0), p * (p - 1.0) * std::pow(a.v, p - 2.0));
}
template <int N>
Dual2<N> atan(const Dual2<N>& a) {
  const double q = 1.0 / (1.0 + a.v * a.v);
  return chain2(a, std::atan(a.v), q, -2.0 * a.v * q * q);
}
template <int N>
Dual2<N> log(const Dual2<N>& a) {
  return chain2(a, std::log(a.v), 1.0 / a.v, -1.0 / (a.v * a.v));
}

template <int N>
bool operator<(const Dual2<N>& a, const Dual2<N>& b) {
  return a.v < b.v;
}
template <int N>
bool operator>(const Dual2<N>& a, const Dual2<N>& b) {
  return a.v > b.v;
}

template <int N>
double value_of(const Dual2<N>& x) {
  return x.v;
}

}  // namespace heliodrone
