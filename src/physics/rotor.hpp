#pragma once
// Rotor aerodynamics at hover: momentum theory with a figure of merit for power, blade-element
// theory for rotor speed and torque. Pure functions, SI units. Templated on the scalar type so
// the NLP layer can evaluate them with automatic-differentiation scalars as well as double.

#include <cmath>
#include <numbers>

#include "constants.hpp"

namespace heliodrone {

template <class T>
T disk_area_m2(const T& diameter_m) {
  using std::pow;
  return std::numbers::pi * diameter_m * diameter_m / 4.0;
}

// Ideal induced power of one rotor: T sqrt(T / (2 rho A)).
template <class T>
T ideal_induced_power_w(const T& thrust_n, const T& disk_area, double air_density_kg_m3) {
  using std::sqrt;
  return thrust_n * sqrt(thrust_n / (2.0 * air_density_kg_m3 * disk_area));
}

// Shaft power of one rotor at hover: ideal power over the figure of merit.
template <class T>
T hover_shaft_power_w(const T& thrust_n, const T& disk_area, const PhysicsConstants& c) {
  return ideal_induced_power_w(thrust_n, disk_area, c.air_density_kg_m3) / c.figure_of_merit;
}

// Blade-element hover state of one rotor.
struct BladeElementHover {
  double tip_pitch_angle_rad = 0;
  double inflow_ratio = 0;
  double thrust_coefficient = 0;
  double torque_coefficient = 0;
  double tip_speed_m_s = 0;
  double omega_rad_s = 0;
  double rpm = 0;
  double torque_nm = 0;
};

// Tip pitch angle theta_t = atan(pitch / (pi D)).
template <class T>
T tip_pitch_angle_rad(const T& diameter_m, const T& pitch_m) {
  using std::atan;
  return atan(pitch_m / (std::numbers::pi * diameter_m));
}

// Positive root of lambda^2 + (sigma a / 8) lambda - (sigma a / 8) theta_t = 0.
template <class T>
T inflow_ratio(const T& tip_pitch_rad, const PhysicsConstants& c) {
  using std::sqrt;
  const double k = c.solidity * c.lift_curve_slope_per_rad / 8.0;
  return (-k + sqrt(k * k + 4.0 * k * tip_pitch_rad)) / 2.0;
}

// Rotor speed [rad/s] that gives `thrust_n`: T = C_T rho A (Omega R)^2 with C_T = 2 lambda^2.
template <class T>
T hover_omega_rad_s(const T& thrust_n, const T& diameter_m, const T& pitch_m, const PhysicsConstants& c) {
  using std::sqrt;
  const T lambda = inflow_ratio(tip_pitch_angle_rad(diameter_m, pitch_m), c);
  const T ct = 2.0 * lambda * lambda;
  const T tip_speed = sqrt(thrust_n / (ct * c.air_density_kg_m3 * disk_area_m2(diameter_m)));
  return tip_speed / (diameter_m / 2.0);
}

// Torque [N m] at hover: Q = C_Q rho A (Omega R)^2 R.
template <class T>
T hover_torque_nm(const T& thrust_n, const T& diameter_m, const T& pitch_m, const PhysicsConstants& c) {
  using std::pow;
  using std::sqrt;
  const T lambda = inflow_ratio(tip_pitch_angle_rad(diameter_m, pitch_m), c);
  const T ct = 2.0 * lambda * lambda;
  T cq = ct * sqrt(ct);
  if (c.torque_model == TorqueCoefficientModel::kThesisText) cq = cq / std::numbers::sqrt2;
  // rho A (Omega R)^2 = T / C_T, so Q = (C_Q / C_T) T R.
  return cq / ct * thrust_n * (diameter_m / 2.0);
}

// The whole blade-element state, for reports.
BladeElementHover blade_element_hover(double thrust_n, double diameter_m, double pitch_m, const PhysicsConstants& c);

}  // namespace heliodrone
