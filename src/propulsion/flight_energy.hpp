#pragma once
// Battery power and energy of the parts of a mission beyond a calm hover, for any propulsion
// model: level legs at a ground speed in a steady wind, hover in wind, vertical climb and
// descent, take-off to a height with its peak currents against the motor's, ESC's and battery's
// ratings, and the gust margin (physics/forward_flight.hpp has the rotor physics).
//
// How a model's battery-side power is found off hover: the rotor's shaft power in the new
// state (forward_flight.hpp) is turned into the hover thrust at which the rotor takes that
// shaft power (P ~ T^1.5), and the model is asked for its battery power there. So the
// measured table or the motor model's losses apply as they do in hover, and zero airspeed or
// zero climb rate gives back the hover power exactly. The hover shaft power is the model's own
// when it knows it (momentum, motor model, a table with a motor model beside it), else 80 % of
// the battery-side power (a stated assumption: motor x ESC efficiency at hover).
//
// Hook for the flight-path model (src/fieldsim, not changed here): each leg of the path is
// a LevelLeg (distance, ground speed, wind) and each take-off or landing a climb or descent of
// the hover height; the energy of the day is the sum of leg_energy() values and the battery
// state follows discharge_legs() (physics/battery_model.hpp) on the legs' powers and durations.

#include <optional>

#include "../core/expected.hpp"
#include "../physics/forward_flight.hpp"
#include "../physics/propulsion.hpp"

namespace heliodrone {

// Shaft over battery-side power when a model does not know its own (motor x ESC efficiency at
// hover; the stated assumption of the file comment).
inline constexpr double kAssumedDriveEfficiency = 0.8;

struct FlightDrone {
  double mass_kg = 0;  // all-up mass on this leg
  int rotors = 4;
  double diameter_m = 0;  // propeller
};

struct FlightConditions {
  AirAndSupply where;                // air density and bus voltage
  double avionics_w = 0;             // flight controller, radios, GNSS, computers
  double payload_electronics_w = 0;  // what the payload draws from the drone's battery
  AirframeDrag drag;
  RotorProfile profile;
  double gravity_m_s2 = 9.81;
};

struct LegEnergy {
  double duration_s = 0;
  double battery_power_w = 0;  // all rotors + avionics + payload electronics
  double energy_j = 0;
  double thrust_per_rotor_n = 0;         // aerodynamic thrust in this state
  double equivalent_hover_thrust_n = 0;  // where the propulsion model was asked
  double airspeed_m_s = 0;
};

// A straight level leg over the ground with a steady wind (tailwind along the track positive,
// crosswind sideways): airspeed is |V_ground - V_wind|.
struct LevelLeg {
  double distance_m = 0;
  double ground_speed_m_s = 3.0;
  double tailwind_m_s = 0;
  double crosswind_m_s = 0;
};

// Battery power of all rotors at airspeed `airspeed_m_s` in level flight (airspeed 0: hover).
Expected<LegEnergy> level_flight_power(const PropulsionModel& propulsion, const FlightDrone& drone,
                                       const FlightConditions& conditions, double airspeed_m_s);
Expected<LegEnergy> level_leg_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                     const FlightConditions& conditions, const LevelLeg& leg);
// Holding a position for `duration_s` in a steady wind of `wind_m_s` (forward flight at that airspeed).
Expected<LegEnergy> hover_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                 const FlightConditions& conditions, double duration_s, double wind_m_s = 0);
// Vertical climb of `height_m` at `climb_rate_m_s` > 0.
Expected<LegEnergy> climb_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                 const FlightConditions& conditions, double height_m, double climb_rate_m_s);
// Vertical descent of `height_m` at `descent_rate_m_s` > 0 (hover power; see forward_flight.hpp).
Expected<LegEnergy> descent_energy(const PropulsionModel& propulsion, const FlightDrone& drone,
                                   const FlightConditions& conditions, double height_m, double descent_rate_m_s);

struct TakeoffRatings {
  std::optional<double> motor_peak_current_a;   // per motor
  std::optional<double> esc_peak_current_a;     // per ESC (burst, else continuous)
  std::optional<double> battery_max_current_a;  // C-rating x capacity
};

struct TakeoffCheck {
  LegEnergy climb;                      // the steady climb to the height
  double accel_thrust_per_rotor_n = 0;  // thrust to accelerate upward at the given rate
  double peak_battery_power_w = 0;
  double peak_battery_current_a = 0;  // at the bus voltage
  double peak_motor_current_a = 0;    // per motor (0 when the model does not know)
  double energy_j = 0;                // acceleration (short) + climb
  bool thrust_ok = true;              // the acceleration thrust is within full-throttle thrust
  bool motor_ok = true, esc_ok = true, battery_ok = true;
};

// Take-off: accelerate upward at `accel_m_s2` to `climb_rate_m_s`, then climb to `height_m`.
// Peak currents are at the acceleration thrust m (g + a) / n; the ratings absent are not checked.
Expected<TakeoffCheck> takeoff_check(const PropulsionModel& propulsion, const FlightDrone& drone,
                                     const FlightConditions& conditions, double height_m, double climb_rate_m_s,
                                     double accel_m_s2, const TakeoffRatings& ratings);

struct GustMargin {
  double required_thrust_n = 0;   // all rotors: sqrt(W^2 + D(V_wind + G)^2)
  double available_thrust_n = 0;  // all rotors at full throttle in `conditions.where`
  double ratio = 0;               // available / required
};

// The flight-path model's legs (src/fieldsim, [path] energy = "legs") as multiples of the hover
// power, for a drone known by its hover power alone: `hover_battery_w` of all rotors at
// `mass_kg`, of which `drive_efficiency` reaches the shafts; the rotors' tip speed from
// kHoverThrustCoefficient. cruise: level flight at `speed_m_s` in still air (forward_flight_power);
// climb: a vertical climb at `climb_rate_m_s` (climb_shaft_power_w); descents are at hover power
// (descent_shaft_power_w). Shaft-power ratios stand for battery-power ratios (the drive's
// efficiency taken as at hover: exact for the momentum model, whose power goes as T^1.5). Both
// are 1 at zero speed and zero rate.
struct LegPowerFactors {
  double cruise = 1, climb = 1;
};
Expected<LegPowerFactors> leg_power_factors(double mass_kg, int rotors, double diameter_m, double density_kg_m3,
                                            double hover_battery_w, double drive_efficiency, const AirframeDrag& drag,
                                            double speed_m_s, double climb_rate_m_s, const RotorProfile& profile = {},
                                            double gravity_m_s2 = 9.81);

// Thrust reserve to hold position in a steady wind plus a gust of `gust_m_s`. Fails when the
// model does not know its full-throttle thrust.
Expected<GustMargin> gust_margin(const PropulsionModel& propulsion, const FlightDrone& drone,
                                 const FlightConditions& conditions, double wind_m_s, double gust_m_s);

}  // namespace heliodrone
