#include "formulation/reference.hpp"

#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "model/constraints.hpp"
#include "model/objectives.hpp"

namespace heliodrone {
namespace {

constexpr double kBig = 1e308;
const std::optional<Range> kNone;
Range nonneg() { return Range::non_negative(); }
Range pos() { return Range::positive(); }
Range lo_open(double a, double b) { return Range::left_open(a, b); }
Range closed(double a, double b) { return Range::closed(a, b); }

std::vector<KeyDoc> make_table() {
  std::vector<KeyDoc> k = {
      // [formulation]
      {"formulation", "table", "", "", kNone, "what the file is: its name, a description, and the catalogue it uses"},
      {"formulation.name", "string", "", "the file's stem", kNone, "name in reports"},
      {"formulation.description", "string", "", "\"\"", kNone, "one line for reports"},
      {"formulation.catalog", "string", "", "../catalog", kNone,
       "catalogue folder, relative to the formulation's folder; the default is the catalog/ folder beside "
       "formulations/ (the shipped catalogue); `--catalog DIR` replaces it; the folder used is echoed in the output"},

      // [physics]
      {"physics", "table", "", "", kNone,
       "constants of the sizing model (docs/model.md section 1); each default is the thesis's"},
      {"physics.air_density_kg_m3", "number", "kg/m^3", "1.225", lo_open(0, 10),
       "air density (sea-level standard); full-throttle thrust of catalogue combinations scales with it"},
      {"physics.altitude_m", "number", "m", "", Range{-500, 11000, false, true},
       "site pressure altitude: the air density from the ISA standard atmosphere (physics/atmosphere.hpp), in place of "
       "air_density_kg_m3"},
      {"physics.temperature_c", "number", "deg C", "the ISA temperature at altitude_m", closed(-60, 60),
       "site air temperature (with altitude_m: ISA pressure, this temperature)"},
      {"physics.gravity_m_s2", "number", "m/s^2", "9.81", lo_open(0, 30), "gravity"},
      {"physics.lift_curve_slope_per_rad", "number", "1/rad", "5.7", lo_open(0, 10),
       "blade lift-curve slope (blade-element rpm)"},
      {"physics.figure_of_merit", "number", "", "0.6", lo_open(0, 1),
       "rotor figure of merit: ideal induced power over shaft power"},
      {"physics.solidity", "number", "", "0.1344", lo_open(0, 1),
       "rotor solidity (reproduces the thesis's rpm column)"},
      {"physics.torque_coefficient", "string", "", "\"thesis-table\"", kNone,
       "\"thesis-table\" (C_Q = C_T^1.5, matches the thesis's torque column) or \"thesis-text\" (C_T^1.5 / sqrt 2)"},
      {"physics.cell_voltage_nominal_v", "number", "V", "3.7", lo_open(0, 5),
       "LiPo cell nominal voltage (pack voltage = cells x this)"},
      {"physics.cell_voltage_max_v", "number", "V", "4.2", lo_open(0, 5), "full cell voltage"},
      {"physics.cell_voltage_min_v", "number", "V", "3.2", lo_open(0, 5), "empty cell voltage"},
      {"physics.motor_current_share", "number", "", "0.9", lo_open(0, 1),
       "share of the battery current that reaches the motors (ESC and avionics take the rest)"},
      {"physics.depth_of_discharge", "number", "", "1, 0.8 with [design.batteries] model = \"lipo\"", lo_open(0, 1),
       "usable share of the battery's capacity (the thesis discharges fully; 0.8 for a LiPo pack: FAST-UAV's DoD "
       "reference, SizingLab); or set in [battery]"},
      {"physics.propulsion", "string", "", "\"data\" (with a [design])", kNone,
       "the design optimiser's propulsion model: \"thesis\" (\"momentum\": momentum theory with the figure of merit, "
       "battery-side power / motor_current_share, the catalogue's full-throttle thrust), \"data\" (each combination's "
       "measured thrust table: battery-side power at the hover thrust, the ESC in it; the fitted motor model outside "
       "the table and for pairs without one, full-throttle thrust moved with the pack voltage by it) or \"motor\" (the "
       "motor model fitted on the catalogue's tables alone: Kv, resistance, no-load current, propeller-class Ct and "
       "Cp, "
       "ESC efficiency once). Given, it also supersedes [drone] propulsion for the [sweep] (thesis or data); "
       "without a [design] the sweep keeps [drone] propulsion"},
      {"physics.bench_air_density_kg_m3", "number", "kg/m^3", "1.225", lo_open(0, 10),
       "air density the catalogue's thrust tables were measured in (they do not state it): full-throttle thrust scales "
       "with air density over this, and a table's power at a thrust as (rho / rho0) P0(T rho0 / rho)"},
      {"physics.esc_efficiency", "number", "", "0.95", lo_open(0, 1),
       "the motor model's ESC efficiency (FAST-UAV's DJI M600 case), counted once; the motor model is fitted with it "
       "(with [physics] propulsion or a [design])"},
      {"physics.max_duty", "number", "", "1", lo_open(0, 1),
       "the motor model's full-throttle duty: share of the pack voltage the ESC delivers (with [physics] propulsion or "
       "a [design])"},
      {"physics.recharge_rate_c", "number", "C", "1", lo_open(0, 20),
       "battery recharge rate (1 C: a full charge in an hour)"},

      // [limits]
      {"limits", "table", "", "", kNone,
       "formulation-wide limits of the design card's two rules: the [sweep]'s checks, and the defaults of "
       "[design.constraints] thrust_to_weight and battery_current"},
      {"limits.min_thrust_to_weight", "number", "ratio", "2", closed(1, 10),
       "full-throttle thrust of one rotor over its share of the weight"},
      {"limits.min_battery_current_margin", "number", "ratio", "1.5", closed(1, 10),
       "pack maximum current (C-rating x capacity) over the drawn current"},

      // [prices]
      {"prices", "table", "", "", kNone,
       "price rules for parts without a catalogue price (one price model for the optimiser and the coupled job); "
       "defaults are estimates fitted to the thesis's Table 4.8 parts, and every estimated part is named in the "
       "output"},
      {"prices.motor_usd_per_g", "number", "USD/g", "0.4533678756476684", nonneg(),
       "a catalogue motor without a price, by its mass (350 USD for the thesis's 772 g motor)"},
      {"prices.motor_usd", "number", "USD", "350", nonneg(), "a motor of unknown mass (a fixed-mass build)"},
      {"prices.propeller_usd_per_in", "number", "USD/in", "5.553571428571429", nonneg(),
       "a propeller without a price, by diameter (622 USD for four 28 in propellers)"},
      {"prices.esc_usd", "number", "USD", "50", nonneg(), "an ESC without a price (an assumption)"},
      {"prices.battery_usd_per_mAh", "number", "USD/mAh", "0.027586206896551724", nonneg(),
       "a battery family without pack prices (about 800 USD for 29 000 mAh at 12S)"},
      {"prices.frame_usd", "number", "USD", "80", nonneg(), "frame, flight controller and cabling (an assumption)"},
      {"prices.device_usd", "number", "USD", "1500", nonneg(), "one cleaning device, for fleet costs (an assumption)"},
      {"prices.station_usd", "number", "USD", "5000", nonneg(),
       "one station inside the field (water tank, chargers), for fleet costs; the central one is not priced (an "
       "assumption)"},

      // [drone], [battery]: the fixed-mass drone of the sweep and of [coupled] sizing = "sweep"
      {"drone", "table", "", "", kNone, "the fixed-mass drone of [sweep] (and of [coupled] sizing = \"sweep\")"},
      {"drone.rotors", "integer", "", "4", kNone, "rotors, 3..16"},
      {"drone.mass_without_battery_g", "number", "g", "5863", lo_open(0, 1e6),
       "everything but battery and payload (the thesis's reference build); or a build-up in [drone.parts] and "
       "[drone.frame]"},
      {"drone.payload_g", "number", "g", "", closed(0, 1e6), "one lumped payload, in place of device_g and water_g"},
      {"drone.device_g", "number", "g", "2000", closed(0, 1e6), "one cleaning device"},
      {"drone.water_g", "number", "g", "1000", closed(0, 1e6), "its water"},
      {"drone.propulsion", "string", "", "\"momentum\"", kNone,
       "the sweep's propulsion: \"momentum\" (momentum theory with the figure of merit) or \"data\" (a catalogue "
       "combination's thrust table); [physics] propulsion supersedes it when given"},
      {"drone.parts", "table", "", "", kNone, "per-rotor parts of a mass build-up: catalogue ids or grams"},
      {"drone.parts.motor", "string", "", "", kNone, "motor catalogue id (or motor_g)"},
      {"drone.parts.motor_g", "number", "g", "", closed(0, 1e6), "motor mass"},
      {"drone.parts.propeller", "string", "", "", kNone, "propeller catalogue id (or propeller_g)"},
      {"drone.parts.propeller_g", "number", "g", "", closed(0, 1e6), "propeller mass"},
      {"drone.parts.esc", "string", "", "", kNone, "ESC catalogue id (or esc_g)"},
      {"drone.parts.esc_g", "number", "g", "", closed(0, 1e6), "ESC mass"},
      {"drone.parts.avionics_g", "number", "g", "0", closed(0, 1e6), "flight controller, GNSS, radio, cabling"},
      {"drone.frame", "table", "", "", kNone, "frame of a mass build-up"},
      {"drone.frame.model", "string", "", "\"fixed\"", kNone, "\"fixed\" (mass_g) or \"from-diameter\" (hub and arms)"},
      {"drone.frame.mass_g", "number", "g", "required", closed(0, 1e6), "fixed frame mass"},
      {"drone.frame.hub_g", "number", "g", "required", closed(0, 1e6),
       "from-diameter: hub, flight controller, cabling"},
      {"drone.frame.tube_g_per_m", "number", "g/m", "45", lo_open(0, 1e4),
       "arm tube linear mass (thesis: 7 x 9 mm carbon)"},
      {"drone.frame.tubes_per_arm", "integer", "", "1", kNone, "tubes per arm, 1..8"},
      {"drone.frame.tip_clearance", "number", "share of D", "0.1", closed(0, 2),
       "gap between neighbouring propeller tips"},
      {"battery", "table", "", "", kNone, "the fixed-mass drone's battery line"},
      {"battery.family", "string", "", "\"thesis-12s\"", kNone,
       "\"thesis-12s\" (1256.4 g + 0.2183 g/mAh), \"catalog\" (fitted to the catalogue's packs of `cells`) or "
       "\"line\""},
      {"battery.cells", "integer", "", "12", kNone, "cell count, 1..24"},
      {"battery.intercept_g", "number", "g", "required for line", closed(0, 1e6), "line: pack mass at zero capacity"},
      {"battery.slope_g_per_mAh", "number", "g/mAh", "required for line", lo_open(0, 10), "line: mass per mAh"},
      {"battery.max_discharge_c", "number", "C", "the family's", lo_open(0, 500), "continuous C-rating"},
      {"battery.depth_of_discharge", "number", "", "1", lo_open(0, 1), "usable share (here or in [physics], not both)"},

      // [sweep]
      {"sweep", "table", "", "", kNone, "the thesis's capacity sweep (Table 4.4): every propeller with every capacity"},
      {"sweep.targets_min", "array of numbers", "min", "[30, 35, 40, 45, 50]", lo_open(0, 1e4), "target hover times"},
      {"sweep.curve", "boolean", "", "false", kNone, "every capacity for every propeller instead of the target search"},
      {"sweep.propellers", "array of tables", "", "required", kNone, "the propellers flown"},
      {"sweep.propellers[].combination", "string", "", "", kNone,
       "a catalogue combination (motor + propeller + voltage)"},
      {"sweep.propellers[].diameter_in", "number", "in", "required without combination", closed(1, 120),
       "propeller diameter"},
      {"sweep.propellers[].pitch_in", "number", "in", "required without combination", closed(0.5, 120),
       "propeller pitch"},
      {"sweep.propellers[].max_thrust_g", "number", "g", "", lo_open(0, 1e6),
       "full-throttle thrust (enables the 2:1 check)"},
      {"sweep.propellers[].mass_g", "number", "g", "", closed(0, 1e5), "propeller mass in place of the build-up's"},
      {"sweep.capacities", "table", "", "", kNone, "the capacities flown"},
      {"sweep.capacities.start_mAh", "number", "mAh", "2000", lo_open(0, 1e7), "first capacity"},
      {"sweep.capacities.stop_mAh", "number", "mAh", "50000", lo_open(0, 1e7), "last capacity"},
      {"sweep.capacities.step_mAh", "number", "mAh", "1000", lo_open(0, 1e7), "step"},

      // [design]
      {"design", "table", "", "", kNone,
       "the catalogue design problem: motor+propeller, ESC, battery family and capacity, rotor and device counts"},
      {"design.objective", "string", "", "\"max-flight-time\"", kNone, ""},  // filled below from the objective table
      {"design.rotors", "array of integers", "", "[4]", kNone, "rotor counts to choose from, 3..16"},
      {"design.required_flight_time_min", "number", "min", "", constraint_def(Constraint::kMinFlightTime).limit_range,
       "required hover flight time (the limit of min_flight_time_min: give one of the two keys, or both "
       "alike); needed by min-mass, min-cost, max-payload; false switches it off"},
      {"design.screening_capacities_mAh", "array of numbers", "mAh", "", lo_open(0, 1e7),
       "max-screening-score: the capacities whose mean hover time is the score"},
      {"design.screening", "table", "", "", kNone, "max-screening-score: evenly spaced capacities"},
      {"design.screening.from_mAh", "number", "mAh", "required", lo_open(0, 1e7), "first"},
      {"design.screening.to_mAh", "number", "mAh", "required", lo_open(0, 1e7), "last"},
      {"design.screening.count", "integer", "", "required", kNone, "how many, 1..100000"},
      {"design.masses", "table", "", "required", kNone,
       "frame and other fixed masses (no default: a frame must be stated)"},
      {"design.masses.frame", "string", "", "\"fixed\"", kNone,
       "\"fixed\" (frame_g) or \"from-diameter\" (hub and arms)"},
      {"design.masses.frame_g", "number", "g", "required", nonneg(),
       "fixed frame, flight controller and cabling, whatever the rotor count (thesis reference build: 1971 g)"},
      {"design.masses.hub_g", "number", "g", "required", nonneg(), "from-diameter: hub, flight controller, cabling"},
      {"design.masses.tube_g_per_m", "number", "g/m", "45", nonneg(), "from-diameter: arm tube linear mass"},
      {"design.masses.tubes_per_arm", "number", "", "1", closed(0, 10), "from-diameter: tubes per arm"},
      {"design.masses.tip_clearance", "number", "share of D", "0.1", closed(0, 5), "from-diameter: gap between tips"},
      {"design.masses.fixed_g", "number", "g", "0", nonneg(), "anything else carried (landing gear, sensors)"},
      {"design.payload", "table", "", "", kNone, "what one flight carries"},
      {"design.payload.device_g", "number", "g", "2000", nonneg(), "one cleaning device"},
      {"design.payload.water_g", "number", "g", "1000", nonneg(), "water per device"},
      {"design.payload.devices", "array of integers", "", "[1]", kNone,
       "devices carried at once, a choice, 0..64 (the coupled job carries one and chooses how many a drone serves)"},
      {"design.payload.max_extra_g", "number", "g", "50000", pos(),
       "max-payload: upper bound on payload beyond the devices"},
      {"design.payload.electronics_w", "number", "W", "0", closed(0, 1e5),
       "what the payload (the cleaning devices) draws from the drone's battery in flight"},
      {"design.avionics_w", "number", "W", "20, 0 with [physics] propulsion = \"thesis\"", closed(0, 1e5),
       "flight controller, GNSS, radio and computers, at the battery all flight (research-physics.md: 10-25 W, "
       "unverified); the thesis model's 0.9 current share already holds them, hence its 0"},
      {"design.flight", "table", "", "", kNone,
       "flight beyond hover: settings of the take-off, wind, gust and range constraints of [design.constraints] "
       "(model/flight_model.hpp); each key only with a constraint that uses it on"},
      {"design.flight.climb_rate_m_s", "number", "m/s", "none: needed by the takeoff_* constraints", lo_open(0, 20),
       "steady vertical climb rate of the take-off whose motor, ESC and pack currents the takeoff_* constraints check"},
      {"design.flight.wind_m_s", "number", "m/s",
       "none with min_wind_flight_time_min; 0 with gust_thrust_margin or min_range_km without it", closed(0, 50),
       "steady wind the drone holds position in (forward-flight power at that airspeed); min_range_km flies into it "
       "as a headwind"},
      {"design.flight.gust_m_s", "number", "m/s", "none: needed by gust_thrust_margin", closed(0, 50),
       "gust on top of the steady wind that gust_thrust_margin holds position in"},
      {"design.flight.frontal_area_m2", "number", "m^2",
       "none: needed by gust_thrust_margin, min_wind_flight_time_min, min_range_km", lo_open(0, 100),
       "airframe area facing the wind, with payload (FAST-UAV's DJI M600 case: 0.099 m^2)"},
      {"design.flight.drag_coefficient", "number", "",
       "none: needed by gust_thrust_margin, min_wind_flight_time_min, min_range_km", lo_open(0, 5),
       "drag coefficient on frontal_area_m2 (FAST-UAV's DJI M600 case: 0.5)"},
      {"design.flight.cruise_speed_max_m_s", "number", "m/s", "none: needed by min_range_km", lo_open(0, 15),
       "fastest airspeed the range's cruise may take; the optimiser picks each design's best-range speed up to it "
       "(above 15 m/s the level-flight model's omitted profile growth would pass 1 % of the power: refused)"},
      {"design.flight.cruise_speed_min_m_s", "number", "m/s", "0 (with min_range_km)", closed(0, 15),
       "slowest airspeed the range's cruise may take (at least the headwind, so the drone makes way)"},
  };
  auto filter = [&](const char* domain, const char* what) {
    const std::string d = std::string("design.") + domain;
    static std::deque<std::string> store;  // keeps the composed paths alive (stable addresses)
    auto add = [&](const std::string& path, const char* type, const char* unit, const char* def,
                   std::optional<Range> range, const std::string& meaning) {
      store.push_back(path);
      const char* p = store.back().c_str();
      store.push_back(meaning);
      k.push_back({p, type, unit, def, range, store.back().c_str()});
    };
    add(d, "table", "", "", kNone, std::string("filters on the catalogue's ") + what);
    add(d + ".ids", "array of strings", "", "[] (all)", kNone,
        "only these ids (case-insensitive; an id not in the catalogue is refused with similar ones)");
    add(d + ".makers", "array of strings", "", "[] (all)", kNone,
        "only these makers (case-insensitive; a maker's first words match: \"KDE\" finds \"KDE Direct\"; "
        "no match lists the makers)");
    add(d + ".price_max_usd", "number", "USD", "", pos(), "catalogue price at most (items without one are left out)");
    add(d + ".mass_max_g", "number", "g", "", pos(), "mass at most");
  };
  filter("motors", "motors");
  k.push_back({"design.motors.kv_min", "number", "rpm/V", "", pos(), "Kv at least"});
  k.push_back({"design.motors.kv_max", "number", "rpm/V", "", pos(), "Kv at most"});
  filter("propellers", "propellers");
  k.push_back({"design.propellers.diameter_min_in", "number", "in", "", pos(), "diameter at least"});
  k.push_back({"design.propellers.diameter_max_in", "number", "in", "", pos(), "diameter at most"});
  filter("escs", "ESCs");
  k.push_back({"design.escs.current_min_a", "number", "A", "", pos(), "continuous rating at least"});
  k.push_back({"design.escs.virtual", "boolean", "", "false", kNone,
               "no catalogue ESC: one virtual ESC of mass_g with an unlimited rating"});
  k.push_back({"design.escs.mass_g", "number", "g", "required with virtual", nonneg(), "the virtual ESC's mass"});
  k.push_back({"design.escs.price_usd", "number", "USD", "0", nonneg(), "the virtual ESC's price"});
  const std::vector<KeyDoc> more = {
      {"design.batteries", "table", "", "", kNone, "battery families and capacity bounds"},
      {"design.batteries.families", "array of strings", "", "[\"catalog\"]", kNone,
       "\"catalog\" (lines fitted per cell count to the catalogue's packs), \"thesis-12s\", and names of own lines"},
      {"design.batteries.cells", "array of integers", "", "[] (all)", kNone, "only these cell counts, 1..32"},
      {"design.batteries.max_discharge_c", "number", "C", "each family's", pos(), "C-rating of every family"},
      {"design.batteries.capacity_min_mAh", "number", "mAh", "1000", lo_open(0, 1e7), "smallest capacity"},
      {"design.batteries.capacity_max_mAh", "number", "mAh", "60000", lo_open(0, 1e7), "largest capacity"},
      {"design.batteries.capacity_step_mAh", "number", "mAh", "0", closed(0, 1e6),
       "capacity a multiple of this (0: continuous)"},
      {"design.batteries.model", "string", "", "\"lipo\"", kNone,
       "\"thesis\" (the nominal cell voltage throughout, [physics] depth_of_discharge of the capacity: t = DoD C V / "
       "P) "
       "or \"lipo\" (open-circuit voltage from state of charge, ArduPilot SITL's table; voltage under load from the "
       "cells' resistance; stop at the usable depth of discharge or the loaded cut-off, whichever first; currents and "
       "full-throttle thrust checked at the end of the flight)"},
      {"design.batteries.cell_resistance_ohm", "number", "ohm", "0.003", closed(0, 1),
       "lipo: internal resistance of one cell (1-4 mOhm for new high-rate LiPo cells; ArduPilot's 12S 44 Ah model logs "
       "2 mOhm), the same whatever the capacity"},
      {"design.batteries.cutoff_cell_voltage_v", "number", "V", "3.3", Range{0, 4.17, false, true},
       "lipo: loaded cell voltage that ends a flight (0: none, the depth of discharge alone)"},
      {"design.batteries.allow_extrapolation", "boolean", "", "false", kNone,
       "capacities beyond the packs a line was fitted to (a catalogue family's smallest and largest pack, an own "
       "line's "
       "stated range); off: refused; on: allowed and flagged in the result"},
      {"design.batteries.lines", "table", "", "", kNone,
       "own battery lines, one table each: [design.batteries.lines.NAME]"},
      {"design.batteries.lines.*", "table", "", "", kNone,
       "one own battery line (pack mass = intercept + slope x capacity)"},
      {"design.batteries.lines.*.cells", "integer", "", "required", kNone, "cell count, 1..32"},
      {"design.batteries.lines.*.intercept_g", "number", "g", "required", nonneg(), "pack mass at zero capacity"},
      {"design.batteries.lines.*.slope_g_per_mAh", "number", "g/mAh", "required", pos(), "mass per mAh"},
      {"design.batteries.lines.*.max_discharge_c", "number", "C", "required", pos(), "continuous C-rating"},
      {"design.batteries.lines.*.price_usd_per_mAh", "number", "USD/mAh", "[prices] battery_usd_per_mAh", nonneg(),
       "price"},
      {"design.batteries.lines.*.capacity_min_mAh", "number", "mAh", "0 (not stated)", closed(0, 1e7),
       "smallest pack behind the line"},
      {"design.batteries.lines.*.capacity_max_mAh", "number", "mAh", "0 (not stated)", closed(0, 1e7),
       "largest pack behind the line (capacities beyond are extrapolation)"},
      {"design.pairing", "table", "", "", kNone, "how motors and propellers are paired"},
      {"design.pairing.mode", "string", "", "\"combinations\"", kNone,
       "\"combinations\" (the catalogue's thrust-tested combinations) or \"rule\" (any motor with propellers near its "
       "tested sizes)"},
      {"design.pairing.diameter_tolerance_in", "number", "in", "2", closed(0, 100),
       "rule: propellers within the motor's tested diameters widened by this"},
      {"design.pairing.loaded_rpm_fraction", "number", "", "0.8", lo_open(0, 1), "rule: full-throttle rpm over Kv x V"},
      {"design.constraints", "table", "", "", kNone,
       "the design card's constraints: each false (off), true (its default limit) or a number (the limit)"},
  };
  k.insert(k.end(), more.begin(), more.end());
  for (const auto& c : constraint_table()) {
    static std::vector<std::string> store(kNumConstraints * 3);
    const auto i = static_cast<std::size_t>(c.id) * 3;
    store[i] = std::string("design.constraints.") + c.key;
    store[i + 1] = std::isnan(c.default_limit) ? (c.default_on ? "on" : "off")
                                               : fmt::format("{} ({})", c.default_limit, c.default_on ? "on" : "off");
    if (!c.has_limit) store[i + 1] = c.default_on ? "true" : "false";
    store[i + 2] =
        fmt::format("{} {} limit: {}", c.sense == Sense::kAtLeast ? "at least" : "at most", c.unit, c.meaning);
    k.push_back({store[i].c_str(), c.has_limit ? "boolean or number" : "boolean", c.unit, store[i + 1].c_str(),
                 c.has_limit ? std::optional<Range>(c.limit_range) : kNone, store[i + 2].c_str()});
  }
  const std::vector<KeyDoc> field = {
      // [field]
      {"field", "table", "", "", kNone, "the heliostat field: generated (heliopod, radial-stagger) or a layout file"},
      {"field.kind", "string", "", "\"heliopod\"", kNone, "\"heliopod\", \"radial-stagger\" or \"file\""},
      {"field.heliostats", "integer", "", "540 (heliopod), 1000 (radial-stagger)", kNone, "heliostats, 1..10^7"},
      {"field.heliostats_per_pod", "integer", "", "6", kNone, "heliopod: heliostats per pod, 1..6"},
      {"field.pods_per_row", "integer", "", "10", kNone, "heliopod: pods per row"},
      {"field.mirror_area_m2", "number", "m^2",
       "2.23 (heliopod, file), heliostat_width_m x heliostat_height_m (radial-stagger)", pos(),
       "mirror area of one heliostat (file: for rows without one)"},
      {"field.near_pod_side_m", "number", "m", "4.6", lo_open(0, 1000), "heliopod: side of pods near the tower"},
      {"field.far_pod_side_m", "number", "m", "6", lo_open(0, 1000), "heliopod: side of far pods"},
      {"field.far_from_m", "number", "m", "1000000000", nonneg(), "heliopod: where far pods start"},
      {"field.pod_gap_m", "number", "m", "2.3", closed(0, 1000), "heliopod: gap between pod edges"},
      {"field.first_row_distance_m", "number", "m", "50", lo_open(0, 1e6), "heliopod: tower to the first row"},
      {"field.row_offset_x_m", "number", "m", "0", closed(-1e6, 1e6), "heliopod: lateral shift of the field"},
      {"field.heliostat_width_m", "number", "m", "1.83", pos(), "radial-stagger: heliostat width"},
      {"field.heliostat_height_m", "number", "m", "1.22", pos(), "radial-stagger: heliostat height"},
      {"field.min_radius_m", "number", "m", "20", pos(), "radial-stagger: innermost row radius"},
      {"field.azimuthal_spacing_factor", "number", "widths", "2", closed(1, 100), "radial-stagger: azimuthal pitch"},
      {"field.radial_spacing_factor", "number", "heights", "1.5", closed(1, 100), "radial-stagger: radial row spacing"},
      {"field.reset_limit", "number", "", "1.33", Range{1, 100, true, false}, "radial-stagger: zone slip-plane ratio"},
      {"field.azimuth_min_deg", "number", "deg", "-180", closed(-360, 360),
       "radial-stagger: azimuth range start (0 North)"},
      {"field.azimuth_max_deg", "number", "deg", "180", closed(-360, 360), "radial-stagger: azimuth range end"},
      {"field.file", "string", "", "required for file", kNone, "layout file, relative to the formulation's folder"},
      {"field.format", "string", "", "\"auto\"", kNone, "\"auto\", \"csv\", \"solarpilot\" or \"sam\""},
      {"field.tower_x_m", "number", "m", "the layout's", Range::any(), "tower position East"},
      {"field.tower_y_m", "number", "m", "the layout's", Range::any(), "tower position North"},
      {"field.name", "string", "", "\"\"", kNone,
       "the plant's name in reports and drawings (\"\": the formulation's name)"},
      {"field.type_areas_m2", "table", "", "", kNone,
       "file: the mirror area of each heliostat model in the layout's type column (every type present must be listed)"},
      {"field.type_areas_m2.*", "number", "m^2", "required", lo_open(0, 1000),
       "mirror area of the heliostats of this type"},
      // [path]
      {"path", "table", "", "", kNone, "the flight-path model (docs/model.md section 2)"},
      {"path.scenario", "string", "", "\"central\"", kNone,
       "\"central\" (water and charging at the tower) or \"cart\""},
      {"path.devices", "integer", "", "4", kNone, "devices per drone, 1..64"},
      {"path.drones", "integer", "", "1", kNone, "drones sharing the field, 1..1000"},
      {"path.water_per_device_l", "number", "L", "1", lo_open(0, 100), "tank of one device"},
      {"path.water_l_per_m2", "number", "L/m^2", "0.03", closed(0, 10), "water to clean one m^2 of mirror"},
      {"path.cleaning_time_s", "number", "s", "216", lo_open(0, 1e6),
       "time to clean one mirror of reference_mirror_area_m2"},
      {"path.reference_mirror_area_m2", "number", "m^2", "2.23", pos(), "cleaning time scales with area over this"},
      {"path.speed_m_s", "number", "m/s", "3", lo_open(0, 100), "drone mean speed"},
      {"path.takeoff_s", "number", "s", "10", closed(0, 3600), "one take-off"},
      {"path.landing_s", "number", "s", "10", closed(0, 3600), "one landing"},
      {"path.pickup_s", "number", "s", "0", closed(0, 3600), "latching a device"},
      {"path.place_s", "number", "s", "0", closed(0, 3600), "placing a device"},
      {"path.refill_s", "number", "s", "0", closed(0, 36000), "filling a tank"},
      {"path.buffer_s", "number", "s", "60", closed(0, 36000), "minimum drone idle per set of mirrors"},
      {"path.station_x_m", "number", "m", "the tower's", closed(-1e7, 1e7), "central station East"},
      {"path.station_y_m", "number", "m", "the tower's", closed(-1e7, 1e7), "central station North"},
      {"path.cart_offset_m", "number", "m", "3", closed(0, 1000), "cart: parking distance from the set's centre"},
      {"path.order", "string", "", "\"best\"", kNone, "\"best\", \"row-by-row\", \"zig-zag\" or \"optimised\""},
      {"path.cleaning_period_days", "integer", "days", "7", kNone, "cleaning period, 1..366"},
      {"path.working_hours_per_day", "number", "h", "24", lo_open(0, 24), "working hours a day (drones needed)"},
      {"path.day_end", "string", "", "\"drone-home\"", kNone,
       "when a working day ends: \"drone-home\" (the thesis: the drone is home after placing the day's last device) or "
       "\"devices-done\" (also after the devices' last fills, hours long on large heliostats)"},
      {"path.stations", "integer", "", "1", kNone,
       "water and charging stations: the central one and stations - 1 chosen from the candidate sites (p-median on "
       "each heliostat's water), 1..1000; every refill and charge goes to the nearest"},
      {"path.station_sites", "array of [x_m, y_m]", "m", "generated", kNone,
       "candidate sites for the stations beyond the central one (default: gaps between rows and field edges clear of "
       "every heliostat, and the tower)"},
      {"path.chargers_per_station", "integer", "", "1", kNone,
       "chargers at each station, 1..1000; drones sharing a station queue for them"},
      {"path.return_devices_at_end", "boolean", "", "false", kNone, "fly the devices home after the last mirror"},
      {"path.charging", "boolean", "", "false", kNone, "draw energy and charge (else the battery is unlimited)"},
      {"path.charge_rate_c", "number", "C", "1", lo_open(0, 100), "charge rate"},
      {"path.flight_time_min", "number", "min", "40", lo_open(0, 10000), "battery as a hover time"},
      {"path.hover_power_w", "number", "W", "", pos(), "battery as power and energy: hover power with a device"},
      {"path.hover_power_empty_w", "number", "W", "hover_power_w", pos(), "hover power without a device"},
      {"path.battery_wh", "number", "Wh", "", pos(), "usable battery energy"},
      {"path.energy", "string", "", "\"hover\"", kNone,
       "how airborne time draws energy: \"hover\" (hover power on every airborne second: the thesis's assumption, "
       "which every shipped thesis and plant formulation states) or \"legs\" (take-offs at the climb power to "
       "[path.legs] cruise_height_m, flights at the forward-flight power at speed_m_s, landings at hover power; "
       "needs hover_power_w and battery_wh, except in a coupled formulation that leaves the [path.legs] drone out)"},
      {"path.legs", "table", "", "", kNone,
       "energy = \"legs\": the drone whose forward-flight and climb powers scale hover_power_w "
       "(propulsion/flight_energy.hpp leg_power_factors); the coupled job keeps its airframe and air and "
       "derives the powers for each drone it designs, so a coupled formulation may leave the drone (mass_kg, "
       "empty_mass_kg, rotors, propeller_diameter_in) and [path] hover_power_w / battery_wh out (then only the "
       "coupled job runs it, not `heliodrone path`)"},
      {"path.legs.mass_kg", "number", "kg", "none; none in a coupled formulation", lo_open(0, 1000),
       "all-up mass carrying a device with its water"},
      {"path.legs.empty_mass_kg", "number", "kg", "mass_kg", lo_open(0, 1000),
       "all-up mass without a device (with hover_power_empty_w)"},
      {"path.legs.rotors", "integer", "", "", kNone, "rotors, 1..16"},
      {"path.legs.propeller_diameter_in", "number", "in", "", lo_open(0, 200), "propeller diameter"},
      {"path.legs.frontal_area_m2", "number", "m^2", "", lo_open(0, 100),
       "airframe area facing the flow (FAST-UAV's DJI M600 case: 0.099 m^2)"},
      {"path.legs.drag_coefficient", "number", "", "", lo_open(0, 5),
       "drag coefficient on frontal_area_m2 (FAST-UAV's DJI M600 case: 0.5)"},
      {"path.legs.cruise_height_m", "number", "m", "", closed(0, 1000),
       "height of the legs: each take-off climbs to it in takeoff_s, each landing descends from it at hover power"},
      {"path.legs.air_density_kg_m3", "number", "kg/m^3", "1.225", lo_open(0, 10), "air density (ISA sea level)"},
      {"path.legs.drive_efficiency", "number", "", "0.8", lo_open(0, 1),
       "shaft over battery power at hover (motor x ESC; the stated assumption of propulsion/flight_energy.hpp)"},
      // [coupled]
      {"coupled", "table", "", "", kNone, "the coupled sizing/flight-path job (docs/model.md section 3)"},
      {"coupled.sizing", "string", "", "\"design\"", kNone,
       "\"design\" (the [design] catalogue optimiser) or \"sweep\" (the fixed-mass [drone] with the [sweep] "
       "propellers)"},
      {"coupled.devices", "integer or string", "", "\"buffer-rule\"", kNone,
       "devices per drone, 1..64, or \"buffer-rule\" (the most that keep the idle buffer)"},
      {"coupled.devices_max", "integer", "", "8", kNone, "largest device count searched, 1..64"},
      {"coupled.takeoff_margin_min", "number", "min", "7", closed(0, 600), "added to the flight time per cycle"},
      {"coupled.water_margin_l", "number", "L", "0.15", closed(0, 100), "added to the water per device per cycle"},
      {"coupled.water_step_l", "number", "L", "0.05", closed(0, 10), "water per device rounded up to this (0: exact)"},
      {"coupled.flight_time_step_min", "number", "min", "1", closed(0, 60),
       "design flight time rounded to this (0: exact)"},
      {"coupled.day_rule", "string", "", "\"mean\"", kNone, "\"mean\" (period / days, the thesis) or \"worst-day\""},
      {"coupled.design_objective", "string", "", "\"min-mass\"", kNone,
       "the loop's drone: \"min-mass\", \"min-cost\" or \"max-flight-time\""},
      {"coupled.max_iterations", "integer", "", "20", kNone,
       "loop iterations before it reports no convergence, 1..1000"},
      {"coupled.water_tolerance_l", "number", "L", "0.001", lo_open(0, 10), "fixed point: water agrees within this"},
      {"coupled.max_cycles_per_day", "integer", "", "6", kNone, "battery cycles a day allowed, 1..48"},
      {"coupled.max_drones", "integer", "", "4", kNone, "drones available for the period, 1..1000"},
      {"coupled.joint", "boolean", "", "true", kNone, "also search the joint optimum"},
      {"coupled.joint_objective", "string", "", "\"min-fleet-cost\"", kNone,
       "\"min-fleet-cost\", \"min-field-time\" or \"max-flight-time\""},
      {"coupled.joint_water_span_l", "number", "L", "0.2", closed(0, 10), "joint: tanks up to this above the minimum"},
      {"coupled.max_water_per_device_l", "number", "L", "0 (no limit)", closed(0, 100),
       "the largest tank a device has (its maker suggests 1 to 3 L); a heliostat needing more is cleaned in several "
       "fills, and the tank is never below what one fill must hold"},
      {"coupled.max_stations", "integer", "", "1", kNone,
       "stations the loop may grow to (when a relocation outlasts a battery or the chargers hold the fleet back) and "
       "the joint search tries, 1..1000"},
      {"coupled.joint_cycles_span", "integer", "", "0 (all)", kNone,
       "joint: cycles a day searched above the fewest the flight allows, 0..48 (0: up to max_cycles_per_day)"},
      {"coupled.joint_devices", "array of integers", "", "[] (all)", kNone,
       "joint: the device counts tried, 1..64 (default: every count up to devices_max that keeps the buffer)"},
      {"coupled.joint_stations", "array of integers", "", "[] (all)", kNone,
       "joint: the station counts tried, 1..max_stations (default: all of them)"},
  };
  k.insert(k.end(), field.begin(), field.end());
  return k;
}

const std::vector<KeyDoc>& table() {
  static const std::vector<KeyDoc> t = [] {
    auto k = make_table();
    static std::string objectives;
    objectives = "what the optimiser seeks:";
    for (const auto& o : objective_table()) {
      objectives +=
          fmt::format(" \"{}\" ({} {}: {});", o.name, o.maximised ? "maximise" : "minimise", o.unit, o.meaning);
    }
    objectives.back() = '.';
    for (auto& e : k) {
      if (std::string_view(e.path) == "design.objective") e.meaning = objectives.c_str();
    }
    return k;
  }();
  return t;
}

// Segment-wise match with "*" standing for one user-chosen name.
bool matches(std::string_view pattern, std::string_view path) {
  for (;;) {
    const auto pd = pattern.find('.'), qd = path.find('.');
    const auto ps = pattern.substr(0, pd), qs = path.substr(0, qd);
    if (ps != "*" && ps != qs) return false;
    if (pd == std::string_view::npos || qd == std::string_view::npos) return pd == qd;
    pattern = pattern.substr(pd + 1);
    path = path.substr(qd + 1);
  }
}

}  // namespace

std::span<const KeyDoc> formulation_keys() { return table(); }

const KeyDoc* find_key_doc(std::string_view path) {
  for (const auto& k : table()) {
    if (matches(k.path, path)) return &k;
  }
  return nullptr;
}

KeyRegistry formulation_key_registry() {
  return [](std::string_view path) -> std::optional<KeyRule> {
    const KeyDoc* k = find_key_doc(path);
    if (!k) return std::nullopt;
    return KeyRule{k->range};
  };
}

std::string formulation_reference_markdown() {
  std::string out =
      "# Formulation reference\n\n"
      "<!-- Generated by `heliodrone reference` from src/formulation/reference.cpp, the table the formulation\n"
      "     reader is held to; tests/formulation/reference_test.cpp checks this file against it. -->\n\n"
      "A formulation is one TOML file. Every key is optional unless its default says \"required\"; unknown keys,\n"
      "wrong types, NaN, infinity and out-of-range values are refused with file, line and column. A value the\n"
      "file does not give takes the default below, and the output lists every default taken (`defaults` in\n"
      "JSON). Ranges: `(a, b]` excludes a and includes b. `[]` in a path is an array of tables, `*` a name of\n"
      "your own. Any key can also be set from the command line (`--set path=value`, the value in TOML) or\n"
      "from code (overrides), and a batch study names what it varies by these paths.\n";
  return out + key_table_markdown(table());
}

std::string key_table_markdown(std::span<const KeyDoc> keys) {
  std::string out;
  std::string section;
  for (const auto& k : keys) {
    const std::string path = k.path;
    const std::string top = path.substr(0, path.find('.'));
    if (top != section) {
      section = top;
      out += fmt::format(
          "\n## [{}]\n\n| key | type | unit | default | range | meaning |\n| --- | --- | --- | --- | --- | --- |\n",
          section);
    }
    auto escape = [](std::string s) {
      std::string r;
      for (char c : s) r += c == '|' ? std::string("\\|") : std::string(1, c);
      return r;
    };
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", path, k.type, k.unit, escape(k.default_value),
                       k.range ? k.range->to_string() : "", escape(k.meaning));
  }
  return out;
}

}  // namespace heliodrone
