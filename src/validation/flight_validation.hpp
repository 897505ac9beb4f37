#pragma once
// Hover time of published aircraft (rows in the format of
// ../shared/validation/dji-payload-flight-time.csv: rotors, propeller, batteries, take-off mass,
// published flight time) against each model. Nothing is fitted on these rows: the propulsion
// models come from the catalogue's tables (and APC data), the battery defaults from their
// sources (physics/battery_model.hpp), the avionics power from research-physics.md.
//  - thesis: momentum theory with M = 0.6, the 0.9 share, the whole capacity at nominal voltage;
//  - data: the catalogue's measured tables whose propeller is within +-1.5 in of the aircraft's
//    and whose thrust range covers the hover thrust per rotor: median of their battery-side
//    power there; the battery model (DoD, OCV(SoC), R) and avionics watts;
//  - motor: the motor model (fitted on the tables) of the same tables' motors with the
//    aircraft's propeller (its class is unknown: the pooled 2-blade class): median power; the
//    same battery model and avionics.
// The aircraft's own motors are not in the file, which is why the motors of catalogue tables
// of the same propeller size stand in for them (stated in the report's assumptions).

#include <string>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../physics/battery_model.hpp"
#include "../physics/constants.hpp"
#include "../propulsion/motor_fit.hpp"

namespace heliodrone {

struct FlightRow {
  std::string product;
  int rotors = 4;
  double diameter_in = 0, pitch_in = 0;
  int batteries = 1;  // packs in parallel
  int cells = 6;
  double capacity_mAh_each = 0;
  double battery_voltage_v = 0;  // nominal
  double takeoff_mass_g = 0;
  double published_min = 0;
  int line = 0;
};

// Reads the CSV (columns as in the DJI file; extra columns are ignored). Bad input names file,
// line and column.
Expected<std::vector<FlightRow>> read_flight_rows(const std::string& path);

struct FlightPrediction {
  std::string product;
  double takeoff_mass_g = 0;
  double published_min = 0;
  double predicted_min = 0;
  double error = 0;          // predicted / published - 1
  double hover_power_w = 0;  // at the battery, all rotors + avionics
};

struct FlightModelResult {
  std::string name, description;
  std::vector<FlightPrediction> rows;
  double median_abs_error = 0, p90_abs_error = 0, median_error = 0;
};

struct FlightValidationOptions {
  PhysicsConstants thesis;
  double avionics_w = 20;           // research-physics.md: 10-25 W (unverified); 1 A at 6S (Shi et al.)
  double depth_of_discharge = 0.8;  // battery_model.hpp defaults
  double cell_resistance_ohm = 0.003;
  double cutoff_cell_voltage_v = 3.3;
  double diameter_window_in = 1.5;
  PropulsionFitOptions fit;
  std::string default_model = "data";
};

struct FlightValidationReport {
  std::vector<FlightModelResult> models;
  std::size_t default_model = 0;  // index into models
  std::vector<std::string> assumptions;
  std::vector<std::string> notes;
};

Expected<FlightValidationReport> validate_flights(const std::vector<FlightRow>& rows, const Catalog& catalog,
                                                  const std::vector<PropellerSample>& shaft_samples,
                                                  const FlightValidationOptions& options);

}  // namespace heliodrone
