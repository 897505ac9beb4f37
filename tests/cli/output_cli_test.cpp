// Outputs whole or absent, through the program: `path --svg/--timeline`, `catalog synth --out`
// and the gnuplot plots of `design --out` appear together when the run succeeds and not at all
// when it fails or is interrupted (SIGINT, SIGTERM: the program ends by the signal, so a shell
// reports 130 or 143); an unwritable output is refused before the work; runs into one folder do
// not share temporary files; gnuplot's log is never left behind.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using heliodrone::cli::testing::RunResult;
using heliodrone::cli::testing::slurp;

fs::path scratch() { return heliodrone::cli::testing::scratch_dir("output_cli_"); }

RunResult run(const std::string& args) { return heliodrone::cli::testing::run_heliodrone(scratch(), args); }

// A fresh, empty folder inside the test's scratch folder.
fs::path fresh(const std::string& name) {
  const fs::path p = scratch() / name;
  fs::remove_all(p);
  return p;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

const std::string kField = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-field.toml";

// A path run that is infeasible (a 30 s battery: not one relocation and the way back).
std::string tiny_battery() {
  const fs::path p = scratch() / "tiny-battery.toml";
  std::ofstream(p) << "[path]\nflight_time_min = 0.5\ncharging = true\n";
  return p.string();
}
const std::string kDefault = std::string(HELIODRONE_SOURCE_DIR) + "/formulations/thesis-heliostat-cleaning.toml";

TEST(OutputCli, PathWritesBothFilesAndNothingElse) {
  const fs::path out = fresh("out");
  const RunResult r = run("path '" + kField + "' --svg '" + (out / "p.svg").string() + "' --timeline '" +
                          (out / "t.csv").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(entries(out), (std::vector<std::string>{"p.svg", "t.csv"}));
  EXPECT_NE(slurp(out / "p.svg").find("</svg>"), std::string::npos);
}

TEST(OutputCli, AnUnwritableOutputIsRefusedBeforeTheRunAndTheOtherIsNotWritten) {
  // The run itself would be infeasible (3): status 1 shows the refusal came first.
  const fs::path out = fresh("out");
  fs::create_directories(out);
  std::ofstream(out / "plain-file") << "x";
  const RunResult r = run("path '" + tiny_battery() + "' --svg '" + (out / "p.svg").string() + "' --timeline '" +
                          (out / "plain-file" / "t.csv").string() + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("plain-file: is not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(entries(out), std::vector<std::string>{"plain-file"});
}

TEST(OutputCli, AFailedRunWritesNoFile) {
  const fs::path out = fresh("out");
  const RunResult r = run("path '" + tiny_battery() + "' --svg '" + (out / "p.svg").string() + "'");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(entries(out).empty());
  EXPECT_FALSE(fs::exists(out));  // the folder it made for the output is gone too
}

// Starts `heliodrone args...`, waits until its staging folder exists in `watch` (so it is in its
// computation), sends `sig` and returns the wait status.
int interrupt(const std::vector<std::string>& args, const fs::path& watch, int sig) {
  std::vector<char*> argv;
  std::string bin = HELIODRONE_BINARY;
  argv.push_back(bin.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    execv(argv[0], argv.data());
    _exit(127);
  }
  bool staged = false;
  for (int i = 0; i < 20000 && !staged; ++i) {  // up to 20 s
    for (const auto& name : entries(watch)) staged = staged || name.rfind(".heliodrone-", 0) == 0;
    if (!staged) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(staged) << "no staging folder appeared in " << watch;
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

TEST(OutputCli, SigintAndSigtermCancelCleanlyWithStatus130And143) {
  // 400 000 heliostats: seconds of work, so the signal arrives in the middle of it.
  const fs::path f = scratch() / "big.toml";
  std::ofstream(f) << "[field]\nkind = \"radial-stagger\"\nheliostats = 400000\n[path]\n";
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path out = fresh("out");
    fs::create_directories(out);
    const int status = interrupt(
        {"path", f.string(), "--svg", (out / "p.svg").string(), "--timeline", (out / "t.csv").string()}, out, sig);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exited " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);  // a shell reports 128 + the signal: 130 for SIGINT, 143 for SIGTERM
    EXPECT_TRUE(entries(out).empty()) << entries(out).front();
  }
}

TEST(OutputCli, CatalogSynthWritesSixFilesWholeOrNone) {
  const fs::path out = fresh("cat");
  ASSERT_EQ(run("catalog synth --motors 4 --propellers 3 --out '" + out.string() + "'").status, 0);
  EXPECT_EQ(entries(out), (std::vector<std::string>{"batteries.csv", "combination_points.csv", "combinations.csv",
                                                    "escs.csv", "motors.csv", "propellers.csv"}));
  EXPECT_EQ(run("catalog check '" + out.string() + "'").status, 0);
}

TEST(OutputCli, GnuplotFailureLeavesNoLogAndNoReport) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  // A gnuplot that reports a version but fails to plot.
  const fs::path bin = fresh("fake-bin");
  fs::create_directories(bin);
  std::ofstream(bin / "gnuplot")
      << "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'gnuplot 5.4 patchlevel 4'; exit 0; fi\n"
         "echo 'fake gnuplot: cannot plot' >&2\nexit 1\n";
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const fs::path out = fresh("report");
  const std::string cmd = "env PATH='" + bin.string() + ":/usr/bin:/bin' '" + HELIODRONE_BINARY + "' design '" +
                          kDefault + "' --out '" + out.string() + "' > /dev/null 2> '" + (scratch() / "err").string() +
                          "'";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1) << slurp(scratch() / "err");
  EXPECT_NE(slurp(scratch() / "err").find("fake gnuplot: cannot plot"), std::string::npos) << slurp(scratch() / "err");
  for (const auto& name : entries(out)) ADD_FAILURE() << "left behind: " << name;
}

TEST(OutputCli, EightRunsIntoOneFolderDoNotCollide) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  // With shared temporary names about half of such batches failed ("Cannot load input from
  // field-path.gp"); two batches catch that three times in four. StagingFoldersAreUniquePerRun
  // (core/output_files_test.cpp) is the deterministic check.
  for (int batch = 0; batch < 2; ++batch) {
    SCOPED_TRACE(batch);
    const fs::path out = fresh("shared");
    std::string cmd = "cd '" + scratch().string() + "' && { ";
    for (int i = 0; i < 8; ++i) {
      cmd += "( '" + std::string(HELIODRONE_BINARY) + "' design '" + kDefault + "' --out '" + out.string() +
             "' > /dev/null 2> err" + std::to_string(i) + "; echo $? > status" + std::to_string(i) + " ) & ";
    }
    cmd += "wait; }";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(slurp(scratch() / ("status" + std::to_string(i))), "0\n")
          << slurp(scratch() / ("err" + std::to_string(i)));
    }
    for (const auto& name : entries(out)) {
      EXPECT_EQ(name.find(".heliodrone-"), std::string::npos) << name;
      EXPECT_EQ(name.find(".log"), std::string::npos) << name;
    }
    for (const char* name : {"hover-time.svg", "hover-time.gp", "hover-time.dat", "field-path.svg", "field-path.gp",
                             "field-path.dat", "design.json"}) {
      EXPECT_TRUE(fs::exists(out / name)) << name;
    }
    EXPECT_NE(slurp(out / "field-path.svg").find("</svg>"), std::string::npos);
  }
}

}  // namespace
