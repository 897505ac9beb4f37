#include "physics/battery.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

namespace heliodrone {

BatteryFamily thesis_12s_family() {
  BatteryFamily f;
  f.name = "thesis-12s";
  f.cells = 12;
  f.intercept_g = 1256.4;
  f.slope_g_per_mAh = 0.2183;
  f.max_discharge_c = 25;
  f.source = "thesis Table 4.4 (implied mass line, 12S 44.4 V)";
  return f;
}

Expected<BatteryFamily> fit_battery_family(const std::string& name, int cells, const std::vector<PackPoint>& packs,
                                           const std::string& source) {
  const double n = static_cast<double>(packs.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  double c_min = std::numeric_limits<double>::infinity();
  double burst_min = std::numeric_limits<double>::infinity();  // 0 once a pack states none
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  double price_sum = 0;
  int priced = 0;
  for (const auto& p : packs) {
    sx += p.capacity_mAh;
    sy += p.mass_g;
    sxx += p.capacity_mAh * p.capacity_mAh;
    sxy += p.capacity_mAh * p.mass_g;
    c_min = std::min(c_min, p.max_discharge_c);
    burst_min = p.burst_discharge_c > 0 ? std::min(burst_min, p.burst_discharge_c) : 0.0;
    lo = std::min(lo, p.capacity_mAh);
    hi = std::max(hi, p.capacity_mAh);
    if (p.price_usd > 0) {
      price_sum += p.price_usd / p.capacity_mAh;
      ++priced;
    }
  }
  const double denom = n * sxx - sx * sx;
  if (packs.size() < 2 || !(denom > 1e-9 * std::max(1.0, sxx))) {
    return Error{
        ErrorCode::kInvalidInput,
        fmt::format("battery family {} needs at least two packs of different capacity, has {}", name, packs.size()),
        {}};
  }
  BatteryFamily f;
  f.name = name;
  f.cells = cells;
  f.slope_g_per_mAh = (n * sxy - sx * sy) / denom;
  f.intercept_g = (sy - f.slope_g_per_mAh * sx) / n;
  if (!(f.slope_g_per_mAh > 0)) {
    return Error{
        ErrorCode::kInvalidInput,
        fmt::format("battery family {}: fitted mass does not grow with capacity (slope {})", name, f.slope_g_per_mAh),
        {}};
  }
  f.max_discharge_c = c_min;
  if (burst_min > 0) f.burst_discharge_c = std::max(burst_min, c_min);
  f.price_usd_per_mAh = priced ? price_sum / priced : 0.0;
  f.min_capacity_mAh = lo;
  f.max_capacity_mAh = hi;
  f.source = source;
  return f;
}

}  // namespace heliodrone
