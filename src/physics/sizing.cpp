#include "physics/sizing.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/units.hpp"

namespace heliodrone {

double arm_length_m(int rotors, double diameter_m, double tip_clearance) {
  // Motors on a circle of radius L: neighbours are 2 L sin(pi / n) apart, which must be at least
  // D (1 + clearance).
  return diameter_m * (1.0 + tip_clearance) / (2.0 * std::sin(std::numbers::pi / rotors));
}

double frame_mass_kg(const FrameMassModel& model, int rotors, double diameter_m) {
  switch (model.kind) {
    case FrameMassModel::Kind::kFixed:
      return model.fixed_kg;
    case FrameMassModel::Kind::kFromPropellerDiameter:
      return model.hub_kg +
             rotors * model.tubes_per_arm * model.tube_kg_per_m * arm_length_m(rotors, diameter_m, model.tip_clearance);
  }
  return model.fixed_kg;
}

Expected<HoverResult> evaluate_hover(const HoverInput& input, const PropulsionModel& propulsion,
                                     const PhysicsConstants& constants) {
  HoverResult r;
  r.battery_mass_kg = units::g_to_kg(input.battery.mass_g(input.capacity_mAh));
  r.auw_kg = input.mass_without_battery_kg + r.battery_mass_kg;
  r.thrust_per_rotor_n = constants.gravity_m_s2 * r.auw_kg / input.rotors;
  r.battery_voltage_v = pack_voltage_v(input.battery.cells, constants);
  auto rotor = propulsion.at_thrust(r.thrust_per_rotor_n);
  if (!rotor) return rotor.error();
  r.rotor = *rotor;
  // Measured (and motor-model) power already includes the ESC: no second 0.9 for them.
  const double share = propulsion.power_includes_esc() ? 1.0 : constants.motor_current_share;
  r.battery_current_a = input.rotors * r.rotor.current_a / share;
  const double capacity_ah = units::mah_to_ah(input.capacity_mAh);
  r.flight_time_s = constants.depth_of_discharge * capacity_ah / r.battery_current_a * units::kSecondsPerHour;
  r.battery_max_current_a = input.battery.max_discharge_c * capacity_ah;
  r.battery_current_margin = r.battery_max_current_a / r.battery_current_a;
  if (auto max_thrust = propulsion.max_thrust_n()) r.thrust_to_weight = *max_thrust / r.thrust_per_rotor_n;
  return r;
}

}  // namespace heliodrone
