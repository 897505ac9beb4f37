#pragma once
// [sweep]: the thesis's capacity sweep over propellers (Table 4.4, Figures 3.14 and 4.2).

#include <optional>
#include <string>
#include <vector>

#include "../core/error.hpp"
#include "../core/toml_reader.hpp"
#include "drone_section.hpp"

namespace heliodrone {

// One propeller of the sweep: a size (flown with the drone's propulsion model), or a catalogue
// combination (motor + propeller + voltage), which the data model needs.
struct SweepPropeller {
  std::optional<double> diameter_in;  // absent when `combination` names the propeller
  std::optional<double> pitch_in;
  std::optional<double> max_thrust_g;  // one rotor at full throttle, for the 2:1 check
  std::optional<double> mass_g;        // overrides the build-up's propeller mass
  std::string combination;             // catalogue combination id ("" when sized by hand)
  SourcePos where;                     // the entry, for messages while resolving
};

struct SweepSpec {
  std::vector<SweepPropeller> propellers;
  double start_mAh = 2000;
  double stop_mAh = 50000;
  double step_mAh = 1000;
  std::vector<double> targets_min{30, 35, 40, 45, 50};
  bool curve = false;  // every capacity for every propeller instead of the target search

  // The capacities start, start + step, ... up to stop (inclusive, within rounding).
  std::vector<double> capacities_mAh() const;
};

SweepSpec read_sweep_section(const TomlTable& table, const DroneSpec& drone);

}  // namespace heliodrone
