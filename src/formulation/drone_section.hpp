#pragma once
// [drone] and [battery]: the airframe and battery every sizing job starts from.
//
// The mass without battery is stated the way engineers think of it: either one fixed figure
// (the thesis's 5863 g reference build) or a build-up from parts (motor, propeller and ESC
// masses per rotor, from the catalogue or given in grams, plus frame and avionics). The payload
// (device + water) is kept apart so the coupled design loop can change the water. Values that
// need the catalogue are resolved by the resolve_* functions below, not while reading.

#include <optional>
#include <string>

#include "../catalog/catalog.hpp"
#include "../core/error.hpp"
#include "../core/expected.hpp"
#include "../core/toml_reader.hpp"
#include "../physics/battery.hpp"
#include "../physics/sizing.hpp"
#include "../propulsion/propulsion_factory.hpp"

namespace heliodrone {

// One per-rotor part of the build-up: a catalogue id, or a mass in grams (exactly one).
struct PartMass {
  std::string catalog_id;        // "" when given as grams
  std::optional<double> mass_g;  // when given as grams
  SourcePos where;               // the key, for messages while resolving
};

// Mass build-up of everything but battery and payload.
struct MassBuildUp {
  PartMass motor;
  PartMass propeller;  // a sweep propeller may override it with its own mass
  PartMass esc;
  FrameMassModel frame;   // SI inside (kg, m)
  double avionics_g = 0;  // flight controller, GNSS, radio, cabling not in the frame model
};

// Payload carried: the cleaning device plus its water.
struct PayloadSpec {
  double device_g = 2000;  // thesis: one 2 kg device
  double water_g = 1000;   // thesis Table 4.4: 1 L of water
  double total_g() const { return device_g + water_g; }
};

struct BatterySpec {
  enum class Family { kThesis12s, kCatalog, kLine };
  Family family = Family::kThesis12s;
  int cells = 12;
  // kLine: the explicit mass line (kThesis12s and kCatalog fill these when resolved).
  double intercept_g = 0;
  double slope_g_per_mAh = 0;
  // Overrides the family's C-rating when set (thesis line: 25 C; catalogue: lowest pack).
  std::optional<double> max_discharge_c;
  // Usable share of capacity when given here; formulation.cpp moves it into [physics].
  std::optional<double> depth_of_discharge;
  SourcePos where;  // of `family` (or the [battery] table), for messages while resolving
};

struct DroneSpec {
  int rotors = 4;
  // Fixed mass without battery and payload (thesis: 5863 g), or a build-up; exactly one.
  std::optional<double> mass_without_battery_g = 5863.0;
  std::optional<MassBuildUp> build_up;
  PayloadSpec payload;
  BatterySpec battery;
  PropulsionKind propulsion = PropulsionKind::kMomentum;
  SourcePos propulsion_where;

  // True when resolving needs a catalogue (catalogue battery family or ids in the build-up).
  bool needs_catalog() const;
};

// Reads [drone] and [battery] from the root table (both optional; defaults are the thesis's).
// `physics_propulsion`, when [physics] propulsion is given, supersedes [drone] propulsion (which
// may then only repeat it).
DroneSpec read_drone_sections(const TomlTable& root, const std::string& base_dir,
                              std::optional<PropulsionKind> physics_propulsion = std::nullopt);

// The battery family of a drone. `catalog` may be null unless the family is "catalog".
Expected<BatteryFamily> resolve_battery_family(const BatterySpec& spec, const Catalog* catalog);

// Per-rotor masses that replace the build-up's (a sweep propeller's own mass, or the parts of
// a catalogue combination when the build-up leaves them out).
struct PartOverrides {
  std::optional<double> motor_g;
  std::optional<double> propeller_g;
};

// Mass without battery and payload [kg] for a propeller of `diameter_m` (the frame may grow with
// it). `catalog` may be null unless the build-up names catalogue ids.
Expected<double> airframe_mass_kg(const DroneSpec& drone, const Catalog* catalog, double diameter_m,
                                  const PartOverrides& overrides = {});

}  // namespace heliodrone
