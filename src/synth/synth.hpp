#pragma once
// A synthetic but physically plausible component catalogue, for scaling tests and benchmarks.
// Trends follow the real catalogue (catalog/README.md): motor mass ~ 0.065 g per g of maximum
// thrust, Kv chosen so full throttle spins the design propeller to its maximum thrust, thrust
// tables from momentum theory with a figure of merit 0.55-0.68 and a motor+ESC efficiency
// 0.80-0.90 (so ideal/electrical power lies in about 0.41-0.61, as real tables give 0.45-0.64),
// LiPo packs on per-cell-count mass lines like Tattu's, ESCs sized like T-Motor's and
// Hobbywing's. Deterministic for a seed on every platform (own distributions over mt19937_64).

#include <cstdint>
#include <string>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"

namespace heliodrone {

struct SynthOptions {
  int motors = 20;                         // motors generated
  int propellers = 10;                     // propellers generated (diameters 10-36 in)
  int propellers_per_motor = 3;            // each motor is tested with this many propellers nearest its size
  std::uint64_t seed = 1;                  // same seed, same catalogue
  std::vector<int> cell_counts = {6, 12};  // one battery family per cell count
  int packs_per_family = 6;                // packs per cell count (distinct capacities)
  int escs = 6;                            // ESCs (about half rated to 12S or more)

  // Empty when valid, else what is wrong (e.g. "motors must be >= 1").
  std::string validate() const;
};

// Combinations = motors x min(propellers_per_motor, propellers); design combinations for a
// benchmark = combinations x cell_counts.size() x escs x rotor counts x device counts.
// Throws HeliodroneError (kInvalidInput) when `options` is invalid.
Catalog synthesize_catalog(const SynthOptions& options);

}  // namespace heliodrone
