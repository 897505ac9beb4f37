#pragma once
// The mixed-integer design problem as data (docs/model.md section 1): the catalogue domains to
// choose from (with filters), how motors and propellers are paired, battery families and
// capacity bounds, rotor and device counts, payload and fixed masses, the objective and the
// constraints. A plain value type: the formulation reader fills it from [design]
// (formulation/design_section.hpp), the optimiser (bnb/problem.hpp) builds from it, and neither
// the optimiser nor a library user building one by hand needs the TOML reader.

#include <optional>
#include <string>
#include <vector>

#include "../core/error.hpp"
#include "constraints.hpp"
#include "objectives.hpp"
#include "parameters.hpp"

namespace heliodrone {

// How motors and propellers are paired: the catalogue's tested combinations (thrust data at
// one voltage), or any motor with any propeller that meets a compatibility rule (momentum model).
enum class PairingMode { kCombinations, kRule };
const char* to_string(PairingMode m);

// Filters on one catalogue domain; empty or unset means no filter.
// Ids and makers match case-insensitively; a maker matches a filter that is the maker's name or
// its first word(s) ("KDE" matches "KDE Direct"). A filter that matches nothing is refused with
// the list of what exists.
struct ItemFilter {
  std::vector<std::string> ids;     // only these catalogue ids
  std::vector<std::string> makers;  // only these makers
  std::optional<double> price_max_usd;
  std::optional<double> mass_max_g;
  SourcePos ids_where, makers_where;
};

struct MotorFilter : ItemFilter {
  std::optional<double> kv_min, kv_max;
};

struct PropellerFilter : ItemFilter {
  std::optional<double> diameter_min_in, diameter_max_in;
};

struct EscFilter : ItemFilter {
  std::optional<double> current_min_a;
  // No ESC from the catalogue: one virtual ESC of this mass and unlimited rating (its
  // constraints then never bind). For catalogues without ESCs, or a fixed ESC mass.
  bool virtual_esc = false;
  double virtual_mass_g = 0;
  double virtual_price_usd = 0;
};

struct BatterySelection {
  // "catalog" (families fitted per cell count to the catalogue's packs), "thesis-12s", and the
  // names of the formulation's own lines ([design.batteries.lines.NAME]).
  std::vector<std::string> families = {"catalog"};
  std::vector<int> cells;                 // only these cell counts (empty: all)
  std::optional<double> max_discharge_c;  // overrides every family's C-rating
  double capacity_min_mAh = 1000;
  double capacity_max_mAh = 60000;
  double capacity_step_mAh = 0;  // 0: continuous; else capacity is a multiple of the step
  // Capacities beyond the packs a family was fitted to (a catalogue family's smallest and largest
  // pack, an own line's stated range) are refused unless this is set; then they are flagged.
  bool allow_extrapolation = false;
  std::vector<BatteryLine> lines;
  SourcePos families_where;
};

struct PairingRule {
  PairingMode mode = PairingMode::kCombinations;
  // Rule: a motor that has catalogue combinations accepts propellers whose diameter is within
  // its combinations' diameters widened by this; motors without combinations accept any.
  double diameter_tolerance_in = 2.0;
  // Rule: full-throttle rpm is this share of Kv x pack voltage (loaded motor).
  double loaded_rpm_fraction = 0.8;
};

struct DesignPayload {
  double device_g = 2000;          // one cleaning device
  double water_g = 1000;           // water per device
  std::vector<int> devices = {1};  // devices carried at once (a choice)
  double max_extra_g = 50000;      // max-payload: upper bound on payload beyond the devices
};

struct DesignSpec {
  DesignObjective objective = DesignObjective::kMaxFlightTime;
  SourcePos objective_where;
  std::vector<double> screening_capacities_mAh;  // max-screening-score
  std::vector<int> rotors = {4};
  DesignMasses masses;
  DesignPayload payload;
  MotorFilter motors;
  PropellerFilter propellers;
  EscFilter escs;
  BatterySelection batteries;
  PairingRule pairing;
  ConstraintLimits constraints;  // from the table's defaults, [limits], then [design.constraints]
  // The models the design is flown with: propulsion from [physics] propulsion (set by the
  // formulation reader), battery from [design.batteries] model, powers from [design].
  FlightModel flight;
  SourcePos where;  // the [design] table
};

// Research-physics.md section 2: flight controller, GNSS, radio and companion computer draw
// 10-25 W (unverified); the default of [design] avionics_w under the data and motor models
// (the thesis model's 0.9 share of the current already holds the avionics).
inline constexpr double kDefaultAvionicsW = 20.0;
// The usable share of a LiPo pack's capacity (FAST-UAV's DoD reference, SizingLab's "80 % use
// only"): the default of [physics] depth_of_discharge under [design.batteries] model = "lipo".
inline constexpr double kDefaultLipoDepthOfDischarge = 0.8;

}  // namespace heliodrone
