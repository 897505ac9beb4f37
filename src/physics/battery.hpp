#pragma once
// Battery models: a family of LiPo packs of one cell count whose mass is a straight line in
// capacity (fitted to catalogue packs, or the thesis's 12S line), with a C-rating.

#include <optional>
#include <string>
#include <vector>

#include "../core/expected.hpp"
#include "constants.hpp"

namespace heliodrone {

struct BatteryFamily {
  std::string name;
  int cells = 12;
  double intercept_g = 0;                   // pack mass at zero capacity
  double slope_g_per_mAh = 0;               // added mass per mAh
  double max_discharge_c = 25;              // continuous C-rating
  std::optional<double> burst_discharge_c;  // the lowest burst C-rating of its packs, when every pack states one
  double price_usd_per_mAh = 0;             // 0 when unknown
  double min_capacity_mAh = 0;              // range of the packs the line was fitted to (0: unbounded)
  double max_capacity_mAh = 0;
  std::string source;

  double mass_g(double capacity_mAh) const { return intercept_g + slope_g_per_mAh * capacity_mAh; }
};

// The line implied by the thesis's tables for 12S (44.4 V): mass_g = 1256.4 + 0.2183 capacity_mAh.
// The thesis gives no C-rating; 25 C is typical of 12S heavy-lift packs (a default to override).
BatteryFamily thesis_12s_family();

// One pack, as needed to fit a family.
struct PackPoint {
  double capacity_mAh = 0;
  double mass_g = 0;
  double max_discharge_c = 0;
  double price_usd = 0;          // 0 when unknown
  double burst_discharge_c = 0;  // 0 when not stated
};

// Least-squares line of mass against capacity. Fails with fewer than two packs of distinct
// capacity, or a line whose slope is not positive. The C-rating of the family is the lowest
// of its packs (so the C check is never optimistic); price per mAh is the mean over packs
// with a price.
Expected<BatteryFamily> fit_battery_family(const std::string& name, int cells, const std::vector<PackPoint>& packs,
                                           const std::string& source);

// Nominal pack voltage.
inline double pack_voltage_v(int cells, const PhysicsConstants& c) { return cells * c.cell_voltage_nominal_v; }

}  // namespace heliodrone
