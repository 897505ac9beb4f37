// [field] and [path] of a formulation: each field kind, every [path] key reaching PathParams,
// and refusals naming file, line and key.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "field/field_io.hpp"
#include "formulation/formulation.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text) {
  auto f = parse_formulation(text, "dir/f.toml");
  return f ? std::string() : f.error().to_string();
}

TEST(FieldSection, ThesisFieldFormulationReadsItsChoices) {
  auto f = load_formulation(std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  ASSERT_TRUE(f->field);
  const auto& s = *f->field;
  EXPECT_EQ(s.source, FieldSource::kHeliopod);
  EXPECT_EQ(s.heliopod.heliostats, 540);
  EXPECT_DOUBLE_EQ(s.heliopod.near_pod_side_m, 4.6);
  EXPECT_DOUBLE_EQ(s.heliopod.far_pod_side_m, 6.0);
  EXPECT_DOUBLE_EQ(s.heliopod.mirror_area_m2, 2.23);
  EXPECT_EQ(s.path.devices, 4);
  EXPECT_DOUBLE_EQ(s.path.water_per_device_l, 1.0);
  EXPECT_FALSE(s.path.station.has_value());  // the tower
  EXPECT_DOUBLE_EQ(s.path.energy.flight_time_s(), 2400);
}

TEST(FieldSection, PathKeysReachTheParameters) {
  auto f = parse_formulation(
      "[field]\nkind = \"radial-stagger\"\nheliostats = 300\nheliostat_width_m = 2\nheliostat_height_m = 1.5\n"
      "[path]\nscenario = \"cart\"\ndevices = 3\ndrones = 2\nwater_per_device_l = 0.9\nspeed_m_s = 4\n"
      "takeoff_s = 8\nlanding_s = 12\nrefill_s = 30\nstation_x_m = 5\nstation_y_m = -7\norder = \"zig-zag\"\n"
      "cleaning_period_days = 5\ncharging = true\nhover_power_w = 900\nhover_power_empty_w = 700\nbattery_wh = 1200\n"
      "charge_rate_c = 2\n",
      "f.toml");
  ASSERT_TRUE(f) << f.error().to_string();
  const auto& s = *f->field;
  EXPECT_EQ(s.source, FieldSource::kRadialStagger);
  EXPECT_DOUBLE_EQ(s.radial.mirror_area_m2, 3.0);  // width x height unless given
  EXPECT_EQ(build_field(s).heliostats.size(), 300u);
  const auto& p = s.path;
  EXPECT_EQ(p.scenario, Scenario::kCart);
  EXPECT_EQ(p.devices, 3);
  EXPECT_EQ(p.drones, 2);
  EXPECT_DOUBLE_EQ(p.water_per_device_l, 0.9);
  EXPECT_DOUBLE_EQ(p.speed_m_s, 4);
  EXPECT_DOUBLE_EQ(p.takeoff_s, 8);
  EXPECT_DOUBLE_EQ(p.landing_s, 12);
  EXPECT_DOUBLE_EQ(p.refill_s, 30);
  ASSERT_TRUE(p.station);
  EXPECT_DOUBLE_EQ(p.station->y_m, -7);
  EXPECT_EQ(p.order, VisitOrder::kZigZag);
  EXPECT_EQ(p.cleaning_period_days, 5);
  EXPECT_TRUE(p.charging);
  EXPECT_DOUBLE_EQ(p.energy.hover_power_empty_w, 700);
  EXPECT_DOUBLE_EQ(p.energy.battery_energy_j, 1200 * 3600.0);
  EXPECT_NEAR(p.energy.flight_time_s(), 1200 * 3600.0 / 900, 1e-9);
  EXPECT_DOUBLE_EQ(p.energy.charge_rate_c, 2);
}

TEST(FieldSection, FileKindResolvesAgainstTheFormulationFolder) {
  const fs::path dir = fs::path(::testing::TempDir()) / "field_section_file";
  fs::create_directories(dir / "layouts");
  HeliopodParams hp;
  hp.heliostats = 30;
  std::ofstream(dir / "layouts" / "f.csv") << write_layout_csv(generate_heliopod_field(hp));
  std::ofstream(dir / "f.toml") << "[field]\nkind = \"file\"\nfile = \"layouts/f.csv\"\nmirror_area_m2 = 3\n"
                                   "tower_x_m = 1\ntower_y_m = 2\n";
  auto f = load_formulation((dir / "f.toml").string());
  ASSERT_TRUE(f) << f.error().to_string();
  Field field = build_field(*f->field);
  EXPECT_EQ(field.heliostats.size(), 30u);
  EXPECT_DOUBLE_EQ(field.tower.y_m, 2);
  EXPECT_EQ(field.pods, 5);  // the pod column survives the round trip
}

TEST(FieldSection, BadValuesAreRefusedWithLineAndKey) {
  EXPECT_EQ(error_of("[field]\nheliostats_per_pod = 7\n"),
            "dir/f.toml:2:22: field.heliostats_per_pod: 7 is out of range, must be in [1, 6]");
  EXPECT_NE(error_of("[field]\nkind = \"pods\"\n").find("dir/f.toml:2:8: field.kind: 'pods' is not one of"),
            std::string::npos);
  EXPECT_NE(error_of("[field]\nnear_pod_side_m = 2\n").find("dir/f.toml:2"), std::string::npos);
  EXPECT_NE(error_of("[path]\nscenario = \"truck\"\n").find("dir/f.toml:2:12: path.scenario"), std::string::npos);
  EXPECT_NE(error_of("[path]\nflight_time_min = 40\nhover_power_w = 900\nbattery_wh = 1000\n")
                .find("path.flight_time_min: give either"),
            std::string::npos);
  EXPECT_NE(error_of("[path]\nhover_power_w = 900\n").find("path.battery_wh: missing required key"), std::string::npos);
  EXPECT_NE(error_of("[path]\nstation_x_m = 3\n").find("path.station_y_m"), std::string::npos);
  // A key of another field kind is unknown here.
  EXPECT_NE(error_of("[field]\nkind = \"file\"\nfile = \"x.csv\"\npods_per_row = 3\n").find("dir/f.toml:4"),
            std::string::npos);
  EXPECT_NE(error_of("[path]\nwater_per_device_l = 0\n").find("path.water_per_device_l"), std::string::npos);
}

}  // namespace
}  // namespace heliodrone
