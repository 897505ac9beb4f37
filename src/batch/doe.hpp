#pragma once
// Designs of experiments as pure functions: which combinations of parameter levels make the
// cases of a study. No I/O; the study reader (study.hpp) turns a study file into these calls.

#include <cstdint>
#include <string>
#include <vector>

namespace heliodrone::batch {

// Every combination of `counts[k]` levels per parameter k, the first parameter varying slowest
// (nested loops in file order). Throws std::length_error beyond `max_cases`.
std::vector<std::vector<int>> full_factorial(const std::vector<int>& counts, std::size_t max_cases);

// A Latin hypercube of n points in [0, 1)^dims: in each dimension every stratum [i/n, (i+1)/n)
// holds exactly one point, placed uniformly within it; the strata of different dimensions are
// paired by independent random permutations. Reproducible on every machine for a given seed
// (mt19937_64 with our own conversions: the standard distributions are implementation-defined).
std::vector<std::vector<double>> latin_hypercube(int n, int dims, std::uint64_t seed);

// A continuous distribution of one parameter, sampled through its quantile function.
struct Distribution {
  enum class Kind { kUniform, kLogUniform, kNormal } kind = Kind::kUniform;
  double min = 0, max = 1;  // uniform, log-uniform; truncation of the normal when finite
  double mean = 0, sd = 1;  // normal
  // "" when the numbers make a distribution, else what is wrong.
  std::string validate() const;
  // The value at probability u in [0, 1).
  double quantile(double u) const;
};

}  // namespace heliodrone::batch
