#pragma once
// Constants of the sizing model (docs/model.md section 1). Each default is the thesis's value; a
// formulation file may change any of them.

#include <limits>

namespace heliodrone {

// Which torque coefficient blade-element theory uses. The thesis text says
// C_Q = C_T^(3/2)/sqrt(2); its torque column matches C_Q = C_T^(3/2).
enum class TorqueCoefficientModel { kThesisTable, kThesisText };
const char* to_string(TorqueCoefficientModel m);

struct PhysicsConstants {
  double air_density_kg_m3 = 1.225;
  // Air density the catalogue's thrust tables were measured in (the tables do not state it):
  // a bench point (T0, P0) is (T0 rho / rho0, P0 rho / rho0) at the site's density rho, and
  // full-throttle thrust scales with rho / rho0 (physics/atmosphere.hpp).
  double bench_air_density_kg_m3 = 1.225;
  // The site the density came from when a formulation states altitude and temperature
  // (physics/atmosphere.hpp, ISA troposphere): NaN when the density was given directly.
  double altitude_m = std::numeric_limits<double>::quiet_NaN();
  double temperature_c = std::numeric_limits<double>::quiet_NaN();  // NaN: the ISA temperature
  double gravity_m_s2 = 9.81;
  double lift_curve_slope_per_rad = 5.7;
  double figure_of_merit = 0.6;
  // Rotor solidity (blades x blade area / disk area, the blade an ellipse); 0.1344 reproduces
  // the thesis's rpm column within 1 rpm.
  double solidity = 0.1344;
  TorqueCoefficientModel torque_model = TorqueCoefficientModel::kThesisTable;
  double cell_voltage_nominal_v = 3.7;
  double cell_voltage_max_v = 4.2;
  double cell_voltage_min_v = 3.2;
  // Share of battery current that reaches the motors (ESC and avionics take the rest).
  double motor_current_share = 0.9;
  // Usable share of the battery's capacity; the thesis discharges fully (1.0).
  double depth_of_discharge = 1.0;
  // Recharge rate in C (1 C: a full charge in one hour).
  double recharge_rate_c = 1.0;
};

}  // namespace heliodrone
