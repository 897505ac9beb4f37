// heliodrone batch as a user runs it: records equal `heliodrone design` case by case; a batch
// killed at any point and resumed has every case exactly once; Ctrl-C stops cleanly; shards
// merge into the unsharded output; MPI ranks give the local answer; bad studies are refused
// before anything runs.
#include <random>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "batch/batch_mpi.hpp"
#include "batch_test_support.hpp"
#include "cli/cli_runner.hpp"

namespace heliodrone::batch {
namespace {

using cli::testing::run_heliodrone;
using testing::Child;
using testing::kCorpus;
using testing::kSource;
using testing::records;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::string q(const fs::path& p) { return fmt::format("'{}'", p.string()); }

// The reference output of a corpus study (--jobs 1), made once per test process.
const fs::path& reference(const std::string& study) {
  static std::map<std::string, fs::path> made;
  auto it = made.find(study);
  if (it != made.end()) return it->second;
  // Per process: CTest runs the tests of this file in parallel processes.
  const fs::path dir = fs::path(::testing::TempDir()) / fmt::format("batch-reference-{}-{}", study, getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = run_heliodrone(dir, "batch " + q(kCorpus / study) + " --out " + q(dir / "out"));
  EXPECT_EQ(r.status, 0) << r.err;
  return made[study] = dir / "out";
}

// Every case exactly once, in case order, each as in the reference.
void expect_complete(const fs::path& out, const fs::path& ref) {
  const auto got = records(out / "cases.jsonl");
  const auto want = records(ref / "cases.jsonl");
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i]["case"], i);
    EXPECT_EQ(got[i], want[i]) << "case " << i;
  }
}

TEST(BatchCli, RecordsEqualTheSameCasesRunOneByOneThroughDesign) {
  for (const char* study : {"one-by-one.toml", "case-list.toml"}) {
    const auto recs = records(reference(study) / "cases.jsonl");
    const fs::path dir = testing::fresh_dir(study);
    const std::string nlp = std::string(study) == "case-list.toml" ? " --nlp none" : "";
    for (const auto& rec : recs) {
      std::string sets;
      for (const auto& [k, v] : rec["inputs"].items()) sets += " --set '" + k + "=" + v.dump() + "'";
      const auto r = run_heliodrone(dir, "design " + q(kSource / "formulations" / "thesis-40min.toml") + sets + nlp +
                                             " --no-explain --format json");
      ASSERT_EQ(r.status, 0) << r.err;
      const json d = json::parse(r.out);
      EXPECT_EQ(rec["status"], d["status"]);
      EXPECT_EQ(rec["objective"]["value"], d["objective"]["value"]) << rec["inputs"];
      for (const auto& [k, v] : rec["design"].items()) EXPECT_EQ(v, d["design"][k]) << k;
      EXPECT_EQ(rec["performance"], d["design"]["performance"]) << rec["inputs"];
      for (const auto& c : d["design"]["constraints"]) {
        const auto& x = rec["constraints"][c["name"].get<std::string>()];
        EXPECT_EQ(x["value"], c["value"]) << c["name"];
        EXPECT_EQ(x["active"], c["active"]) << c["name"];
      }
    }
  }
}

TEST(BatchCli, KilledAtRandomPointsAndResumedEveryCaseIsThereExactlyOnce) {
  const fs::path& ref = reference("kill.toml");
  const std::size_t n = records(ref / "cases.jsonl").size();
  std::mt19937 rng(2024);
  // Each trial kills (SIGKILL) a batch of 2 workers when its ledger holds k records (k = 0: at
  // once, before it has read the study), then resumes it, possibly killing it again.
  const std::vector<std::vector<std::size_t>> trials = {
      {0},
      {std::uniform_int_distribution<std::size_t>(1, n / 3)(rng)},
      {std::uniform_int_distribution<std::size_t>(n / 3, 2 * n / 3)(rng)},
      {std::uniform_int_distribution<std::size_t>(2, n / 4)(rng),
       std::uniform_int_distribution<std::size_t>(n / 2, n - 3)(rng)}};
  int mid_run = 0;  // kills that landed before the batch finished (a late one just finds it done)
  for (const auto& kills : trials) {
    const fs::path dir = testing::fresh_dir("kill-" + std::to_string(kills.front()));
    const fs::path out = dir / "out";
    bool first = true;
    for (std::size_t k : kills) {
      std::vector<std::string> args{"batch", (kCorpus / "kill.toml").string(), "--jobs", "2", "--out", out.string()};
      if (!first) args.push_back("--resume");
      first = false;
      Child c(args, dir);
      if (k > 0) testing::wait_for_lines(c, out / "cases.jsonl", k);
      c.signal(SIGKILL);
      const int status = c.wait();
      EXPECT_TRUE(WIFSIGNALED(status) || WIFEXITED(status));
      mid_run += !fs::exists(out / "cases.csv");
      if (fs::exists(out / "cases.jsonl")) {
        EXPECT_LE(testing::complete_lines(out / "cases.jsonl"), n);
      }
    }
    const auto r = run_heliodrone(dir, "batch " + q(kCorpus / "kill.toml") + " --jobs 2 --resume --out " + q(out));
    ASSERT_EQ(r.status, 0) << r.err;
    expect_complete(out, ref);
    EXPECT_TRUE(fs::exists(out / "cases.csv"));
  }
  EXPECT_GE(mid_run, 4);
}

