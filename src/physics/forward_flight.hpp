#pragma once
// Rotor power beyond hover: level forward flight, climb and descent, per rotor, shaft side
// (research-physics.md section 4). Pure functions, SI units, templated on the scalar where the
// optimiser may want derivatives (only +, -, *, /, sqrt).
//
// Split of hover power. A model's hover shaft power P_h at thrust T is taken as induced plus
// profile: P_h = kappa T v_h + P0, v_h = sqrt(T / (2 rho A)), P0 = (sigma Cd0 / 8) rho A (Omega R)^3.
// kappa is whatever makes that equal P_h (MCEVS's InducedPowerFactorComp, citing Govindarajan
// and Sridharan 2020), so every formula below gives exactly P_h at zero speed, whichever model
// (momentum with M, measured table, motor model) supplied P_h.
//
// Level forward flight at airspeed V with the disk tilted forward by alpha (tan alpha = D / W):
//   v_i solves v_i = T / (2 rho A sqrt((V cos a)^2 + (V sin a + v_i)^2))   (Glauert)
//   P = kappa T v_i + P0 (1 + K mu^2) + D V / n,   mu = V cos a / (Omega R),  K = 4.65 (Johnson)
//   D = 0.5 rho V^2 C_D S (frontal area S, drag coefficient C_D: the airframe's flat-plate area
//   f = C_D S; FAST-UAV's DJI M600 case: C_D 0.5 on 0.099 m^2).
// Climb at Vc (momentum theory): v_i = -Vc/2 + sqrt((Vc/2)^2 + v_h^2), P = T (Vc + kappa v_i) + P0.
// Descent: momentum theory fails in the vortex-ring range (-2 < Vc/v_h < 0); power is taken as
// hover power there (conservative), and descents faster than 0.3 v_h are flagged.

#include <cmath>
#include <numbers>

