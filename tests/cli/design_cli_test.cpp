// `heliodrone design` run as a program: the thesis formulations, JSON keys, exit statuses
// (0 design found, 3 infeasible with the constraints named, 2 bad input with file:line:col).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("design_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), "design " + args); }

// Shell-quoted.
std::string q(const std::string& s) {
  std::string r = "'";
  r += s;
  r += "'";
  return r;
}

// A formulation in the scratch folder that uses the shipped catalogue (and the thesis's frame,
// after the body, so the body's line numbers are the file's).
std::string write(const std::string& body) {
  const fs::path file = scratch() / "design.toml";
  std::ofstream(file) << "[formulation]\ncatalog = \"" << HELIODRONE_SOURCE_DIR << "/catalog\"\n"
                      << body << "\n[design.masses]\nframe_g = 1971\n";
  return file.string();
}

std::string formulation(const char* name) { return (fs::path(HELIODRONE_SOURCE_DIR) / "formulations" / name).string(); }

TEST(DesignCli, Thesis40MinutesGivesAFeasibleDesignInJsonWithEveryKey) {
  const auto r = run(q(formulation("thesis-40min.toml")) + " --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_EQ(j["objective"]["name"], "min-mass");
  EXPECT_EQ(j["objective"]["sense"], "minimise");
  for (const char* k : {"motor", "propeller", "esc", "battery", "cells", "capacity_mAh", "rotors", "devices"}) {
    EXPECT_TRUE(j["design"].contains(k)) << k;
  }
  for (const char* k : {"flight_time_min", "auw_g", "hover_power_w", "hover_current_a", "thrust_to_weight"}) {
    EXPECT_TRUE(j["design"]["performance"].contains(k)) << k;
  }
  for (const char* k : {"call", "formulation", "catalog", "alternatives", "excluded", "defaults", "active_tolerance"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["call"]["status"], "ok");
  // The catalogue used is echoed, with where the choice came from.
  EXPECT_NE(j["catalog"]["dir"].get<std::string>().find("catalog"), std::string::npos);
  EXPECT_NE(j["catalog"]["source"].get<std::string>().find("default"), std::string::npos);
  for (const char* k : {"nodes", "nlp_solves", "seconds", "gap", "combinations"})
    EXPECT_TRUE(j["stats"].contains(k)) << k;
  EXPECT_EQ(j["design"]["cells"], 12);
  EXPECT_EQ(j["design"]["rotors"], 4);
  // 40 min reached, in 1000 mAh steps, every constraint held.
  EXPECT_GE(j["design"]["performance"]["flight_time_min"].get<double>(), 40.0);
  EXPECT_EQ(std::fmod(j["design"]["capacity_mAh"].get<double>(), 1000.0), 0.0);
  EXPECT_NEAR(j["design"]["performance"]["auw_g"].get<double>() / 1000.0, j["objective"]["value"].get<double>(), 1e-9);
  bool has_time = false;
  for (const auto& c : j["design"]["constraints"]) {
    EXPECT_LE(c["violation"].get<double>(), 1e-9) << c["name"];
    has_time = has_time || c["name"] == "min_flight_time_min";
  }
  EXPECT_TRUE(has_time);
}

TEST(DesignCli, BranchAndBoundAndEnumerationPickTheSameThesisDesigns) {
  for (const char* f : {"thesis-40min.toml", "thesis-reference.toml"}) {
    const auto a = run(q(formulation(f)) + " --format json --nlp nlopt");
    const auto b = run(q(formulation(f)) + " --format json --solver enumerate");
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    EXPECT_NEAR(ja["objective"]["value"].get<double>(), jb["objective"]["value"].get<double>(), 1e-9) << f;
    EXPECT_LT(ja["stats"]["nlp_solves"].get<long>(), jb["stats"]["nlp_solves"].get<long>()) << f;
  }
}

TEST(DesignCli, TopFiveListsEnumerationsFiveBestWithWhatEachLoses) {
  for (const char* f : {"thesis-40min.toml", "thesis-reference.toml"}) {
    const auto a = run(q(formulation(f)) + " --top 5 --format json");
    const auto b = run(q(formulation(f)) + " --top 5 --solver enumerate --format json");
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    ASSERT_EQ(ja["alternatives"].size(), 5u) << f;
    ASSERT_EQ(jb["alternatives"].size(), 5u) << f;
    for (std::size_t i = 0; i < 5; ++i) {
      const auto &x = ja["alternatives"][i], &y = jb["alternatives"][i];
      EXPECT_EQ(x["design"]["label"], y["design"]["label"]) << f << " #" << i;
      EXPECT_EQ(x["design"]["capacity_mAh"], y["design"]["capacity_mAh"]) << f << " #" << i;
      EXPECT_DOUBLE_EQ(x["objective"].get<double>(), y["objective"].get<double>());
      EXPECT_NEAR(x["loses_by"].get<double>(),
                  std::abs(x["objective"].get<double>() - ja["alternatives"][0]["objective"].get<double>()), 1e-12);
    }
    EXPECT_EQ(ja["alternatives"][0]["design"]["label"], ja["design"]["label"]);
  }
}

TEST(DesignCli, AStandAloneMinCostFormulationReturnsADesign) {
  const auto file = write(R"(
[design]
objective = "min-cost"
required_flight_time_min = 35
rotors = [4, 6, 8]
)");
  const auto r = run(q(file) + " --format json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["objective"]["unit"], "USD");
  EXPECT_NEAR(j["objective"]["value"].get<double>(), j["design"]["performance"]["cost_usd"].get<double>(), 1e-9);
  EXPECT_FALSE(j["design"]["price_notes"].empty());
}

TEST(DesignCli, SetOverridesAKeyAndBadOverridesAreRefusedByName) {
  const auto a = run(q(formulation("thesis-40min.toml")) + " --set design.payload.water_g=1200 --format json");
  ASSERT_EQ(a.status, 0) << a.err;
  const auto j = nlohmann::json::parse(a.out);
  EXPECT_NEAR(j["design"]["performance"]["payload_g"].get<double>(), 3200, 1e-9);
  EXPECT_EQ(j["formulation"]["overrides"]["design.payload.water_g"], "1200");
  const auto bad = run(q(formulation("thesis-40min.toml")) + " --set design.payload.water_g=-5");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("(override): design.payload.water_g"), std::string::npos) << bad.err;
  const auto unknown = run(q(formulation("thesis-40min.toml")) + " --set design.payload.water_gram=5");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("unknown key"), std::string::npos) << unknown.err;
  // A bare word is a string, quoted or not; text that is neither TOML nor a word is refused.
  const auto bare = run(q(formulation("thesis-40min.toml")) + " --set design.objective=min-cost --format json");
  const auto quoted = run(q(formulation("thesis-40min.toml")) + " --set 'design.objective=\"min-cost\"' --format json");
  ASSERT_EQ(bare.status, 0) << bare.err;
  ASSERT_EQ(quoted.status, 0) << quoted.err;
  EXPECT_EQ(nlohmann::json::parse(bare.out)["objective"], nlohmann::json::parse(quoted.out)["objective"]);
  EXPECT_EQ(nlohmann::json::parse(bare.out)["objective"]["name"], "min-cost");
  const auto junk = run(q(formulation("thesis-40min.toml")) + " --set 'design.objective=min cost'");
  EXPECT_EQ(junk.status, 2);
  EXPECT_NE(junk.err.find("is not a TOML value"), std::string::npos) << junk.err;
}

TEST(DesignCli, InfeasibleProblemExitsThreeAndNamesTheConstraint) {
  const auto file = write(R"(
[design]
objective = "min-mass"
required_flight_time_min = 40
[design.batteries]
families = ["thesis-12s"]
[design.constraints]
max_auw_g = 3000
)");
  const auto r = run(q(file) + " --format json");
  ASSERT_EQ(r.status, 3) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "infeasible");
  EXPECT_TRUE(j["design"].is_null());
  ASSERT_FALSE(j["infeasible_constraints"].empty());
  EXPECT_NE(j["infeasible_constraints"].dump().find("max_auw_g"), std::string::npos) << j["infeasible_constraints"];
  // What relaxing each constraint alone does: only the all-up mass limit helps, and the smallest
  // limit that does is the lightest design's all-up mass.
  bool auw = false;
  for (const auto& rel : j["relaxations"]) {
    if (rel["constraint"] == "max_auw_g") {
      auw = true;
      EXPECT_TRUE(rel["alone_makes_feasible"].get<bool>());
      ASSERT_FALSE(rel["smallest_limit"].is_null());
      EXPECT_NEAR(rel["smallest_limit"].get<double>(), rel["design"]["performance"]["auw_g"].get<double>(),
                  2e-4 * rel["smallest_limit"].get<double>());
    } else {
      EXPECT_FALSE(rel["alone_makes_feasible"].get<bool>()) << rel["constraint"];
    }
  }
  EXPECT_TRUE(auw);
}

TEST(DesignCli, BadFormulationsExitTwoWithFileLineColumn) {
  struct Case {
    const char* body;
    const char* expect;
  };
  const Case cases[] = {
      {"[design]\nobjective = \"fastest\"\n", ":4:13"},
      {"[design]\nobjective = \"min-mass\"\n", "required_flight_time_min"},
      {"[design]\nrotors = [4, 4]\n", ":4:10"},
      {"[design]\n[design.constraints]\nthrust_to_weigth = 2\n", "design.toml:5:"},
      {"[design]\n[design.batteries]\ncapacity_min_mAh = 5000\ncapacity_max_mAh = 100\n", "design.toml:6:"},
      {"[design]\n[design.motors]\nids = [\"no-such-motor\"]\n", "no-such-motor"},
  };
  for (const auto& c : cases) {
    const auto r = run(q(write(c.body)));
    EXPECT_EQ(r.status, 2) << c.body << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.body << "\n" << r.err;
  }
  const auto r = run(q(formulation("thesis-40min.toml")) + " --solver simplex");
  EXPECT_EQ(r.status, 2);
}

}  // namespace
