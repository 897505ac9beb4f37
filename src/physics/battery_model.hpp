#pragma once
// A battery that behaves like one: a LiPo pack of Ns x Np cells discharged at the power the
// drone asks for, with
//  - open-circuit voltage falling with state of charge (resting volts per cell, the table of
//    ArduPilot's SITL battery, libraries/SITL/SIM_Battery.cpp, research-physics.md section 2),
//  - voltage under load V = OCV(SoC) - R I from the pack's internal resistance R = Ns R_cell / Np,
//  - a usable depth of discharge (stop at SoC = 1 - DoD) and a loaded cut-off voltage per cell,
//    whichever comes first,
//  - optionally, instead of R (never both: that counts rate losses twice), a Peukert-type
//    capacity C_eff = C (C / (I H))^(k - 1) at the mean current I.
// At constant power P the current solves P = (OCV - R I) I:  I = (OCV - sqrt(OCV^2 - 4 R P)) / (2 R),
// which has no answer when P > OCV^2 / (4 R) (reported as infeasible, never NaN).
// The flight time is t = integral over the charge drawn q of dq / I(q), evaluated by Gauss-
// Legendre quadrature in SoC (deterministic, smooth in P), with its exact derivative dt/dP.
//
// The thesis's battery is the special case OcvCurve::kNominal (3.7 V a cell at every charge),
// R = 0, DoD = 1, k = 1: t = C / I with I = P / V_nominal.
//
// Defaults and their sources (research-physics.md section 2):
//  - usable_depth_of_discharge 0.8: FAST-UAV's DoD reference, SizingLab's "80 % use only";
//  - cell_resistance_ohm 0.003: the recommended default there (1-4 mOhm for new high-rate RC
//    LiPo cells); ArduPilot's 12S 44 Ah Callisto model logs 0.024 ohm for the pack (2 mOhm a cell);
//  - cutoff_cell_voltage_v 3.3: a common low-voltage cut-off for loaded LiPo cells (the note
//    gives 3.5 V as unverified; with 3.3 V the DoD is what stops a healthy pack);
//  - peukert_exponent 1.0 (off): LiPo capacity is about rate-independent (Traub 2011; Doerffel
//    and Abu Sharkh 2006), and R already carries the rate loss.

#include <vector>

#include "../core/expected.hpp"

namespace heliodrone {

enum class OcvCurve {
  kNominal,    // the thesis: constant nominal cell voltage
  kLipoTable,  // OCV(SoC) from the table above
};

struct BatteryModel {
  int cells_series = 12;
  int cells_parallel = 1;  // strings in parallel (Np); capacity_ah is the whole pack's
  double capacity_ah = 0;  // rated capacity of the whole pack
  OcvCurve ocv = OcvCurve::kLipoTable;
  double nominal_cell_voltage_v = 3.7;  // kNominal only
  double usable_depth_of_discharge = 0.8;
  double cell_resistance_ohm = 0.003;
  double cutoff_cell_voltage_v = 3.3;
  double peukert_exponent = 1.0;
  double peukert_rated_hours = 1.0;

  double pack_resistance_ohm() const { return cells_series * cell_resistance_ohm / cells_parallel; }
  // The thesis's battery (see the file comment) of `capacity_ah` at `cells` cells.
  static BatteryModel thesis(int cells, double capacity_ah, double depth_of_discharge = 1.0);
};

// Resting voltage of one LiPo cell at state of charge `soc` in [0, 1] (table, linear between
// rows; below 7.7 % the last segment continues). dV/dSoC in `slope` when given.
double lipo_cell_ocv_v(double soc, double* slope = nullptr);

// Open-circuit pack voltage at `soc`.
double pack_ocv_v(const BatteryModel& b, double soc);

// Current [A] the pack delivers to supply `power_w` at `soc`; an Error (kInfeasible) when the
// power is above OCV^2 / (4 R). Loaded terminal voltage in `loaded_v` when given.
Expected<double> pack_current_a(const BatteryModel& b, double soc, double power_w, double* loaded_v = nullptr);

struct Discharge {
  double time_s = 0;           // until the DoD or the cut-off voltage
  double dtime_s_per_w = 0;    // exact derivative of time_s in the power
  double charge_ah = 0;        // drawn
  double energy_wh = 0;        // delivered at the terminals (P t)
  double start_voltage_v = 0;  // loaded, full pack
  double end_voltage_v = 0;    // loaded, at the stop
  double end_soc = 0;
  double peak_current_a = 0;        // at the stop (lowest voltage, highest current)
  bool stopped_by_voltage = false;  // the cut-off came before the DoD
  // Exact derivatives in the power (the optimiser's leaf NLP differentiates through them): the
  // loaded voltage at the stop is the cut-off when that stops the flight (derivative 0), else
  // OCV(1 - DoD) - R I; the peak current is P / end_voltage_v.
  double dend_voltage_v_per_w = 0;
  double dpeak_current_a_per_w = 0;
};

// Constant-power discharge of `b` at `power_w` (all rotors + avionics + payload electronics).
// Fails (kInvalidInput) on a non-positive power or capacity; (kInfeasible) when the pack cannot
// deliver the power even when full.
Expected<Discharge> constant_power_discharge(const BatteryModel& b, double power_w);

// Upper bound of the energy [Wh] the pack can deliver at any power: the charge of the usable
// depth of discharge at the mean open-circuit voltage over it (no resistive loss, no cut-off).
// So constant_power_discharge(b, P).time_s <= 3600 bound / P for every P: a relaxation may use
// t <= E / P, the thesis's closed form with the mean OCV as the voltage. Infinite with a Peukert
// exponent other than 1 (its factor grows without limit at low current).
double usable_energy_upper_bound_wh(const BatteryModel& b);

// Mean open-circuit pack voltage over the usable depth of discharge (the nominal voltage for
// OcvCurve::kNominal): usable_energy_upper_bound_wh = capacity x DoD x this.
double mean_usable_ocv_v(const BatteryModel& b);

// Upper bound of the loaded pack voltage at the end of any constant-power discharge:
// max(cut-off, OCV(1 - DoD)) a cell (the stop is either at the cut-off or at the DoD, where the
// loaded voltage is below the OCV), with a relative hair for the cut-off's bisection; the
// nominal voltage for kNominal. Full-throttle thrust at the end of a flight is at most the
// thrust at this voltage: node relaxations use it.
double end_voltage_upper_bound_v(const BatteryModel& b);

// One leg of a mission: a power for a duration (hover, cruise, climb, descent).
struct PowerLeg {
  double power_w = 0;
  double duration_s = 0;
};

struct MissionDischarge {
  double end_soc = 0;
  double charge_ah = 0;
  double energy_wh = 0;
  double min_loaded_voltage_v = 0;
  double peak_current_a = 0;
  bool within_depth_of_discharge = true;  // never below SoC 1 - DoD
  bool above_cutoff = true;               // loaded voltage never below the cut-off
};

// Flies the legs in order from `start_soc`, integrating the state of charge (RK4 steps of at
// most 5 s). Fails like pack_current_a when a leg's power cannot be delivered.
Expected<MissionDischarge> discharge_legs(const BatteryModel& b, const std::vector<PowerLeg>& legs,
                                          double start_soc = 1.0);

}  // namespace heliodrone
