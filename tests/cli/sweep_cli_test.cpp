// `heliodrone sweep`, run as a program: output formats, the
// exact JSON keys, and bad input giving its message (file:line:column) and exit status 2.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("sweep_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), args); }

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p.string();
}

const std::string kThesis = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-table-4-4.toml";

const std::set<std::string> kTargetKeys{"target_min",      "diameter_in", "pitch_in", "battery_mAh", "battery_g",
                                        "auw_g",           "rpm",         "power_w",  "current_a",   "torque_nm",
                                        "flight_time_min", "feasible"};

TEST(SweepCli, ThesisSweepTableShowsTable44) {
  const RunResult r = run("sweep '" + kThesis + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("thesis-table-4-4"), std::string::npos);
  EXPECT_NE(r.out.find("battery [mAh]"), std::string::npos);
  EXPECT_NE(r.out.find("22000"), std::string::npos);  // 30 min, 24 in
  EXPECT_NE(r.err.find("note: target 50 min, propeller 24x7.7: unreachable"), std::string::npos);
}

TEST(SweepCli, JsonRowsHaveExactlyTheRowKeys) {
  const RunResult r = run("sweep '" + kThesis + "' --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 20u);
  for (const auto& row : j) {
    std::set<std::string> keys;
    for (const auto& [k, v] : row.items()) keys.insert(k);
    EXPECT_EQ(keys, kTargetKeys);
  }
  EXPECT_EQ(j[0]["target_min"], 30);
  EXPECT_EQ(j[0]["diameter_in"], 24);
  EXPECT_EQ(j[0]["battery_mAh"], 22000);
  EXPECT_NEAR(j[0]["power_w"].get<double>(), 436, 0.005 * 436);
  EXPECT_EQ(j[0]["feasible"], true);
  // 50 min with 24 in is unreachable: nulls, not made-up numbers.
  EXPECT_EQ(j[16]["target_min"], 50);
  EXPECT_TRUE(j[16]["battery_mAh"].is_null());
  EXPECT_EQ(j[16]["feasible"], false);
}

TEST(SweepCli, CurveJsonHasNoTargetAndEveryCapacity) {
  const RunResult r = run("sweep '" + kThesis + "' --curve --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 4u * 49u);
  std::set<std::string> want = kTargetKeys;
  want.erase("target_min");
  for (const auto& row : j) {
    std::set<std::string> keys;
    for (const auto& [k, v] : row.items()) keys.insert(k);
    EXPECT_EQ(keys, want);
  }
}

TEST(SweepCli, TargetsOptionAndCsv) {
  const RunResult r = run("sweep '" + kThesis + "' --targets 30,40 --format csv");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "target_min,diameter_in,pitch_in,battery_mAh,battery_g,auw_g,rpm,power_w,current_a,torque_nm,"
            "flight_time_min,feasible");
  std::getline(in, line);
  EXPECT_EQ(line.rfind("30,24,7.7,22000,6059,14922,", 0), 0u) << line;
  int rows = 1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 8);
  EXPECT_TRUE(r.err.empty()) << r.err;  // every target of 30 and 40 min is reached
}

TEST(SweepCli, HelpExplainsEveryOption) {
  const RunResult r = run("sweep --help");
  ASSERT_EQ(r.status, 0);
  for (const char* opt : {"FORMULATION", "--targets", "--curve", "--format", "--catalog", "table", "csv", "json"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  }
}

void expect_bad(const std::string& args, const std::string& message) {
  const RunResult r = run(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << "stderr: " << r.err << "\nwanted: " << message;
  EXPECT_TRUE(r.out.empty()) << "no partial output: " << r.out;
}

TEST(SweepCli, BadFormulationsGiveTheirPositionAndExitTwo) {
  const std::string sweep = "[sweep]\npropellers = [{ diameter_in = 24, pitch_in = 7.7 }]\n";
  std::string f = write("unknown.toml", "[drone]\nrotors = 4\nmass_g = 5863\n" + sweep);
  expect_bad("sweep '" + f + "'", "heliodrone: " + f + ":3:10: drone.mass_g: unknown key");
  f = write("type.toml", "[drone]\nrotors = 4.5\n" + sweep);
  expect_bad("sweep '" + f + "'", "heliodrone: " + f + ":2:10: drone.rotors: expected an integer, found a number");
  f = write("range.toml", "[battery]\ndepth_of_discharge = 1.4\n" + sweep);
  expect_bad("sweep '" + f + "'",
             "heliodrone: " + f + ":2:22: battery.depth_of_discharge: 1.4 is out of range, must be in (0, 1]");
  f = write("nan.toml", "[drone]\npayload_g = nan\n" + sweep);
  expect_bad("sweep '" + f + "'", "heliodrone: " + f + ":2:13: drone.payload_g: nan is not a finite number");
  f = write("malformed.toml", "[drone\n" + sweep);
  expect_bad("sweep '" + f + "'", "heliodrone: " + f + ":1:7: not valid TOML:");
  f = write("nosweep.toml", "[drone]\nrotors = 4\n");
  expect_bad("sweep '" + f + "'",
             "heliodrone: " + f + ": the formulation has no [sweep] section (the sweep job needs one)");
}

TEST(SweepCli, FilesThatCannotBeReadExitOne) {
  // A file that cannot be read is an I/O failure (1), as the README's table says; a file read
  // and refused is bad input (2).
  const std::string missing = (scratch() / "missing.toml").string();
  RunResult r = run("sweep '" + missing + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("heliodrone: " + missing + ": cannot open formulation file"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  const std::string f =
      write("combo.toml", "[drone]\npropulsion = \"data\"\n[sweep]\npropellers = [{ combination = \"x\" }]\n");
  r = run("sweep '" + f + "' --catalog '" + (scratch() / "no-such-catalog").string() + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("no-such-catalog: the catalogue folder does not exist (chosen by: --catalog)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(SweepCli, BadOptionsExitTwo) {
  expect_bad("sweep '" + kThesis + "' --format xml", "--format");
  expect_bad("sweep '" + kThesis + "' --targets 30,-5", "--targets: target -5 min must be positive");
  expect_bad("sweep", "FORMULATION");
}

TEST(SweepCli, FormulationNamingAComboTheCatalogueLacksExitsTwo) {
  const std::string f =
      write("combo.toml", "[drone]\npropulsion = \"data\"\n[sweep]\npropellers = [{ combination = \"x\" }]\n");
  const RunResult r = run("sweep '" + f + "' --catalog '" + std::string(HELIODRONE_SOURCE_DIR) + "/catalog'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("combination 'x'"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
