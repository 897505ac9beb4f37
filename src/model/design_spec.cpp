#include "design_spec.hpp"

namespace heliodrone {

const char* to_string(PairingMode m) { return m == PairingMode::kRule ? "rule" : "combinations"; }

}  // namespace heliodrone
