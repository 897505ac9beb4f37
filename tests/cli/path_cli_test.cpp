// `heliodrone path` run as a program: the JSON keys, the device sweep, drawings and timelines,
// importing a layout with --field, and bad input giving its message and exit status.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "field/field.hpp"
#include "field/field_io.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;
using heliodrone::cli::testing::slurp;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("path_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), args); }

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p.string();
}

const std::string kThesisField = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml";

TEST(PathCli, JsonHasTheDocumentedKeysAndTheThesisNumbers) {
  auto r = run("path '" + kThesisField + "' --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"water_per_device_l", "airborne_s", "idle_per_set_s", "total_s", "charging_s", "cycles",
                          "drones_needed", "sets", "legs", "distance_m"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_NEAR(j["water_per_device_l"].get<double>(), 9.04, 0.015);
  EXPECT_NEAR(j["idle_per_set_s"].get<double>(), 83, 5);
  EXPECT_NEAR(j["total_s"].get<double>(), 38760, 0.05 * 38760);
  EXPECT_EQ(j["sets"].get<int>(), 135);
  EXPECT_EQ(j["charging_s"].get<double>(), 0);
}

TEST(PathCli, OptionsReplaceTheFormulationsPath) {
  auto r = run("path '" + kThesisField +
               "' --format json --water-l 0.8 --charging --devices 4 --drones 1 --scenario central");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["total_s"].get<double>(), 64680, 0.05 * 64680);
  EXPECT_NEAR(j["charging_s"].get<double>(), 7 * 3600, 0.05 * 7 * 3600);
  auto two = nlohmann::json::parse(run("path '" + kThesisField + "' --format json --drones 2").out);
  EXPECT_EQ(two["drones"].get<int>(), 2);
  EXPECT_LT(two["total_s"].get<double>(),
            0.6 * nlohmann::json::parse(run("path '" + kThesisField + "' --format json").out)["total_s"].get<double>());
}

TEST(PathCli, SweepMarksTheLargestDeviceCountKeepingTheBuffer) {
  auto r = run("path '" + kThesisField + "' --sweep-devices 1..6");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line, marked;
  while (std::getline(lines, line)) {
    if (line.find("<- largest") != std::string::npos) marked = line;
  }
  ASSERT_FALSE(marked.empty()) << r.out;
  EXPECT_EQ(std::stoi(marked), 4);
  auto j = nlohmann::json::parse(run("path '" + kThesisField + "' --sweep-devices 3..5 --format json").out);
  EXPECT_EQ(j["best_devices"].get<int>(), 4);
  EXPECT_EQ(j["rows"].size(), 3u);
}

TEST(PathCli, WritesTheDrawingAndTheTimeline) {
  const fs::path svg = scratch() / "path.svg", csv = scratch() / "timeline.csv";
  auto r =
      run("path '" + kThesisField + "' --svg '" + svg.string() + "' --timeline '" + csv.string() + "' --scenario cart");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string s = slurp(svg);
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  for (const char* part : {"Legend", "transport", "docking", "refill", "#8e24aa", "#1565c0", "#2e7d32", "</svg>"}) {
    EXPECT_NE(s.find(part), std::string::npos) << part;
  }
  const std::string t = slurp(csv);
  EXPECT_EQ(t.rfind("t_s,duration_s,drone,day,set,event,leg,device,heliostat", 0), 0u);
  int cleans = 0;
  std::istringstream lines(t);
  std::string line;
  while (std::getline(lines, line)) cleans += line.find(",clean-start,") != std::string::npos;
  EXPECT_EQ(cleans, 540);
}

TEST(PathCli, FieldOptionImportsALayout) {
  heliodrone::HeliopodParams p;
  p.heliostats = 120;
  auto f = heliodrone::generate_heliopod_field(p);
  const std::string layout = write("field.csv", heliodrone::write_layout_csv(f));
  auto r = run("path '" + kThesisField + "' --field '" + layout + "' --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["heliostats"].get<int>(), 120);
  EXPECT_EQ(j["sets"].get<int>(), 30);
  const std::string sam = write("sam.csv", "0,30\n3,30\n6,30\n9,30\n");
  auto s = nlohmann::json::parse(run("path '" + kThesisField + "' --field '" + sam + "' --format json").out);
  EXPECT_EQ(s["heliostats"].get<int>(), 4);
}

TEST(PathCli, BadInputExitsWithStatusTwoAndNamesTheLine) {
  const std::string bad = write("bad.csv", "id,x,y\n1,0,30\n1,3,30\n");
  auto r = run("path '" + kThesisField + "' --field '" + bad + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv:3:1: id: duplicate id '1' (first on line 2)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  const std::string toml = write("f.toml", "[field]\nheliostats = 10\npod_side_m = 3\n");
  r = run("path '" + toml + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("f.toml:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pod_side_m"), std::string::npos) << r.err;

  const std::string range = write("r.toml", "[path]\ndevices = 0\n");
  r = run("path '" + range + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("r.toml:2"), std::string::npos) << r.err;

  EXPECT_EQ(run("path '" + kThesisField + "' --devices 0").status, 2);
  EXPECT_EQ(run("path '" + kThesisField + "' --scenario truck").status, 2);
  EXPECT_EQ(run("path '" + kThesisField + "' --sweep-devices 6..1").status, 2);
  EXPECT_EQ(run("path '" + kThesisField + "' --field /nonexistent/layout.csv").status, 1);  // cannot be read
}

TEST(PathCli, InfeasibleRunExitsWithStatusThree) {
  // A 30 s battery: not one relocation and the way back to the charger.
  const std::string tiny = write("tiny.toml", "[path]\nflight_time_min = 0.5\n");
  auto r = run("path '" + tiny + "' --charging");
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("more than the battery"), std::string::npos) << r.err;
}

TEST(PathCli, HelpExplainsEveryOption) {
  auto r = run("path --help");
  EXPECT_EQ(r.status, 0);
  for (const char* opt : {"--devices", "--scenario", "--water-l", "--charging", "--drones", "--format", "--svg",
                          "--timeline", "--field", "--sweep-devices", "--order"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  }
}

}  // namespace