TEST(BatchCli, AWorkerKilledFromOutsideIsReplacedAndItsCaseRecordedAsFailed) {
  const fs::path& ref = reference("kill.toml");
  const fs::path dir = testing::fresh_dir("worker");
  const fs::path out = dir / "out";
  Child c({"batch", (kCorpus / "kill.toml").string(), "--jobs", "2", "--out", out.string()}, dir);
  testing::wait_for_lines(c, out / "cases.jsonl", 5);
  std::ifstream children(fmt::format("/proc/{}/task/{}/children", c.pid(), c.pid()));
  pid_t worker = 0;
  children >> worker;
  ASSERT_GT(worker, 0) << "no worker process found";
  ::kill(worker, SIGKILL);  // as the kernel's OOM killer would
  const int status = c.wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cli::testing::slurp(dir / "stderr");
  const auto got = records(out / "cases.jsonl");
  const auto want = records(ref / "cases.jsonl");
  ASSERT_EQ(got.size(), want.size());
  int failed = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i]["case"], i);
    if (got[i]["status"] == "failed") {
      ++failed;
      EXPECT_NE(got[i]["message"].get<std::string>().find("ended by signal 9"), std::string::npos) << got[i]["message"];
    } else {
      EXPECT_EQ(got[i], want[i]);
    }
  }
  EXPECT_LE(failed, 1);
}

