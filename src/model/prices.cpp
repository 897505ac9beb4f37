#include "model/prices.hpp"

#include <fmt/format.h>

namespace heliodrone {

Price motor_price_by_mass(double mass_g, const PriceRules& r) {
  return {r.motor_usd_per_g * mass_g, true,
          fmt::format("estimated: {:.0f} g x {:.4g} USD/g", mass_g, r.motor_usd_per_g)};
}

Price propeller_price_by_diameter(double diameter_in, const PriceRules& r) {
  return {r.propeller_usd_per_in * diameter_in, true,
          fmt::format("estimated: {:.3g} in x {:.4g} USD/in", diameter_in, r.propeller_usd_per_in)};
}

Price motor_price(const Motor& m, const PriceRules& r) {
  if (m.price_usd) return {*m.price_usd, false, "catalogue"};
  return motor_price_by_mass(m.mass_g, r);
}

Price propeller_price(const Propeller& p, const PriceRules& r) {
  if (p.price_usd) return {*p.price_usd, false, "catalogue"};
  return propeller_price_by_diameter(p.diameter_in, r);
}

Price esc_price(const Esc& e, const PriceRules& r) {
  if (e.price_usd) return {*e.price_usd, false, "catalogue"};
  return {r.esc_usd, true, fmt::format("estimated: {:.4g} USD per ESC", r.esc_usd)};
}

Price battery_price_per_mAh(const BatteryFamily& f, const PriceRules& r) {
  if (f.price_usd_per_mAh > 0) return {f.price_usd_per_mAh, false, "catalogue packs"};
  return {r.battery_usd_per_mAh, true, fmt::format("estimated: {:.4g} USD/mAh", r.battery_usd_per_mAh)};
}

}  // namespace heliodrone
