#include "catalog/catalog.hpp"

#include <algorithm>
#include <set>

#include <fmt/format.h>

namespace heliodrone {
namespace {
template <class T>
const T* find_by_id(const std::vector<T>& items, const std::string& id) {
  auto it = std::find_if(items.begin(), items.end(), [&](const T& x) { return x.id == id; });
  return it == items.end() ? nullptr : &*it;
}
}  // namespace

const Motor* Catalog::find_motor(const std::string& id) const { return find_by_id(motors, id); }
const Propeller* Catalog::find_propeller(const std::string& id) const { return find_by_id(propellers, id); }
const Combination* Catalog::find_combination(const std::string& id) const { return find_by_id(combinations, id); }
const Esc* Catalog::find_esc(const std::string& id) const { return find_by_id(escs, id); }

std::vector<BatteryFamily> Catalog::battery_families() const {
  std::set<int> cell_counts;
  for (const auto& b : batteries) cell_counts.insert(b.cells);
  std::vector<BatteryFamily> families;
  for (int cells : cell_counts) {
    std::vector<PackPoint> packs;
    for (const auto& b : batteries) {
      if (b.cells == cells)
        packs.push_back(
            {b.capacity_mAh, b.mass_g, b.max_discharge_c, b.price_usd.value_or(0), b.burst_discharge_c.value_or(0)});
    }
    auto family = fit_battery_family(fmt::format("lipo-{}s", cells), cells, packs,
                                     fmt::format("least-squares fit to {} packs in batteries.csv", packs.size()));
    if (family) families.push_back(*family);
  }
  return families;
}

}  // namespace heliodrone