TEST(BatchCli, ControlCStopsAfterTheRunningCasesAndLeavesAResumableLedger) {
  const fs::path& ref = reference("kill.toml");
  const fs::path dir = testing::fresh_dir("sigint");
  const fs::path out = dir / "out";
  {
    Child c({"batch", (kCorpus / "kill.toml").string(), "--jobs", "2", "--out", out.string()}, dir);
    testing::wait_for_lines(c, out / "cases.jsonl", 5);
    c.signal(SIGINT);
    const int status = c.wait();
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);  // ends by SIGINT: 130 in a shell
    EXPECT_EQ(WTERMSIG(status), SIGINT);
    EXPECT_NE(cli::testing::slurp(dir / "stdout").find("rerun with --resume"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(out / "cases.csv"));
  const auto partial = records(out / "cases.jsonl");
  EXPECT_GE(partial.size(), 5u);
  EXPECT_LT(partial.size(), records(ref / "cases.jsonl").size());
  const auto r = run_heliodrone(dir, "batch " + q(kCorpus / "kill.toml") + " --resume --out " + q(out));
  ASSERT_EQ(r.status, 0) << r.err;
  expect_complete(out, ref);
}

std::string without_seconds_column(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  int col = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      if (ch == ',' && !quoted) {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += ch;
      }
    }
    cells.push_back(cell);
    if (col < 0) col = static_cast<int>(std::find(cells.begin(), cells.end(), "seconds") - cells.begin());
    cells.erase(cells.begin() + col);
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

TEST(BatchCli, ShardsMergedEqualTheUnshardedRun) {
  const fs::path& ref = reference("one-by-one.toml");
  const fs::path dir = testing::fresh_dir("shards");
  std::string dirs;
  for (int i = 0; i < 3; ++i) {
    const fs::path out = dir / ("shard" + std::to_string(i));
    const auto r = run_heliodrone(
        dir, "batch " + q(kCorpus / "one-by-one.toml") + " --shard " + std::to_string(i) + "/3 --out " + q(out));
    ASSERT_EQ(r.status, 0) << r.err;
    for (const auto& rec : records(out / "cases.jsonl")) EXPECT_EQ(rec["case"].get<int>() % 3, i);
    dirs += fmt::format(" {}", q(out));
  }
  // Not all shards: refused, naming the missing one.
  auto partial =
      run_heliodrone(dir, "batch merge " + q(dir / "shard0") + " " + q(dir / "shard2") + " --out " + q(dir / "x"));
  EXPECT_EQ(partial.status, 2);
  EXPECT_NE(partial.err.find("shard 1/3 is missing"), std::string::npos) << partial.err;
  const auto r = run_heliodrone(dir, "batch merge" + dirs + " --out " + q(dir / "merged"));
  ASSERT_EQ(r.status, 0) << r.err;
  // The summary counts what was merged (not "0 cases on 0 workers").
  const std::size_t n = records(ref / "cases.jsonl").size();
  EXPECT_NE(r.out.find(fmt::format("merged     {} cases from 3 shards", n)), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("0 workers"), std::string::npos) << r.out;
  expect_complete(dir / "merged", ref);
  EXPECT_EQ(without_seconds_column(cli::testing::slurp(dir / "merged" / "cases.csv")),
            without_seconds_column(cli::testing::slurp(ref / "cases.csv")));
}

TEST(BatchCli, MpiWithTwoAndThreeRanksGivesTheRecordsOfOneProcess) {
  if (!mpi_built()) GTEST_SKIP() << "built without MPI";
  const std::string mpirun = HELIODRONE_MPIEXEC;
  if (mpirun.empty() || !fs::exists(mpirun)) GTEST_SKIP() << "no mpirun";
  const fs::path& ref = reference("one-by-one.toml");
  const fs::path dir = testing::fresh_dir("mpi");
  // Root needs OpenMPI's consent; 3 ranks on a 2-core machine need oversubscription.
  const std::string flags = std::string(geteuid() == 0 ? " --allow-run-as-root" : "") + " --oversubscribe";
  for (int ranks : {2, 3}) {
    const fs::path out = dir / ("ranks" + std::to_string(ranks));
    const std::string cmd = "'" + mpirun + "'" + flags + " -n " + std::to_string(ranks) + " '" + HELIODRONE_BINARY +
                            "' batch " + q(kCorpus / "one-by-one.toml") + " --out " + q(out) + " > " +
                            q(dir / "stdout") + " 2> " + q(dir / "stderr");
    const int raw = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cli::testing::slurp(dir / "stderr");
    expect_complete(out, ref);
    EXPECT_NE(cli::testing::slurp(dir / "stdout").find(fmt::format("on {} worker", ranks - 1)), std::string::npos);
  }
}

TEST(BatchCli, AProgressLineOnATerminalAndNothingButErrorsOffIt) {
  const fs::path dir = testing::fresh_dir("progress");
  const auto off = run_heliodrone(dir, "batch " + q(kCorpus / "outcomes.toml") + " --out " + q(dir / "off"));
  ASSERT_EQ(off.status, 0) << off.err;
  EXPECT_EQ(off.err, "");
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1) to give a terminal";
  // script(1) runs the program on a pseudo-terminal: stderr is a tty there.
  const std::string cmd = "script -qec \"'" + std::string(HELIODRONE_BINARY) + "' batch " +
                          q(kCorpus / "outcomes.toml") + " --out " + q(dir / "on") + "\" /dev/null > " + q(dir / "tty");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string tty = cli::testing::slurp(dir / "tty");
  EXPECT_NE(tty.find("\r  3/3 cases, "), std::string::npos) << tty;
  EXPECT_NE(tty.find(" left"), std::string::npos) << tty;
}

TEST(BatchCli, ABadStudyIsRefusedBeforeAnyCaseWithItsPosition) {
  const fs::path dir = testing::fresh_dir("bad");
  const std::string f = (kSource / "formulations" / "thesis-40min.toml").string();
  const std::string head = "[study]\nformulation = \"" + f + "\"\n";
  std::ofstream(dir / "cases.csv") << "design.payload.water_g,design.rotorz\n800,[4]\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {head + "[[study.parameters]]\nkey = \"design.payload.waterg\"\nvalues = [1]\n", "bad.toml:4:7: "},
      {head + "[[study.parameters]]\nkey = \"design.payload.water_g\"\nfrom = 10\nto = 5\nstep = 1\n",
       "bad.toml:6:6: "},
      {head + "[study.doe]\nkind = \"latin-hypercube\"\nsamples = 4\nseed = 1\n[[study.parameters]]\n"
              "key = \"design.payload.water_g\"\ndistribution = \"gaussian\"\n",
       "bad.toml:9:16: "},
      {head + "[study.doe]\nkind = \"case-list\"\ncases_file = \"cases.csv\"\n", "cases.csv:1:24: design.rotorz: "},
  };
  for (const auto& [text, where] : bad) {
    std::ofstream(dir / "bad.toml") << text;
    const auto r = run_heliodrone(dir, "batch " + q(dir / "bad.toml") + " --out " + q(dir / "out"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << "an output folder was made for a refused study";
  }
  const auto help = run_heliodrone(dir, "batch --help");
  EXPECT_NE(help.out.find(mpi_built() ? "mpirun -n K heliodrone batch" : "built without MPI"), std::string::npos);
}

}  // namespace
}  // namespace heliodrone::batch
