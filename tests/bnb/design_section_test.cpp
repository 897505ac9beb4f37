// Reading [design]: every key lands in DesignSpec, defaults are the thesis's, constraint
// switches take false / true / a number, and the problem built from it honours the filters.
#include <gtest/gtest.h>

#include "bnb/problem.hpp"
#include "formulation/formulation.hpp"
#include "synth/synth.hpp"

namespace heliodrone {
namespace {

TEST(DesignSection, ReadsEveryKey) {
  const auto f = parse_formulation(R"(
[limits]
min_thrust_to_weight = 2.2
[design]
objective = "max-payload"
required_flight_time_min = 35
rotors = [8, 4]
[design.masses]
frame = "from-diameter"
hub_g = 900
tube_g_per_m = 60
fixed_g = 250
[design.payload]
device_g = 1800
water_g = 700
devices = [1, 2]
max_extra_g = 9000
[design.motors]
makers = ["synthetic"]  # case-insensitive
kv_min = 90
kv_max = 200
[design.propellers]
diameter_min_in = 20
diameter_max_in = 32
[design.escs]
current_min_a = 50
[design.batteries]
families = ["catalog", "thesis-12s"]
cells = [12]
capacity_min_mAh = 4000
capacity_max_mAh = 40000
capacity_step_mAh = 1000
[design.pairing]
mode = "rule"
diameter_tolerance_in = 3
[design.constraints]
battery_current = 1.8
motor_current_2to1 = false
esc_current_hover = 0.9
max_auw_g = 25000
)",
                                   "inline.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_TRUE(f->design);
  const DesignSpec& d = *f->design;
  EXPECT_EQ(d.objective, DesignObjective::kMaxPayload);
  EXPECT_EQ(d.rotors, (std::vector<int>{4, 8}));
  EXPECT_TRUE(d.masses.frame_from_diameter);
  EXPECT_EQ(d.masses.hub_g, 900);
  EXPECT_EQ(d.payload.devices, (std::vector<int>{1, 2}));
  EXPECT_EQ(d.payload.max_extra_g, 9000);
  EXPECT_EQ(*d.motors.kv_max, 200);
  EXPECT_EQ(d.motors.makers, std::vector<std::string>{"synthetic"});
  EXPECT_EQ(*d.propellers.diameter_min_in, 20);
  EXPECT_EQ(*d.escs.current_min_a, 50);
  EXPECT_EQ(d.batteries.cells, std::vector<int>{12});
  EXPECT_EQ(d.batteries.capacity_step_mAh, 1000);
  EXPECT_EQ(d.pairing.mode, PairingMode::kRule);
  EXPECT_EQ(d.constraints.limit(Constraint::kBatteryCurrent), 1.8);
  EXPECT_FALSE(d.constraints.on(Constraint::kMotorCurrent2to1));
  EXPECT_EQ(d.constraints.limit(Constraint::kEscCurrentHover), 0.9);
  EXPECT_TRUE(d.constraints.on(Constraint::kMaxAuw));
  EXPECT_DOUBLE_EQ(d.constraints.limit(Constraint::kMaxAuw), 25000.0);
  EXPECT_TRUE(d.constraints.on(Constraint::kMinFlightTime));
  EXPECT_EQ(d.constraints.limit(Constraint::kMinFlightTime), 35);

  // Built against a synthetic catalogue: limits fall back to [limits], filters hold.
  SynthOptions so;
  so.motors = 30;
  so.propellers = 12;
  const Catalog cat = synthesize_catalog(so);
  auto p = bnb::Problem::build(*f, cat);
  ASSERT_TRUE(p) << p.error().to_string();
  EXPECT_DOUBLE_EQ(p->setup().limits.limit(Constraint::kThrustToWeight), 2.2);
  EXPECT_DOUBLE_EQ(p->setup().limits.limit(Constraint::kBatteryCurrent), 1.8);
  EXPECT_FALSE(p->setup().limits.on(Constraint::kMotorCurrent2to1));
  EXPECT_EQ(p->rotors(), (std::vector<int>{4, 8}));
  for (const auto& pair : p->pairs()) {
    EXPECT_GE(pair.diameter_m, 20 * 0.0254 - 1e-12);
    EXPECT_LE(pair.diameter_m, 32 * 0.0254 + 1e-12);
    const Motor* m = cat.find_motor(pair.motor_id);
    ASSERT_NE(m, nullptr);
    EXPECT_GE(m->kv_rpm_per_v, 90);
    EXPECT_LE(m->kv_rpm_per_v, 200);
  }
  for (const auto& e : p->escs()) EXPECT_GE(e.max_current_a, 50);
  for (const auto& fam : p->families()) EXPECT_EQ(fam.family.cells, 12);
  EXPECT_EQ(p->families().size(), 2u);  // the catalogue's 12S fit and the thesis line
}

TEST(DesignSection, DefaultsAreTheThesisOnes) {
  const auto f = parse_formulation("[design.masses]\nframe_g = 1000\n", "inline.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  const DesignSpec& d = *f->design;
  EXPECT_EQ(d.objective, DesignObjective::kMaxFlightTime);
  EXPECT_EQ(d.rotors, std::vector<int>{4});
  EXPECT_EQ(d.payload.device_g, 2000);
  EXPECT_EQ(d.payload.water_g, 1000);
  EXPECT_TRUE(d.constraints.on(Constraint::kThrustToWeight));
  EXPECT_EQ(d.constraints.limit(Constraint::kThrustToWeight), 2.0);
  EXPECT_TRUE(d.constraints.on(Constraint::kBatteryCurrent));
  EXPECT_EQ(d.constraints.limit(Constraint::kBatteryCurrent), 1.5);
  EXPECT_TRUE(d.constraints.on(Constraint::kCellVoltage));
  EXPECT_FALSE(d.constraints.on(Constraint::kMaxAuw));
  EXPECT_FALSE(d.constraints.on(Constraint::kMinFlightTime));
  EXPECT_FALSE(d.constraints.on(Constraint::kMaxCost));
  EXPECT_FALSE(d.constraints.on(Constraint::kMinPayload));
  EXPECT_FALSE(d.batteries.allow_extrapolation);
}

TEST(DesignSection, RefusesInconsistentInputWithItsPosition) {
  const struct {
    const char* text;
    const char* expect;
  } cases[] = {
      {"[design]\nobjective = \"max-screening-score\"\n", "inline.toml:2:13: design.objective"},
      {"[design]\nobjective = \"max-flight-time\"\nscreening_capacities_mAh = [1000]\n", "inline.toml:3:"},
      {"[design]\n[design.masses]\nframe = \"fixed\"\nhub_g = 3\n", "inline.toml:4:"},
      {"[design]\n[design.escs]\nvirtual = true\n[design.masses]\nframe_g = 1\n", "mass_g"},
      {"[design]\n[design.batteries]\nfamilies = [\"lead-acid\"]\n[design.masses]\nframe_g = 1\n", "lead-acid"},
      {"[design]\n[design.constraints]\nthrust_to_weight = 0.5\n[design.masses]\nframe_g = 1\n", "inline.toml:3:"},
      // The frame has no silent default.
      {"[design]\nrotors = [4]\n", "design.masses: missing [design.masses]"},
      {"[design]\n[design.masses]\nfixed_g = 10\n", "design.masses.frame_g: missing required key"},
  };
  for (const auto& c : cases) {
    const auto f = parse_formulation(c.text, "inline.toml");
    ASSERT_FALSE(f) << c.text;
    EXPECT_NE(f.error().to_string().find(c.expect), std::string::npos) << c.text << "\n" << f.error().to_string();
  }
}

}  // namespace
}  // namespace heliodrone
