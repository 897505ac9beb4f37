#include "batch/doe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <boost/math/distributions/normal.hpp>

namespace heliodrone::batch {
namespace {

// A double in [0, 1) from the top 53 bits (exact and the same everywhere).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// An integer in [0, n) without modulo bias (rejection), for the permutations.
std::uint64_t below(std::mt19937_64& g, std::uint64_t n) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  for (;;) {
    const std::uint64_t x = g();
    if (x < limit) return x % n;
  }
}

}  // namespace

std::vector<std::vector<int>> full_factorial(const std::vector<int>& counts, std::size_t max_cases) {
  std::size_t total = 1;
  for (int c : counts) {
    if (c <= 0) return {};
    if (total > max_cases / static_cast<std::size_t>(c)) {
      throw std::length_error(fmt::format("more than {} cases", max_cases));
    }
    total *= static_cast<std::size_t>(c);
  }
  std::vector<std::vector<int>> out(total, std::vector<int>(counts.size(), 0));
  for (std::size_t i = 0; i < total; ++i) {
    std::size_t rest = i;
    for (std::size_t k = counts.size(); k-- > 0;) {
      out[i][k] = static_cast<int>(rest % static_cast<std::size_t>(counts[k]));
      rest /= static_cast<std::size_t>(counts[k]);
    }
  }
  return out;
}

std::vector<std::vector<double>> latin_hypercube(int n, int dims, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<std::vector<double>> out(static_cast<std::size_t>(n),
                                       std::vector<double>(static_cast<std::size_t>(dims)));
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int d = 0; d < dims; ++d) {
    std::iota(perm.begin(), perm.end(), 0);
    for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[below(g, i)]);  // Fisher-Yates
    for (int i = 0; i < n; ++i) {
      const double u = (perm[static_cast<std::size_t>(i)] + unit(g)) / n;
      out[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] = std::min(u, std::nextafter(1.0, 0.0));
    }
  }
  return out;
}

std::string Distribution::validate() const {
  switch (kind) {
    case Kind::kUniform:
      if (!(std::isfinite(min) && std::isfinite(max) && min < max)) {
        return fmt::format("uniform needs finite min < max (min = {}, max = {})", min, max);
      }
      return "";
    case Kind::kLogUniform:
      if (!(std::isfinite(min) && std::isfinite(max) && 0 < min && min < max)) {
        return fmt::format("log-uniform needs 0 < min < max (min = {}, max = {})", min, max);
      }
      return "";
    case Kind::kNormal:
      if (!std::isfinite(mean) || !(sd > 0 && std::isfinite(sd))) {
        return fmt::format("normal needs a finite mean and sd > 0 (mean = {}, sd = {})", mean, sd);
      }
      if (!(min < max)) return fmt::format("normal: the truncation needs min < max (min = {}, max = {})", min, max);
      {
        const boost::math::normal_distribution<double> nd(mean, sd);
        const double mass = (std::isfinite(max) ? boost::math::cdf(nd, max) : 1.0) -
                            (std::isfinite(min) ? boost::math::cdf(nd, min) : 0.0);
        if (!(mass > 1e-12)) {
          return fmt::format("normal: [min, max] = [{}, {}] holds no probability for mean {} and sd {}", min, max, mean,
                             sd);
        }
      }
      return "";
  }
  return "unknown distribution";
}

double Distribution::quantile(double u) const {
  switch (kind) {
    case Kind::kUniform:
      return min + u * (max - min);
    case Kind::kLogUniform:
      return std::exp(std::log(min) + u * (std::log(max) - std::log(min)));
    case Kind::kNormal: {
      const boost::math::normal_distribution<double> nd(mean, sd);
      const double lo = std::isfinite(min) ? boost::math::cdf(nd, min) : 0.0;
      const double hi = std::isfinite(max) ? boost::math::cdf(nd, max) : 1.0;
      // p strictly inside (0, 1): the quantile is finite even for u = 0 without a truncation.
      const double p = std::clamp(lo + u * (hi - lo), std::numeric_limits<double>::min(), std::nextafter(1.0, 0.0));
      return std::clamp(boost::math::quantile(nd, p), min, max);
    }
  }
  return min;
}

}  // namespace heliodrone::batch
