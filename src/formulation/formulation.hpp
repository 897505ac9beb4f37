#pragma once
// A formulation: one TOML file that states a problem for heliodrone (a sweep, a design, a
// field and path, the coupled job). Common sections are read here; each job's own section is
// read by its *_section.cpp. Reading is all or nothing: any bad or unknown key refuses the file,
// every key of every known section is checked whatever the job, and the readers are held to the
// key reference (formulation/reference.hpp).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <heliodrone/export.hpp>

#include "../core/expected.hpp"
#include "../core/toml_reader.hpp"
#include "../model/constraints.hpp"
#include "../model/prices.hpp"
#include "../physics/constants.hpp"
#include "coupled_section.hpp"
#include "design_section.hpp"
#include "drone_section.hpp"
#include "field_section.hpp"
#include "sweep_section.hpp"

namespace heliodrone {

// A value set from outside the file, by key path: the value is TOML text ("800", "[4, 6]",
// "\"rule\"", "true"). Applied before reading, so it is checked like the file's own values.
struct HELIODRONE_EXPORT Override {
  std::string path;
  std::string value;
};

struct HELIODRONE_EXPORT Formulation {
  std::string file;         // path it was read from
  std::string name;         // [formulation] name
  std::string description;  // [formulation] description
  // Catalogue folder, resolved against the formulation file's folder ([formulation] catalog,
  // default: the shipped catalog/ next to formulations/), and where that choice came from.
  std::string catalog_dir;
  std::string catalog_source;  // "[formulation] catalog" or "default (the formulation's folder/../catalog)"

  PhysicsConstants physics;  // [physics]
  // [physics] propulsion: the design optimiser's propulsion model (default data), and the
  // sweep's when given (it supersedes [drone] propulsion).
  PropulsionKind propulsion = PropulsionKind::kData;
  bool propulsion_given = false;
  // [physics] esc_efficiency and max_duty (the motor model's; the design's FlightModel holds them too).
  double esc_efficiency = 0.95;
  double max_duty = 1.0;
  ConstraintLimits limits;  // the table's defaults with [limits]
  PriceRules prices;        // [prices]
  DroneSpec drone;          // [drone] and [battery]

  std::optional<SweepSpec> sweep;      // [sweep]
  std::optional<DesignSpec> design;    // [design]
  std::optional<FieldSpec> field;      // [field] and [path]
  std::optional<CoupledSpec> coupled;  // [coupled]

  std::vector<Override> overrides;    // applied to the file's values
  std::vector<DefaultUsed> defaults;  // keys not given, with the default each took

  // True when the drone or the sweep names catalogue parts, so the catalogue must be loaded.
  bool needs_catalog() const;
};

// Reads and validates a formulation file (with overrides applied before reading).
HELIODRONE_EXPORT Expected<Formulation> load_formulation(const std::string& path,
                                                         const std::vector<Override>& overrides = {});
// Same, from text (`file` names it in messages; relative paths resolve against its folder).
HELIODRONE_EXPORT Expected<Formulation> parse_formulation(const std::string& text, const std::string& file,
                                                          const std::vector<Override>& overrides = {});
// "path=value" (as given to --set) to an Override; an error naming the text when malformed.
HELIODRONE_EXPORT Expected<Override> parse_override(const std::string& text);

}  // namespace heliodrone
