#pragma once
// A brushless motor on a propeller, first-order DC model (Drela, "First-Order DC Electric Motor
// Model", MIT 2007; research-physics.md section 1), with the propeller as static thrust and power
// coefficients in the propeller convention:
//
//   T = Ct rho n^2 D^4,  P_shaft = Cp rho n^3 D^5   (n in rev/s, D in m)
//   Q = P_shaft / omega,  I = Q / Kt + I0(omega),  V = omega / Kv + I R,  P_motor = V I
//   I0(omega) = I0 + k_w omega   (no-load current rising with speed: iron and bearing losses)
//   battery-side power of one rotor = P_motor / eta_esc    (the ESC counted once, here only)
//
// Kt = 1 / Kv in SI (N m/A = V s/rad; Kv = 100 rpm/V gives Kt = 0.0955 N m/A).
//
// Everything is closed form: the inverse (sizing) solve goes thrust -> rpm -> torque -> current
// -> voltage with no iteration, and the full-throttle speed at a supply voltage is the positive
// root of a quadratic (V(omega) = u V_bus with Q ~ omega^2). Templated on the scalar (only +, -,
// *, /, sqrt) so the NLP layer can take exact derivatives with dual numbers.
//
// Monotonicity (what a branch-and-bound needs): for Ct, Cp, R, I0, k_w >= 0 and Kv > 0, rpm,
// torque, motor current, motor voltage and battery-side power all rise strictly with thrust;
// power rises with I0, k_w, R and Cp, falls with Ct and with air density at fixed thrust.
// Full-throttle thrust rises with the supply voltage and the duty limit and falls with R, I0 and
// k_w. Power is not convex in thrust near zero (the I0 omega term goes as T^0.5).

#include <cmath>
#include <numbers>

namespace heliodrone {

struct MotorConstants {
  double kv_rpm_per_v = 0;
  double resistance_ohm = 0;               // winding (+ whatever the bench put in series), line-to-line
  double no_load_current_a = 0;            // I0 at zero speed (extrapolated)
  double no_load_current_a_per_rad_s = 0;  // growth of I0 with speed
  double kt_nm_per_a() const { return 30.0 / (std::numbers::pi * kv_rpm_per_v); }
};

struct PropellerCoefficients {
  double diameter_m = 0;
  double ct = 0;  // T / (rho n^2 D^4), static
  double cp = 0;  // P_shaft / (rho n^3 D^5), static
};

template <class T>
struct MotorOperatingPoint {
  T omega_rad_s = 0;
  T rpm = 0;
  T shaft_power_w = 0;
  T torque_nm = 0;
  T motor_current_a = 0;  // phase-equivalent DC current through the windings
  T motor_voltage_v = 0;  // what the ESC must deliver (duty = V / V_bus)
  T motor_power_w = 0;    // V I, the ESC's output
};

// Rotor speed [rad/s] that makes `thrust_n` at `density`.
template <class T>
T propeller_omega_rad_s(const T& thrust_n, const T& density_kg_m3, const PropellerCoefficients& p) {
  using std::sqrt;
  const double d2 = p.diameter_m * p.diameter_m;
  return 2.0 * std::numbers::pi * sqrt(thrust_n / (p.ct * density_kg_m3 * d2 * d2));
}

// The motor's state when its propeller makes `thrust_n` (inverse solve, no iteration).
template <class T>
MotorOperatingPoint<T> motor_point_at_thrust(const T& thrust_n, const T& density_kg_m3, const PropellerCoefficients& p,
                                             const MotorConstants& m) {
  MotorOperatingPoint<T> s;
  const double d = p.diameter_m;
  const double d5 = d * d * d * d * d;
  s.omega_rad_s = propeller_omega_rad_s(thrust_n, density_kg_m3, p);
  const T n = s.omega_rad_s / (2.0 * std::numbers::pi);
  s.rpm = 60.0 * n;
  s.shaft_power_w = p.cp * density_kg_m3 * n * n * n * d5;
  s.torque_nm = s.shaft_power_w / s.omega_rad_s;
  const double kt = m.kt_nm_per_a();
  s.motor_current_a = s.torque_nm / kt + m.no_load_current_a + m.no_load_current_a_per_rad_s * s.omega_rad_s;
  s.motor_voltage_v = s.omega_rad_s * kt + s.motor_current_a * m.resistance_ohm;
  s.motor_power_w = s.motor_voltage_v * s.motor_current_a;
  return s;
}

// Rotor speed [rad/s] at which the motor needs `available_voltage_v` (duty limit x supply):
// the positive root of (R kq / Kt) w^2 + (Kt + R k_w) w + R I0 - V = 0, Q = kq w^2.
// Zero when the voltage cannot even push the no-load current through R.
template <class T>
T full_throttle_omega_rad_s(const T& available_voltage_v, const T& density_kg_m3, const PropellerCoefficients& p,
                            const MotorConstants& m) {
  using std::sqrt;
  const double d = p.diameter_m;
  const double kt = m.kt_nm_per_a();
  const double two_pi = 2.0 * std::numbers::pi;
  const T kq = p.cp * density_kg_m3 * (d * d * d * d * d) / (two_pi * two_pi * two_pi);
  const T a = m.resistance_ohm * kq / kt;
  const double b = kt + m.resistance_ohm * m.no_load_current_a_per_rad_s;
  const T c = m.resistance_ohm * m.no_load_current_a - available_voltage_v;
  if (!(c < T(0.0))) return T(0.0);
  // 2 (-c) / (b + sqrt(b^2 - 4 a c)): the stable form, also right when R = 0 (a = 0).
  return -2.0 * c / (b + sqrt(b * b - 4.0 * a * c));
}

// Static thrust [N] at full throttle with `available_voltage_v` across the motor.
template <class T>
T full_throttle_thrust_n(const T& available_voltage_v, const T& density_kg_m3, const PropellerCoefficients& p,
                         const MotorConstants& m) {
  const T n = full_throttle_omega_rad_s(available_voltage_v, density_kg_m3, p, m) / (2.0 * std::numbers::pi);
  const double d2 = p.diameter_m * p.diameter_m;
  return p.ct * density_kg_m3 * n * n * d2 * d2;
}

// Figure of merit of the propeller alone, sqrt(2/pi) Ct^1.5 / Cp (the factor sqrt(2/pi) turns
// the propeller convention into the rotor one; without it FM is overstated by 25 %).
inline double propeller_figure_of_merit(double ct, double cp) {
  return std::sqrt(2.0 / std::numbers::pi) * ct * std::sqrt(ct) / cp;
}

}  // namespace heliodrone
