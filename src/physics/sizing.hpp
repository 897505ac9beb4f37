#pragma once
// The multirotor sizing model at hover (docs/model.md section 1): mass build-up, hover operating
// point, currents, flight time and the design card's two feasibility checks.

#include <optional>

#include "../core/expected.hpp"
#include "battery.hpp"
#include "constants.hpp"
#include "propulsion.hpp"

namespace heliodrone {

// Frame, flight controller and cabling: a fixed mass (the thesis's final tables), or grown from
// the propeller diameter (its carbon-tube arms: a 7 x 9 mm tube weighs 0.045 kg per metre).
struct FrameMassModel {
  enum class Kind { kFixed, kFromPropellerDiameter };
  Kind kind = Kind::kFixed;
  double fixed_kg = 0;           // kFixed: the whole frame, FC and cabling
  double hub_kg = 0;             // kFromPropellerDiameter: centre plate, FC, cabling
  double tube_kg_per_m = 0.045;  // arm tube linear mass
  double tubes_per_arm = 1;
  double tip_clearance = 0.1;  // gap between neighbouring propeller tips, share of D
};

// Frame mass [kg] for `rotors` arms sized so neighbouring propellers of `diameter_m` clear.
double frame_mass_kg(const FrameMassModel& model, int rotors, double diameter_m);

// Arm length [m] from the centre to a motor so that neighbouring discs keep the clearance.
double arm_length_m(int rotors, double diameter_m, double tip_clearance);

struct HoverInput {
  int rotors = 4;
  double mass_without_battery_kg = 0;  // airframe, propulsion, avionics and payload
  BatteryFamily battery;
  double capacity_mAh = 0;
};

struct HoverResult {
  double battery_mass_kg = 0;
  double auw_kg = 0;
  double thrust_per_rotor_n = 0;
  double battery_voltage_v = 0;
  RotorOperatingPoint rotor;     // one rotor at hover
  double battery_current_a = 0;  // all motors plus the avionics share
  double flight_time_s = 0;
  double battery_max_current_a = 0;        // C-rating x capacity
  double battery_current_margin = 0;       // max current over drawn current
  std::optional<double> thrust_to_weight;  // max thrust over hover thrust, when max is known
};

// Evaluates a drone at hover (values only; the limits they are held to are the constraint
// table's, model/constraints.hpp). Fails when the propulsion model cannot reach the hover thrust.
Expected<HoverResult> evaluate_hover(const HoverInput& input, const PropulsionModel& propulsion,
                                     const PhysicsConstants& constants);

}  // namespace heliodrone
