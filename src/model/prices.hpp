#pragma once
// The price model, one for the optimiser and the coupled job: a part's catalogue price where the
// catalogue has one, else the formulation's price rule ([prices]). The default rules are
// estimates fitted to the thesis's Table 4.8 parts (350 USD for its 772 g motor, 622 USD for four
// 28 in propellers, about 800 USD for a 29 000 mAh 12S pack); ESC, frame and device prices are
// assumptions. Every estimated price says so (Price::estimated, Price::basis), and reports list
// which parts of a design are estimated.

#include <string>

#include "../catalog/catalog.hpp"
#include "../physics/battery.hpp"

namespace heliodrone {

struct PriceRules {
  double motor_usd_per_g = 350.0 / 772;          // a motor without a catalogue price, by its mass
  double motor_usd = 350;                        // a motor of unknown mass (a fixed-mass build)
  double propeller_usd_per_in = 622.0 / 4 / 28;  // one propeller without a price, by its diameter
  double esc_usd = 50;                           // an ESC without a price
  double battery_usd_per_mAh = 800.0 / 29000;    // a battery family without pack prices
  double frame_usd = 80;                         // frame, flight controller, cabling
  double device_usd = 1500;                      // one cleaning device (no figure in the thesis)
  double station_usd = 5000;                     // one station inside the field (an assumption)
  bool operator==(const PriceRules&) const = default;
};

struct Price {
  double usd = 0;
  bool estimated = false;  // from a rule, not the catalogue
  std::string basis;       // "catalogue" or the rule, e.g. "estimated: 188 g x 0.453 USD/g"
};

Price motor_price(const Motor& m, const PriceRules& r);
Price propeller_price(const Propeller& p, const PriceRules& r);
Price esc_price(const Esc& e, const PriceRules& r);
// Per mAh: the family's pack prices (mean over packs with a price) or the rule.
Price battery_price_per_mAh(const BatteryFamily& f, const PriceRules& r);
// Motor or propeller of a given mass or diameter without a catalogue entry (fixed-mass drones).
Price motor_price_by_mass(double mass_g, const PriceRules& r);
Price propeller_price_by_diameter(double diameter_in, const PriceRules& r);

}  // namespace heliodrone
