// [drone], [battery] and [sweep]: defaults, every way of stating the mass and the battery, and
// each bad input with its message (file:line:column: key: rule).
#include <string>

#include <gtest/gtest.h>

#include "core/units.hpp"
#include "formulation/formulation.hpp"

namespace heliodrone {
namespace {

std::string error_of(const std::string& text) {
  auto f = parse_formulation(text, "f.toml");
  return f ? std::string("(accepted)") : f.error().to_string();
}

Formulation parse_ok(const std::string& text) {
  auto f = parse_formulation(text, "f.toml");
  EXPECT_TRUE(f.has_value()) << f.error().to_string();
  return f ? *f : Formulation{};
}

const char* kSweep = R"(
[sweep]
propellers = [{ diameter_in = 24, pitch_in = 7.7 }]
)";

TEST(DroneSection, DefaultsAreTheThesisBuild) {
  const auto f = parse_ok("");
  EXPECT_EQ(f.drone.rotors, 4);
  EXPECT_EQ(f.drone.mass_without_battery_g, 5863.0);
  EXPECT_FALSE(f.drone.build_up.has_value());
  EXPECT_DOUBLE_EQ(f.drone.payload.total_g(), 3000.0);
  EXPECT_EQ(f.drone.battery.family, BatterySpec::Family::kThesis12s);
  EXPECT_EQ(f.drone.propulsion, PropulsionKind::kMomentum);
  EXPECT_FALSE(f.needs_catalog());
  EXPECT_FALSE(f.sweep.has_value());
  auto family = resolve_battery_family(f.drone.battery, nullptr);
  ASSERT_TRUE(family.has_value());
  EXPECT_DOUBLE_EQ(family->mass_g(29000), 1256.4 + 0.2183 * 29000);
  EXPECT_DOUBLE_EQ(*airframe_mass_kg(f.drone, nullptr, 0.7), 5.863);
}

TEST(DroneSection, ReadsFixedMassPayloadAndAnExplicitBatteryLine) {
  const auto f = parse_ok(R"(
[drone]
rotors = 6
mass_without_battery_g = 7000
payload_g = 2800
propulsion = "momentum"
[battery]
cells = 6
intercept_g = 100
slope_g_per_mAh = 0.13
max_discharge_c = 15
depth_of_discharge = 0.8
)");
  EXPECT_EQ(f.drone.rotors, 6);
  EXPECT_DOUBLE_EQ(f.drone.payload.total_g(), 2800);
  EXPECT_DOUBLE_EQ(f.physics.depth_of_discharge, 0.8);
  auto family = resolve_battery_family(f.drone.battery, nullptr);
  ASSERT_TRUE(family.has_value());
  EXPECT_EQ(family->cells, 6);
  EXPECT_DOUBLE_EQ(family->mass_g(10000), 1400);
  EXPECT_DOUBLE_EQ(family->max_discharge_c, 15);
}

Catalog small_catalog() {
  Catalog c;
  Motor m;
  m.id = "m1";
  m.mass_g = 772;
  c.motors.push_back(m);
  Esc e;
  e.id = "e1";
  e.mass_g = 109;
  c.escs.push_back(e);
  Propeller p;
  p.id = "p1";
  p.diameter_in = 27;
  p.pitch_in = 8.8;
  p.mass_g = 92;
  c.propellers.push_back(p);
  for (double cap : {10000.0, 16000.0, 22000.0}) {
    BatteryPack b;
    b.id = "b" + std::to_string(static_cast<int>(cap));
    b.cells = 12;
    b.capacity_mAh = cap;
    b.mass_g = 500 + 0.2 * cap;
    b.max_discharge_c = cap > 15000 ? 15 : 25;
    c.batteries.push_back(b);
  }
  return c;
}

TEST(DroneSection, BuildUpFromCatalogueIdsAndAFrameGrownFromTheDiameter) {
  const auto f = parse_ok(R"(
[drone]
[drone.parts]
motor = "m1"
propeller = "p1"
esc = "e1"
avionics_g = 400
[drone.frame]
model = "from-diameter"
hub_g = 1000
[battery]
family = "catalog"
)");
  ASSERT_TRUE(f.drone.build_up.has_value());
  EXPECT_FALSE(f.drone.mass_without_battery_g.has_value());
  EXPECT_TRUE(f.needs_catalog());
  const auto catalog = small_catalog();
  const double d = 27 * 0.0254;
  // 4 x (772 + 92 + 109) g + 400 g + 1000 g hub + 4 arms x 0.045 kg/m x 1.1 D / (2 sin 45 deg).
  const double want = 4 * 0.973 + 0.4 + 1.0 + 4 * 0.045 * 1.1 * d / (2 * std::sin(std::numbers::pi / 4));
  auto mass = airframe_mass_kg(f.drone, &catalog, d);
  ASSERT_TRUE(mass.has_value()) << mass.error().to_string();
  EXPECT_NEAR(*mass, want, 1e-12);
  // A sweep propeller's own mass replaces the catalogue propeller's.
  EXPECT_NEAR(*airframe_mass_kg(f.drone, &catalog, d, {std::nullopt, 50.0}), want - 4 * 0.042, 1e-12);
  auto family = resolve_battery_family(f.drone.battery, &catalog);
  ASSERT_TRUE(family.has_value()) << family.error().to_string();
  EXPECT_NEAR(family->slope_g_per_mAh, 0.2, 1e-12);
  EXPECT_NEAR(family->intercept_g, 500, 1e-8);
  EXPECT_DOUBLE_EQ(family->max_discharge_c, 15);  // the lowest pack's, so never optimistic
  // Without the catalogue, the ids cannot be resolved and the message says where they are.
  auto no_cat = airframe_mass_kg(f.drone, nullptr, d);
  ASSERT_FALSE(no_cat.has_value());
  EXPECT_EQ(no_cat.error().to_string(),
            "f.toml:4:9: drone.parts.motor: motor 'm1' names a catalogue part, but no catalogue was loaded");
  Catalog empty;
  EXPECT_EQ(airframe_mass_kg(f.drone, &empty, d).error().to_string(),
            "f.toml:4:9: drone.parts.motor: motor 'm1' is not in the catalogue or has no mass_g");
  EXPECT_EQ(resolve_battery_family(f.drone.battery, &empty).error().to_string(),
            "f.toml:12:10: battery.family: the catalogue has no 12S packs to fit a mass line to (needs two of "
            "different capacity)");
}

TEST(DroneSection, BuildUpInGramsWithAFixedFrame) {
  const auto f = parse_ok(R"(
[drone.parts]
motor_g = 772
propeller_g = 92
esc_g = 109
[drone.frame]
mass_g = 1971
)");
  EXPECT_FALSE(f.needs_catalog());
  // 4 x 973 + 1971 = 5863 g: the thesis's reference build, stated part by part.
  EXPECT_NEAR(*airframe_mass_kg(f.drone, nullptr, 0.7), 5.863, 1e-12);
}

TEST(DroneSection, BadInputsNameFileLineColumnKeyAndRule) {
  EXPECT_EQ(error_of("[drone]\nrotor = 4\n"), "f.toml:2:9: drone.rotor: unknown key (did you mean 'rotors'?)");
  EXPECT_EQ(error_of("[drone]\nrotors = \"four\"\n"), "f.toml:2:10: drone.rotors: expected an integer, found a string");
  EXPECT_EQ(error_of("[drone]\nrotors = 2\n"), "f.toml:2:10: drone.rotors: 2 is out of range, must be in [3, 16]");
  EXPECT_EQ(error_of("[battery]\ndepth_of_discharge = 1.4\n"),
            "f.toml:2:22: battery.depth_of_discharge: 1.4 is out of range, must be in (0, 1]");
  EXPECT_EQ(error_of("[drone]\nmass_without_battery_g = nan\n"),
            "f.toml:2:26: drone.mass_without_battery_g: nan is not a finite number");
  EXPECT_EQ(error_of("[drone]\nmass_without_battery_g = -inf\n"),
            "f.toml:2:26: drone.mass_without_battery_g: -inf is not a finite number");
  EXPECT_EQ(error_of("[drone]\nmass_without_battery_g = 0\n"),
            "f.toml:2:26: drone.mass_without_battery_g: 0 is out of range, must be in (0, 1000000]");
  EXPECT_EQ(
      error_of("[drone]\nrotors = 4\nrotors = 5\n"),
      "f.toml:3:10: not valid TOML: Error while parsing key-value pair: cannot redefine existing integer 'rotors'");
  EXPECT_EQ(error_of("[drone\n"),
            "f.toml:1:7: not valid TOML: Error while parsing table header: expected ']', saw '\\n'");
  EXPECT_EQ(error_of("[drone]\npropulsion = \"blade\"\n"),
            "f.toml:2:14: drone.propulsion: 'blade' is not one of: momentum, data");
  EXPECT_EQ(error_of("[drone]\nmass_without_battery_g = 5863\n[drone.frame]\nmass_g = 1\n"),
            "f.toml:2:26: drone.mass_without_battery_g: give mass_without_battery_g or a build-up ([drone.parts] "
            "and [drone.frame]), not both");
  EXPECT_EQ(error_of("[drone.parts]\nmotor = \"m\"\nmotor_g = 3\nesc_g = 1\n[drone.frame]\nmass_g = 1\n"),
            "f.toml:3:11: drone.parts.motor_g: give motor (a catalogue id) or motor_g, not both");
  EXPECT_EQ(error_of("[drone.parts]\nmotor_g = 3\n[drone.frame]\nmass_g = 1\n"),
            "f.toml:1:1: drone.parts.esc: missing: give esc (a catalogue id) or esc_g");
  EXPECT_EQ(error_of("[drone.parts]\nesc_g = 3\n[drone.frame]\nmodel = \"fixed\"\nhub_g = 1\nmass_g = 2\n"),
            "f.toml:5:9: drone.frame.hub_g: only with model = \"from-diameter\"");
  EXPECT_EQ(error_of("[drone]\npayload_g = 3000\nwater_g = 1000\n"),
            "f.toml:2:13: drone.payload_g: give payload_g or device_g and water_g, not both");
  EXPECT_EQ(error_of("[battery]\ncells = 6\n"),
            "f.toml:2:9: battery.cells: 6 cells, but the thesis-12s line is for 12 cells");
  EXPECT_EQ(error_of("[battery]\nfamily = \"catalog\"\nintercept_g = 100\n"),
            "f.toml:3:15: battery.intercept_g: an explicit mass line needs family = \"line\", not \"catalog\"");
  EXPECT_EQ(error_of("[battery]\nintercept_g = 100\n"), "f.toml:1:1: battery.slope_g_per_mAh: missing required key");
  EXPECT_EQ(error_of("[physics]\ndepth_of_discharge = 0.9\n[battery]\ndepth_of_discharge = 0.8\n"),
            "f.toml:4:22: battery.depth_of_discharge: set depth_of_discharge in [battery] or in [physics], not both");
}

TEST(SweepSection, ReadsPropellersCapacitiesAndTargets) {
  const auto f = parse_ok(R"(
[sweep]
targets_min = [30, 40.5]
curve = true
propellers = [
  { diameter_in = 24, pitch_in = 7.7, max_thrust_g = 8000, mass_g = 80 },
  { combination = "c1" },
]
[sweep.capacities]
start_mAh = 2000
stop_mAh = 5000
step_mAh = 1500
)");
  ASSERT_TRUE(f.sweep.has_value());
  const auto& s = *f.sweep;
  ASSERT_EQ(s.propellers.size(), 2u);
  EXPECT_EQ(*s.propellers[0].max_thrust_g, 8000);
  EXPECT_EQ(*s.propellers[0].mass_g, 80);
  EXPECT_EQ(s.propellers[1].combination, "c1");
  EXPECT_FALSE(s.propellers[1].diameter_in.has_value());
  EXPECT_TRUE(f.needs_catalog());
  EXPECT_EQ(s.targets_min, (std::vector<double>{30, 40.5}));
  EXPECT_TRUE(s.curve);
  EXPECT_EQ(s.capacities_mAh(), (std::vector<double>{2000, 3500, 5000}));
  // The thesis's grid has exactly 49 capacities ending on 50 000 mAh.
  SweepSpec thesis;
  ASSERT_EQ(thesis.capacities_mAh().size(), 49u);
  EXPECT_EQ(thesis.capacities_mAh().back(), 50000);
}

TEST(SweepSection, BadInputsNameFileLineColumnKeyAndRule) {
  EXPECT_EQ(error_of("[sweep]\n"), "f.toml:1:1: sweep.propellers: missing: a sweep needs at least one propeller");
  EXPECT_EQ(error_of("[sweep]\npropellers = [{ diameter_in = 24 }]\n"),
            "f.toml:2:15: sweep.propellers[0].pitch_in: missing required key");
  EXPECT_EQ(error_of("[sweep]\npropellers = [{ diameter_in = 24, pitch_in = 7.7, pich = 3 }]\n"),
            "f.toml:2:58: sweep.propellers[0].pich: unknown key");
  EXPECT_EQ(error_of("[sweep]\npropellers = [{ diameter_in = \"24\", pitch_in = 7.7 }]\n"),
            "f.toml:2:31: sweep.propellers[0].diameter_in: expected a number, found a string");
  EXPECT_EQ(error_of(std::string(kSweep) + "[sweep.capacities]\nstart_mAh = 5000\nstop_mAh = 2000\n"),
            "f.toml:6:12: sweep.capacities.stop_mAh: 2000 is below start_mAh = 5000");
  EXPECT_EQ(error_of(std::string(kSweep) + "[sweep.capacities]\nstep_mAh = 0\n"),
            "f.toml:5:12: sweep.capacities.step_mAh: 0 is out of range, must be in (0, 10000000]");
  EXPECT_EQ(error_of(std::string(kSweep) + "targets_min = [30, -5]\n"),
            "f.toml:4:20: sweep.targets_min: -5 is out of range, must be in (0, 10000]");
  EXPECT_EQ(error_of(std::string(kSweep) + "targets_min = []\n"),
            "f.toml:4:15: sweep.targets_min: no targets: give at least one, or curve = true");
  EXPECT_EQ(error_of(std::string("[drone]\npropulsion = \"data\"\n") + kSweep),
            "f.toml:5:15: sweep.propellers[0].combination: propulsion = \"data\" needs a catalogue combination for "
            "every propeller");
  EXPECT_EQ(error_of("[sweep]\npropellers = [{ combination = \"c\", diameter_in = 24 }]\n"),
            "f.toml:2:50: sweep.propellers[0].diameter_in: the combination gives the propeller and its maximum thrust; "
            "drop this key");
}

}  // namespace
}  // namespace heliodrone
