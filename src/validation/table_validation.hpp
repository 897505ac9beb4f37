#pragma once
// Every thrust table of a catalogue against each propulsion model, in the hover band (30-80 %
// of the table's maximum thrust): the error of the predicted battery-side power and rpm at the
// table's thrust, as fractions (predicted / measured - 1). No model is scored on a row it was
// fitted on:
//  - thesis: momentum theory, figure of merit 0.6, the 0.9 share; blade-element rpm (nothing fitted);
//  - data: the table itself, leave-one-point-out (the point is predicted from the table's other
//    points, with the motor model of the next line outside their thrust range);
//  - motor: the motor model fitted with this combination's table left out (leave-one-combination-
//    out), so the motor's and propeller's other tables still inform it;
//  - motor-new-motor: the same with every table of the motor left out (a motor with no table).
// Pure library code; the CLI formats the report.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../physics/constants.hpp"
#include "../propulsion/motor_fit.hpp"

namespace heliodrone {

struct ErrorStats {
  int points = 0;
  double median_abs_power_error = 0;
  double p90_abs_power_error = 0;
  double max_abs_power_error = 0;
  double median_power_error = 0;  // signed: > 0 means the model asks for more power than measured
  int rpm_points = 0;
  std::optional<double> median_abs_rpm_error;  // absent when no table of the group has rpm
};

struct ModelValidation {
  std::string name;
  std::string description;
  ErrorStats all;
  std::map<std::string, ErrorStats> by_maker;      // motor maker
  std::map<std::string, ErrorStats> by_size_band;  // "<16 in", "16-24 in", "24-28 in", ">=28 in"
  int combinations = 0;                            // tables with at least one scored point
  int skipped_points = 0;                          // hover-band points the model could not predict (said in notes)
};

struct TableValidationReport {
  std::vector<ModelValidation> models;
  int combinations = 0;  // tables with hover-band points
  int points = 0;        // hover-band points
  std::vector<std::string> notes;
};

struct TableValidationOptions {
  PropulsionFitOptions fit;                           // exclusions are set per fold; the rest is used as given
  PhysicsConstants thesis;                            // the thesis model's constants
  bool leave_motor_out = true;                        // also score motor-new-motor
  std::function<void(int done, int total)> progress;  // called after each fit (may be empty)
};

// Size band of a propeller diameter (inches).
std::string size_band(double diameter_in);

// Fails when the catalogue has too few tables to fit the motor model.
Expected<TableValidationReport> validate_tables(const Catalog& catalog,
                                                const std::vector<PropellerSample>& shaft_samples,
                                                const TableValidationOptions& options);

}  // namespace heliodrone
