#pragma once
// One rotor's propulsion (motor + propeller at a battery voltage) as seen by the sizing model:
// the electrical operating point at a required thrust. Momentum theory is one model; others
// (manufacturer thrust data, motor Kv/resistance with propeller coefficient tables) implement
// the same interface, so the sizing model and the optimiser don't care which is used.

#include <memory>
#include <optional>
#include <string>

#include "../core/expected.hpp"
#include "constants.hpp"

namespace heliodrone {

struct RotorOperatingPoint {
  double thrust_n = 0;
  double electrical_power_w = 0;  // drawn by one motor (from its ESC)
  double current_a = 0;           // drawn by one motor at the battery voltage
  double rpm = 0;
  double torque_nm = 0;
};

// Where a rotor works: air density and the voltage its ESC is fed with (the pack under load).
struct AirAndSupply {
  double air_density_kg_m3 = 1.225;
  double bus_voltage_v = 0;
};

// What the optimiser needs of one rotor at a thrust: the power it takes from the battery (ESC
// losses counted once, inside the model) with its first and second derivatives in thrust, and
// the current at the bus voltage. Every model's power is strictly increasing in thrust.
struct RotorPower {
  double thrust_n = 0;
  double battery_power_w = 0;    // at the battery terminals, for one rotor
  double dpower_w_per_n = 0;     // d(battery_power_w)/d(thrust_n) > 0
  double d2power_w_per_n2 = 0;   // second derivative
  double battery_current_a = 0;  // battery_power_w / bus voltage
  double motor_current_a = 0;    // through the motor windings (0 when the model does not know)
  double shaft_power_w = 0;      // at the propeller (0 when the model does not know)
  double rpm = 0;                // 0 when unknown
  bool from_table = false;       // true: interpolated in measured data; false: a model
};

// Full-throttle thrust of one rotor and its sensitivities.
struct MaxThrust {
  double thrust_n = 0;
  double dthrust_n_per_v = 0;      // to the bus voltage
  double dthrust_n_per_kg_m3 = 0;  // to the air density
};

class PropulsionModel {
 public:
  virtual ~PropulsionModel() = default;
  // Operating point at `thrust_n` per rotor; an Error when the model cannot give one there
  // (for example thrust beyond the manufacturer's data).
  virtual Expected<RotorOperatingPoint> at_thrust(double thrust_n) const = 0;
  // Thrust of one rotor at full throttle, when the model knows it.
  virtual std::optional<double> max_thrust_n() const = 0;
  // Short name for reports ("momentum", "data").
  virtual std::string name() const = 0;

  // Battery-side power at `thrust_n` per rotor in `where` (see RotorPower). An Error when the
  // model has no answer there (thrust beyond what it can make, non-positive thrust).
  virtual Expected<RotorPower> power_at(double thrust_n, const AirAndSupply& where) const = 0;
  // The same power curve without refusing thrust beyond full throttle (continued smoothly and
  // increasingly: the motor model's curve, a table's end power law): for optimisers, whose
  // thrust-ratio constraint states the limit separately, and for bounds over thrust ranges.
  // Fails only for non-positive thrust or density. Default: power_at (models without a limit).
  virtual Expected<RotorPower> power_curve_at(double thrust_n, const AirAndSupply& where) const {
    return power_at(thrust_n, where);
  }
  // Full-throttle thrust in `where`, when the model knows it.
  virtual std::optional<MaxThrust> max_thrust_at(const AirAndSupply& where) const = 0;
  // True when at_thrust's electrical power is already measured or modelled at the battery side
  // (ESC losses included), so the sizing model must not divide it by the thesis's 0.9 share.
  virtual bool power_includes_esc() const = 0;
};

// Momentum theory with a figure of merit for power, blade-element theory for rpm and torque.
// The motor is taken as lossless beyond the figure of merit, as in the thesis: current = P / V.
class MomentumPropulsion final : public PropulsionModel {
 public:
  MomentumPropulsion(double diameter_m, double pitch_m, double voltage_v, PhysicsConstants constants,
                     std::optional<double> max_thrust_n = std::nullopt);
  Expected<RotorOperatingPoint> at_thrust(double thrust_n) const override;
  std::optional<double> max_thrust_n() const override { return max_thrust_n_; }
  std::string name() const override { return "momentum"; }
  // Thesis semantics: shaft power over M, and the battery side divides by the 0.9 share of the
  // current that reaches the motors (ESC and avionics lumped). Power scales as rho^-1/2; the
  // maximum thrust, when given, as rho (same rpm) and not with voltage.
  Expected<RotorPower> power_at(double thrust_n, const AirAndSupply& where) const override;
  std::optional<MaxThrust> max_thrust_at(const AirAndSupply& where) const override;
  bool power_includes_esc() const override { return false; }

 private:
  double diameter_m_, pitch_m_, voltage_v_;
  PhysicsConstants constants_;
  std::optional<double> max_thrust_n_;
};

}  // namespace heliodrone
