// heliodrone pareto as a user runs it: exit statuses, the formats, --out whole or absent.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

namespace heliodrone::cli::testing {
namespace {

namespace fs = std::filesystem;
const std::string kF = std::string("'") + HELIODRONE_SOURCE_DIR + "/formulations/thesis-40min.toml'";
const std::string kSet =
    " --set 'design.rotors=[4,6,8]' --set design.batteries.capacity_step_mAh=0"
    " --set design.required_flight_time_min=10";

TEST(ParetoCli, UnknownObjectiveExitsTwoAndListsTheValidOnes) {
  const auto dir = scratch_dir("pareto-");
  const auto r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,speed");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'speed' is not an objective"), std::string::npos) << r.err;
  for (const char* name : {"mass", "empty-mass", "cost", "flight-time", "payload", "thrust-margin", "fleet-cost",
                           "field-time", "drones", "devices"}) {
    EXPECT_NE(r.err.find(name), std::string::npos) << name;
  }
  EXPECT_TRUE(r.out.empty());
}

TEST(ParetoCli, JsonCsvAndTable) {
  const auto dir = scratch_dir("pareto-");
  auto r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --points 12 --format json" + kSet);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["objectives"][0]["name"], "mass");
  EXPECT_EQ(j["objectives"][1]["sense"], "maximise");
  EXPECT_EQ(j["objectives"][1]["unit"], "min");
  ASSERT_GE(j["points"].size(), 2u);
  EXPECT_TRUE(j["points"][0]["objectives"].contains("flight-time"));
  EXPECT_EQ(j["points"][0]["status"], "optimal");
  EXPECT_TRUE(j["points"][0]["design"].contains("motor"));
  EXPECT_TRUE(j["points"][0]["reproduce"]["command"].get<std::string>().find("heliodrone design") == 0);
  EXPECT_TRUE(j["hypervolume"]["value"].is_number());
  EXPECT_TRUE(j["hypervolume"]["reference"].contains("mass"));
  EXPECT_TRUE(j["knee"].is_number() || j["knee"].is_null());
  EXPECT_FALSE(j["switch_points"].empty());
  r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --points 12 --format csv" + kSet);
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out.rfind("index,mass_g,flight-time_min,combination", 0), 0u) << r.out.substr(0, 80);
  r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --points 12" + kSet);
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("switch points"), std::string::npos);
  EXPECT_NE(r.out.find("hypervolume"), std::string::npos);
}

TEST(ParetoCli, APointsCommandReRunsItWithTheCatalogueGivenOnTheCommandLine) {
  // A formulation away from its catalogue, which --catalog names: the point's reproduce command,
  // run through the shell as printed, gives the point's design.
  const auto dir = scratch_dir("pareto-");
  fs::copy_file(fs::path(HELIODRONE_SOURCE_DIR) / "formulations/thesis-40min.toml", dir / "away.toml",
                fs::copy_options::overwrite_existing);
  const std::string f = "'" + (dir / "away.toml").string() + "'";
  const std::string cat = " --catalog '" + std::string(HELIODRONE_SOURCE_DIR) + "/catalog'";
  auto r = run_heliodrone(dir, "pareto " + f + cat + " --objectives mass,flight-time --points 8 --format json" + kSet);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& p = j["points"][j["points"].size() / 2];
  std::string command = p["reproduce"]["command"].get<std::string>();
  ASSERT_EQ(command.rfind("heliodrone design ", 0), 0u) << command;
  EXPECT_NE(command.find("--catalog"), std::string::npos) << command;
  command = command.substr(std::string("heliodrone ").size()) + " --format json";
  r = run_heliodrone(dir, command);
  ASSERT_EQ(r.status, 0) << command << "\n" << r.err;
  const auto d = nlohmann::json::parse(r.out);
  EXPECT_EQ(d["design"]["label"], p["design"]["label"]) << command;
  EXPECT_NEAR(d["design"]["capacity_mAh"].get<double>(), p["design"]["capacity_mAh"].get<double>(),
              1e-6 * p["design"]["capacity_mAh"].get<double>());
}

TEST(ParetoCli, InfeasibleExitsThreeAndWritesNothing) {
  const auto dir = scratch_dir("pareto-");
  const auto out = dir / "front";
  const auto r =
      run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --range flight-time=200: --out '" +
                              out.string() + "'" + kSet);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("infeasible"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "front.json"));
}

TEST(ParetoCli, AFrontStoppedByItsTimeLimitIsPartialAndExitsFour) {
  // The shipped finite front (1000 mAh steps) stopped at once: its points are printed, marked
  // partial on the first line and in JSON, with what stopped it; the same front run to its end
  // is complete with exit 0.
  const auto dir = scratch_dir("pareto-");
  auto r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --time-limit 1e-6");
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_NE(r.out.substr(0, r.out.find('\n')).find("PARTIAL front"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("stopped by the time limit"), std::string::npos) << r.err;
  r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --time-limit 1e-6 --format json");
  EXPECT_EQ(r.status, 4) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "partial");
  EXPECT_EQ(j["partial"]["stopped_by"], "time limit");
  EXPECT_FALSE(j["partial"]["missing"].get<std::string>().empty());
  EXPECT_FALSE(j["listing"]["complete"].get<bool>());
  r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --format json");
  EXPECT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "front");
  EXPECT_TRUE(j["listing"]["complete"].get<bool>());
  EXPECT_EQ(j["listing"]["found"], 50);
}

TEST(ParetoCli, OutWritesTheThreeFilesOrNone) {
  const auto dir = scratch_dir("pareto-");
  const auto out = dir / "front";
  fs::remove_all(out);
  auto r = run_heliodrone(
      dir, "pareto " + kF + " --objectives mass,flight-time --points 10 --out '" + out.string() + "'" + kSet);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"front.json", "front.csv", "front.svg"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  // A file where the folder should be: refused, status 1, nothing written.
  const auto blocked = dir / "blocked";
  fs::remove_all(blocked);
  { std::ofstream(blocked.string()) << "x"; }
  r = run_heliodrone(dir, "pareto " + kF + " --objectives mass,flight-time --points 10 --out '" +
                              (blocked / "sub").string() + "'" + kSet);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(fs::is_regular_file(blocked));
}

}  // namespace
}  // namespace heliodrone::cli::testing