namespace heliodrone {

struct AirframeDrag {
  double frontal_area_m2 = 0.1;   // S: projected area facing the flow
  double drag_coefficient = 0.5;  // C_D on S (FAST-UAV's M600 case)
  double flat_plate_area_m2() const { return frontal_area_m2 * drag_coefficient; }
};

struct RotorProfile {
  double solidity = 0.1344;                 // sigma (the thesis's blade-element value)
  double profile_drag_coefficient = 0.012;  // Cd0 (MCEVS default, citing Johnson 2013)
  double advance_ratio_factor = 4.65;       // K in (1 + K mu^2) (Johnson; Leishman 4.5-4.7, 3 simple BET)
};

// Thrust coefficient C_T = T / (rho A (Omega R)^2) of the thesis's blade-element solution, used
// for the tip speed when a model states no rpm (only the profile share depends on it).
inline constexpr double kHoverThrustCoefficient = 0.0104;

// Profile share P0 / P_h of the hover shaft power of a rotor at C_T kHoverThrustCoefficient with
// figure of merit `figure_of_merit` (P_h = T v_h / M): sqrt(2) M sigma Cd0 / (8 C_T^1.5), the
// same at every thrust (tip speed goes as sqrt(T)). 0.161 at M = 0.6 with the default profile.
inline double hover_profile_share(double figure_of_merit, const RotorProfile& p = {}) {
  return std::sqrt(2.0) * figure_of_merit * p.solidity * p.profile_drag_coefficient /
         (8.0 * std::pow(kHoverThrustCoefficient, 1.5));
}

// Hover induced velocity [m/s]: sqrt(T / (2 rho A)).
template <class T>
T hover_induced_velocity_m_s(const T& thrust_n, const T& disk_area_m2, const T& density_kg_m3) {
  using std::sqrt;
  return sqrt(thrust_n / (2.0 * density_kg_m3 * disk_area_m2));
}

// Induced-velocity ratio v_i / v_h in level flight with a small disk tilt: the positive root of
// x^4 + r^2 x^2 - 1 = 0, r = V / v_h. 0.9396, 0.7862, 0.4859 at r = 0.5, 1, 2.
template <class T>
T level_flight_induced_ratio(const T& speed_ratio) {
  using std::sqrt;
  const T r2 = speed_ratio * speed_ratio;
  return sqrt((sqrt(r2 * r2 + 4.0) - r2) / 2.0);
}

// Glauert induced velocity [m/s] at airspeed V with disk angle of attack `disk_tilt_rad`
// (forward tilt, so the free stream's component V sin a flows down through the disk). Newton
// on the quartic, from the level-flight root; converges in a few steps for a in [0, pi/2].
inline double induced_velocity_m_s(double thrust_n, double disk_area_m2, double density_kg_m3, double airspeed_m_s,
                                   double disk_tilt_rad) {
  const double vh = hover_induced_velocity_m_s(thrust_n, disk_area_m2, density_kg_m3);
  const double vx = airspeed_m_s * std::cos(disk_tilt_rad);
  const double vz = airspeed_m_s * std::sin(disk_tilt_rad);
  // f(v) = v^2 (vx^2 + (vz + v)^2) - vh^4 = 0, increasing for v > 0.
  double v = vh * level_flight_induced_ratio(airspeed_m_s / vh);
  for (int k = 0; k < 50; ++k) {
    const double s = vx * vx + (vz + v) * (vz + v);
    const double f = v * v * s - vh * vh * vh * vh;
    const double df = 2 * v * s + v * v * 2 * (vz + v);
    const double step = f / df;
    v -= step;
    if (v <= 0) v = 1e-9 * vh;
    if (std::abs(step) < 1e-13 * vh) break;
  }
  return v;
}

// Profile power [W] of one rotor at tip speed `tip_speed_m_s` in hover.
template <class T>
T hover_profile_power_w(const T& tip_speed_m_s, const T& disk_area_m2, const T& density_kg_m3, const RotorProfile& p) {
  return p.solidity * p.profile_drag_coefficient / 8.0 * density_kg_m3 * disk_area_m2 * tip_speed_m_s * tip_speed_m_s *
         tip_speed_m_s;
}

// Induced-power factor kappa that makes kappa T v_h + P0 equal the hover power.
template <class T>
T induced_power_factor(const T& hover_power_w, const T& profile_power_w, const T& thrust_n,
                       const T& hover_induced_m_s) {
  return (hover_power_w - profile_power_w) / (thrust_n * hover_induced_m_s);
}

// Airframe drag [N] at airspeed V.
inline double airframe_drag_n(const AirframeDrag& a, double density_kg_m3, double airspeed_m_s) {
  return 0.5 * density_kg_m3 * airspeed_m_s * airspeed_m_s * a.flat_plate_area_m2();
}

struct ForwardFlightPower {
  double thrust_per_rotor_n = 0;                         // sqrt(W^2 + D^2) / n
  double disk_tilt_rad = 0;                              // atan(D / W)
  double induced_w = 0, profile_w = 0, parasitic_w = 0;  // per rotor
  double shaft_power_w = 0;                              // per rotor: the sum
  double induced_velocity_m_s = 0;
  double advance_ratio = 0;
};

// Shaft power per rotor of a drone of weight `weight_n` on `rotors` rotors in level flight at
// `airspeed_m_s`, from its hover figures at the same weight: `hover_shaft_power_w` per rotor
// (any model) and the hover tip speed. Exactly the hover power at zero airspeed.
inline ForwardFlightPower forward_flight_power(double weight_n, int rotors, double disk_area_m2, double density_kg_m3,
                                               double hover_shaft_power_w, double hover_tip_speed_m_s,
                                               double airspeed_m_s, const AirframeDrag& drag,
                                               const RotorProfile& profile) {
  ForwardFlightPower f;
  const double t_hover = weight_n / rotors;
  const double vh = hover_induced_velocity_m_s(t_hover, disk_area_m2, density_kg_m3);
  const double p0 = hover_profile_power_w(hover_tip_speed_m_s, disk_area_m2, density_kg_m3, profile);
  const double kappa = induced_power_factor(hover_shaft_power_w, p0, t_hover, vh);
  const double d = airframe_drag_n(drag, density_kg_m3, airspeed_m_s);
  f.disk_tilt_rad = std::atan2(d, weight_n);
  f.thrust_per_rotor_n = std::sqrt(weight_n * weight_n + d * d) / rotors;
  f.induced_velocity_m_s =
      induced_velocity_m_s(f.thrust_per_rotor_n, disk_area_m2, density_kg_m3, airspeed_m_s, f.disk_tilt_rad);
  f.advance_ratio = airspeed_m_s * std::cos(f.disk_tilt_rad) / hover_tip_speed_m_s;
  f.induced_w = kappa * f.thrust_per_rotor_n * f.induced_velocity_m_s;
  f.profile_w = p0 * (1 + profile.advance_ratio_factor * f.advance_ratio * f.advance_ratio);
  f.parasitic_w = d * airspeed_m_s / rotors;
  f.shaft_power_w = f.induced_w + f.profile_w + f.parasitic_w;
  return f;
}

// Shaft power per rotor in a vertical climb at `climb_rate_m_s` (>= 0), from the hover split.
inline double climb_shaft_power_w(double thrust_n, double disk_area_m2, double density_kg_m3,
                                  double hover_shaft_power_w, double profile_power_w, double climb_rate_m_s) {
  const double vh = hover_induced_velocity_m_s(thrust_n, disk_area_m2, density_kg_m3);
  const double kappa = induced_power_factor(hover_shaft_power_w, profile_power_w, thrust_n, vh);
  const double half = climb_rate_m_s / 2;
  const double vi = -half + std::sqrt(half * half + vh * vh);
  return thrust_n * (climb_rate_m_s + kappa * vi) + profile_power_w;
}

// Shaft power per rotor in a vertical descent at `descent_rate_m_s` (>= 0): hover power (the
// vortex-ring and turbulent-wake states are outside momentum theory; taking hover power there
// is the conservative choice of MCEVS for V_d < 2 v_h, kept here for every rate).
inline double descent_shaft_power_w(double hover_shaft_power_w) { return hover_shaft_power_w; }

// True when a vertical descent at `descent_rate_m_s` enters the vortex-ring range
// (faster than 0.3 v_h, research-physics.md section 4; unverified margin).
inline bool vortex_ring_risk(double descent_rate_m_s, double hover_induced_m_s) {
  return descent_rate_m_s > 0.3 * hover_induced_m_s;
}

// Shaft power equivalence: the hover thrust at which a rotor whose hover power goes as T^1.5
// takes `shaft_power_w`, given it takes `hover_shaft_power_w` at `hover_thrust_n`. Used to ask
// an electrical model (table, motor) for the power at a forward-flight or climb operating point.
inline double equivalent_hover_thrust_n(double hover_thrust_n, double hover_shaft_power_w, double shaft_power_w) {
  return hover_thrust_n * std::pow(shaft_power_w / hover_shaft_power_w, 2.0 / 3.0);
}

}  // namespace heliodrone
