#include "physics/rotor.hpp"

#include "core/units.hpp"

namespace heliodrone {

const char* to_string(TorqueCoefficientModel m) {
  switch (m) {
    case TorqueCoefficientModel::kThesisTable:
      return "thesis-table";
    case TorqueCoefficientModel::kThesisText:
      return "thesis-text";
  }
  return "unknown";
}

BladeElementHover blade_element_hover(double thrust_n, double diameter_m, double pitch_m, const PhysicsConstants& c) {
  BladeElementHover h;
  h.tip_pitch_angle_rad = tip_pitch_angle_rad(diameter_m, pitch_m);
  h.inflow_ratio = inflow_ratio(h.tip_pitch_angle_rad, c);
  h.thrust_coefficient = 2.0 * h.inflow_ratio * h.inflow_ratio;
  h.torque_coefficient = std::pow(h.thrust_coefficient, 1.5);
  if (c.torque_model == TorqueCoefficientModel::kThesisText) h.torque_coefficient /= std::numbers::sqrt2;
  h.omega_rad_s = hover_omega_rad_s(thrust_n, diameter_m, pitch_m, c);
  h.tip_speed_m_s = h.omega_rad_s * diameter_m / 2.0;
  h.rpm = units::rad_s_to_rpm(h.omega_rad_s);
  h.torque_nm = hover_torque_nm(thrust_n, diameter_m, pitch_m, c);
  return h;
}

}  // namespace heliodrone
