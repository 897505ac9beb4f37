#pragma once
// The component catalogue: motors, propellers, motor+propeller+voltage combinations with the
// manufacturer's thrust data, LiPo packs and ESCs. Plain data; loading is in catalog_io.hpp.
// Units are in the member names. Unknown optional values are std::nullopt, never -1.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <heliodrone/export.hpp>

#include "../physics/battery.hpp"

namespace heliodrone {

struct HELIODRONE_EXPORT Motor {
  std::string id;     // unique in the catalogue, e.g. "tmotor-u13ii-kv130"
  std::string maker;  // "T-Motor", "KDE Direct"
  std::string model;  // maker's name
  double kv_rpm_per_v = 0;
  double mass_g = 0;
  int min_cells = 0;  // LiPo cell range the maker allows
  int max_cells = 0;
  std::optional<double> max_current_a;  // peak / max continuous current the maker states
  std::optional<double> max_power_w;
  std::optional<double> resistance_ohm;  // winding resistance
  std::optional<double> no_load_current_a;
  std::optional<double> price_usd;
  std::string source;
};

struct HELIODRONE_EXPORT Propeller {
  std::string id;
  std::string maker;
  std::string model;
  double diameter_in = 0;
  double pitch_in = 0;
  int blades = 2;
  std::optional<double> mass_g;
  std::optional<double> max_rpm;
  std::optional<double> price_usd;  // one propeller
  std::string source;
};

// One throttle step of a manufacturer thrust test.
struct HELIODRONE_EXPORT ThrustPoint {
  double throttle_pct = 0;
  double thrust_g = 0;
  double power_w = 0;               // electrical input power
  std::optional<double> current_a;  // when the maker gives it (else power / voltage)
  std::optional<double> rpm;
  std::optional<double> torque_nm;
};

// A motor with a propeller at a test voltage, with its thrust data sorted by throttle.
struct HELIODRONE_EXPORT Combination {
  std::string id;
  std::string motor_id;
  std::string propeller_id;
  double voltage_v = 0;
  int cells = 0;
  double max_thrust_g = 0;  // at full throttle
  std::vector<ThrustPoint> points;
  std::string source;
};

struct HELIODRONE_EXPORT BatteryPack {
  std::string id;
  std::string maker;
  std::string model;
  int cells = 0;
  double capacity_mAh = 0;
  double mass_g = 0;
  double max_discharge_c = 0;  // continuous
  std::optional<double> burst_discharge_c;
  std::optional<double> price_usd;
  std::string source;
};

struct HELIODRONE_EXPORT Esc {
  std::string id;
  std::string maker;
  std::string model;
  double max_current_a = 0;  // continuous
  std::optional<double> burst_current_a;
  int min_cells = 0;
  int max_cells = 0;
  double mass_g = 0;
  std::optional<double> price_usd;
  std::string source;
};

struct HELIODRONE_EXPORT Catalog {
  std::string directory;  // where it was loaded from ("" when built in memory)
  std::vector<Motor> motors;
  std::vector<Propeller> propellers;
  std::vector<Combination> combinations;
  std::vector<BatteryPack> batteries;
  std::vector<Esc> escs;

  const Motor* find_motor(const std::string& id) const;
  const Propeller* find_propeller(const std::string& id) const;
  const Combination* find_combination(const std::string& id) const;
  const Esc* find_esc(const std::string& id) const;

  // Battery families fitted per cell count to the packs (mass line in capacity), named
  // "lipo-<cells>s"; only cell counts with at least two packs of different capacity.
  std::vector<BatteryFamily> battery_families() const;
};

}  // namespace heliodrone
