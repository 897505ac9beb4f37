// heliodrone validate tables / flights, run as a user would: the documented JSON keys,
// the thesis model's known miss on the DJI aircraft, and bad input.
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace heliodrone::cli::testing {
namespace {

namespace fs = std::filesystem;
const std::string kDji = std::string(HELIODRONE_SHARED_DIR) + "/validation/dji-payload-flight-time.csv";

TEST(ValidateCli, TablesJsonHasEveryModelWithFractions) {
  const auto dir = scratch_dir("validate");
  const auto r = run_heliodrone(dir, "validate tables --no-apc --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("models"));
  std::vector<std::string> names;
  for (const auto& m : j["models"]) {
    names.push_back(m["name"]);
    for (const char* k : {"median_abs_power_error", "p90_abs_power_error"}) {
      ASSERT_TRUE(m[k].is_number()) << k;
      EXPECT_GE(m[k].get<double>(), 0.0);
      EXPECT_LT(m[k].get<double>(), 1.0) << "fractions, not percent";
    }
    ASSERT_TRUE(m.contains("median_abs_rpm_error"));
    EXPECT_TRUE(m["by_maker"].contains("T-Motor"));
    EXPECT_TRUE(m["by_size_band"].contains(">=28 in"));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"thesis", "data", "motor", "motor-new-motor"}));
  EXPECT_EQ(j["points"], 1268);
}

TEST(ValidateCli, FlightsJsonHasRowsAndEachModel) {
  if (!fs::exists(kDji)) GTEST_SKIP() << "no " << kDji;
  const auto dir = scratch_dir("validate");
  const auto r = run_heliodrone(dir, "validate flights '" + kDji + "' --no-apc --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 15u);
  for (const char* k : {"product", "takeoff_mass_g", "published_min", "predicted_min", "error"}) {
    EXPECT_TRUE(j["rows"][0].contains(k)) << k;
  }
  EXPECT_EQ(j["rows"][0]["published_min"], 22.0);
  ASSERT_TRUE(j["median_abs_error"].is_number());
  EXPECT_LT(j["median_abs_error"].get<double>(), 1.0);
  bool saw_thesis = false;
  for (const auto& m : j["models"]) {
    EXPECT_EQ(m["rows"].size(), 15u) << m["name"];
    if (m["name"] == "thesis") {
      saw_thesis = true;
      // The starting point: the thesis's hover time is optimistic by about 20 %.
      EXPECT_NEAR(m["median_error"].get<double>(), 0.21, 0.02);
      for (const auto& row : m["rows"]) EXPECT_GT(row["error"].get<double>(), 0.0);
    }
  }
  EXPECT_TRUE(saw_thesis);
  // The optimiser's leaf state (model/flight_model.hpp) under the thesis models is the thesis
  // prediction row for row; under data it flies the median-power stand-in table, which for the
  // single-pack Matrice 100 is the validation's median-power figure at the same usable share
  // (within 3 %: the median of an even count of tables is interpolated). The Matrice 600's six
  // packs in parallel are one string to the optimiser (its resistance six times too high).
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& m : j["models"]) by_name[m["name"].get<std::string>()] = m;
  ASSERT_TRUE(by_name.count("optimiser-thesis") && by_name.count("optimiser-data") && by_name.count("optimiser-motor"));
  for (std::size_t i = 0; i < 15; ++i) {
    EXPECT_NEAR(by_name["optimiser-thesis"]["rows"][i]["predicted_min"].get<double>(),
                by_name["thesis"]["rows"][i]["predicted_min"].get<double>(), 1e-9);
    if (by_name["optimiser-data"]["rows"][i]["product"] != "Matrice 100") continue;
    EXPECT_NEAR(by_name["optimiser-data"]["rows"][i]["predicted_min"].get<double>(),
                by_name["data-dod-default"]["rows"][i]["predicted_min"].get<double>(),
                0.03 * by_name["data-dod-default"]["rows"][i]["predicted_min"].get<double>());
  }
}

TEST(ValidateCli, BadFlightFilesAreRefusedWithTheirPosition) {
  const auto dir = scratch_dir("validate");
  const auto missing = run_heliodrone(dir, "validate flights '" + (dir / "none.csv").string() + "' --no-apc");
  EXPECT_EQ(missing.status, 1) << missing.err;  // a file that cannot be read: an I/O failure (README's table)
  {
    std::ofstream f(dir / "bad.csv");
    f << "product,rotors,propeller_diameter_in,propeller_pitch_in,batteries,cells,battery_capacity_mAh_each,"
         "battery_voltage_v,takeoff_mass_g,flight_time_min\n"
         "X,4,13,4.5,1,6,4500,22.2,-5,20\n";
  }
  const auto bad = run_heliodrone(dir, "validate flights '" + (dir / "bad.csv").string() + "' --no-apc");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.csv:2:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("takeoff_mass_g"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

}  // namespace
}  // namespace heliodrone::cli::testing
