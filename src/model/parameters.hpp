#pragma once
// The numbers of a design problem that a built problem can be re-solved with, without going back
// to the catalogue (bnb::Problem::set_parameters): payload and device masses, frame mass, physics
// constants (air density, figure of merit, depth of discharge, ...), every constraint limit, the
// required flight time, battery bounds and lines, prices. What a parameter cannot change is the
// problem's structure: the catalogue items in each domain (filters, pairing, families, rotor and
// device counts), which need a new build.
//
// The flight models' numeric settings (avionics and payload electronics watts, the lipo cells'
// resistance and cut-off, the motor model's duty) are parameters; the propulsion kind, the ESC
// efficiency and the bench air density are structure (the motor model is fitted with them).
//
// Each parameter is named by its formulation key path ("design.payload.water_g",
// "physics.air_density_kg_m3", "design.constraints.thrust_to_weight"), so a batch study, a
// Pareto sweep or a sensitivity study names what it varies the way the formulation states it.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "../core/error.hpp"
#include "../core/range.hpp"
#include "../physics/constants.hpp"
#include "constraints.hpp"
#include "flight_model.hpp"
#include "objectives.hpp"
#include "prices.hpp"

namespace heliodrone {

// Frame and other fixed masses of a catalogue design.
struct DesignMasses {
  bool frame_from_diameter = false;
  double frame_g = 0;        // fixed frame, flight controller and cabling
  double hub_g = 0;          // from-diameter: centre plate, FC, cabling
  double tube_g_per_m = 45;  // from-diameter: arm tube linear mass
  double tubes_per_arm = 1;
  double tip_clearance = 0.1;
  double fixed_g = 0;  // anything else carried (avionics, landing gear)
};

// A battery family of the formulation's own: a straight line of pack mass in capacity.
struct BatteryLine {
  std::string name;
  int cells = 12;
  double intercept_g = 0;
  double slope_g_per_mAh = 0;
  double max_discharge_c = 25;
  std::optional<double> price_usd_per_mAh;
  double capacity_min_mAh = 0, capacity_max_mAh = 0;  // range of the packs behind it (0: not stated)
  SourcePos where;
};

struct DesignParameters {
  DesignObjective objective = DesignObjective::kMaxFlightTime;
  PhysicsConstants physics;
  // The propulsion and battery models and their settings. Their kinds, the ESC efficiency and
  // the bench air density are the problem's structure (the items' models are built and fitted
  // with them): changing them needs a new build.
  FlightModel flight;
  ConstraintLimits limits;
  PriceRules prices;
  double device_g = 2000;      // one device
  double water_g = 1000;       // its water
  double max_extra_g = 50000;  // max-payload: the extra payload's upper bound
  DesignMasses masses;
  double capacity_min_mAh = 1000, capacity_max_mAh = 60000, capacity_step_mAh = 0;
  std::optional<double> max_discharge_c;  // overrides every family's C-rating
  bool allow_extrapolation = false;
  std::vector<BatteryLine> lines;    // the formulation's own battery lines (by name)
  double loaded_rpm_fraction = 0.8;  // rule pairing
  std::vector<double> screening_capacities_mAh;
};

// "" when every value is within its key's range and the bounds are consistent, else why not.
std::string validate(const DesignParameters& p);
// The constraint limits' part of validate (ranges; the constraints beyond hover need their
// [design.flight] settings).
std::string validate_limits(const ConstraintLimits& limits, const FlightModel& flight);

struct ParameterDef {
  std::string path;  // formulation key path
  std::string unit;
  Range range;
  std::string meaning;
};

// Every parameter of `p` by key path (own battery lines by their names), in a stable order.
std::vector<ParameterDef> parameter_table(const DesignParameters& p);
// The value at a key path; nullopt when the path names no parameter.
std::optional<double> get_parameter(const DesignParameters& p, std::string_view path);
// Sets one parameter; "" when done, else why not (unknown path, value out of range). Setting a
// constraint's limit switches the constraint on, as a number in [design.constraints] does.
std::string set_parameter(DesignParameters& p, std::string_view path, double value);

}  // namespace heliodrone
