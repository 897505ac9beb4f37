#pragma once
// Fitting the "motor" propulsion model (motor_propulsion.hpp) on measured data: the catalogue's
// thrust tables (thrust, supply power, rpm at throttle steps) and, optionally, measured
// propeller coefficients without a motor (the APC PER3 static rows).
//
// What is fitted, in order (all linear least squares, so a fit takes milliseconds and the
// validation can refit once per left-out combination):
//  1. Thrust coefficient per propeller class (maker and blade count): Ct = c0 + c1 beta + c2 L,
//     beta = pitch / diameter, L = ln(D / 0.6 m), on each table's median Ct = T/(rho n^2 D^4)
//     (tables with rpm). A propeller with tables of its own keeps its own median Ct.
//  2. Power coefficient per class, Cp = c0 + c1 beta + c2 L + c3 L^2, together with one loss law
//     for the motors whose resistance or no-load current the catalogue does not state, from
//       eta_esc P_table = Cp rho n^3 D^5 + Kt I0(omega) omega + R I^2,
//     with Kt I0(omega) = (f0 + f1 omega) m_motor and R = r Kt^2 / m_motor (friction torque
//     growing with mass, resistance with Kt^2 over mass, the scaling of FAST-UAV's motor laws).
//     Terms a class has too little spread for are left out (intercept only, then beta, ...).
//  3. Calibration: the log residual ln(P_table / P_model) on the hover band is split into a
//     motor effect and a propeller effect (alternating means, shrunk toward 0), so a pair whose
//     motor or propeller has other tables inherits what those tables say about it. A pair whose
//     motor and propeller have no table gets factor 1.
// Only the hover band (30-80 % of each table's maximum thrust) enters steps 2-3: that is where
// the model is used and scored. The bench air density is taken as 1.225 kg/m^3 (the tables do
// not state it) and the ESC efficiency as 0.95 (research-physics.md section 2); both are options.

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "motor_propulsion.hpp"

namespace heliodrone {

// c0 + c1 beta + c2 L + c3 L^2 with L = ln(D / 0.6 m); unused terms are 0.
struct CoefficientLaw {
  std::array<double, 4> c{};
  double diameter_min_m = 0, diameter_max_m = 0;  // range of the data it was fitted on
  int samples = 0;
  double at(double pitch_over_diameter, double diameter_m) const;
};

// "T-Motor 2-blade", "KDE Direct 3-blade", "APC 2-blade" (the fitted unit).
std::string propeller_class(const Propeller& p);
// The class every propeller of a blade count falls back to: "any 2-blade".
std::string pooled_propeller_class(int blades);

struct MotorLossLaw {
  double friction_nm_per_kg = 0;            // f0: Kt I0 = f0 m at zero speed
  double friction_nm_s_per_kg = 0;          // f1: growth of Kt I0 with omega, per kg
  double resistance_ohm_kg_a2_per_nm2 = 0;  // r: R = r Kt^2 / m
};

// Measured shaft-side coefficients of a propeller at one speed (no motor in the loop).
struct PropellerSample {
  std::string propeller_id;
  std::string propeller_class;
  int blades = 2;
  double diameter_m = 0;
  double pitch_m = 0;
  double rpm = 0;
  double ct = 0;
  double cp = 0;
};

struct PropulsionFitOptions {
  double bench_density_kg_m3 = 1.225;
  double esc_efficiency = 0.95;
  double hover_band_min = 0.3;  // share of each table's maximum thrust
  double hover_band_max = 0.8;
  double effect_shrinkage = 0.05;  // in units of one table's weight
  std::set<std::string> exclude_combinations;
  std::set<std::string> exclude_motors;      // every table of these motors is left out
  std::set<std::string> exclude_propellers;  // every table of these propellers is left out
};

struct PropulsionFit {
  PropulsionFitOptions options;
  std::map<std::string, CoefficientLaw> ct_law, cp_law;  // by class, pooled classes included
  std::map<std::string, double> propeller_ct;            // measured median Ct of a propeller
  MotorLossLaw loss;
  std::map<std::string, double> motor_effect, propeller_effect;  // ln of the power factor
  int combinations = 0;                                          // tables used
  int points = 0;                                                // hover-band points used

  // Motor constants: the catalogue's resistance and no-load current when it states them, the
  // loss law otherwise. Fails for a motor without Kv or mass.
  Expected<MotorConstants> motor_constants(const Motor& motor) const;
  // The model of `motor` with `propeller` (with or without a table). Fails when the propeller
  // has no diameter or pitch, or the laws give a non-positive coefficient there.
  Expected<MotorPropellerModel> model_for(const Motor& motor, const Propeller& propeller) const;
};

// Fits on every combination of `catalog` not excluded, plus `shaft_samples`. Fails when a
// class or the loss law cannot be fitted (too few tables).
Expected<PropulsionFit> fit_propulsion(const Catalog& catalog, const std::vector<PropellerSample>& shaft_samples,
                                       const PropulsionFitOptions& options);

}  // namespace heliodrone
