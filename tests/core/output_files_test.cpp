// Outputs that are whole or absent (core/output_files.hpp): files appear on commit only, an
// exception or a signal leaves nothing, the staging folders are unique per run, and a folder that
// cannot be written is refused when the files are staged, before any work.
#include "core/output_files.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(::testing::TempDir()) / ("heliodrone-out-" + std::string(info->name()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every entry of a folder, hidden ones included, by name.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputFiles, FilesAppearOnlyOnCommitUnderTheirNames) {
  const fs::path dir = scratch();
  OutputFiles out;
  const fs::path staged = out.stage(dir / "a.txt");
  EXPECT_EQ(staged.filename(), "a.txt");
  EXPECT_EQ(staged.parent_path().parent_path(), fs::absolute(dir).lexically_normal());
  EXPECT_EQ(out.stage(dir / "a.txt"), staged);  // staging twice: the same file
  out.write(dir / "a.txt", "first\n");
  out.write(dir / "sub" / "b.txt", "second\n");  // a folder that is missing is made
  EXPECT_FALSE(fs::exists(dir / "a.txt"));
  EXPECT_FALSE(fs::exists(dir / "sub" / "b.txt"));
  const auto done = out.commit();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(slurp(dir / "a.txt"), "first\n");
  EXPECT_EQ(slurp(dir / "sub" / "b.txt"), "second\n");
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"a.txt", "sub"}));  // no staging folder left
  EXPECT_EQ(entries(dir / "sub"), std::vector<std::string>{"b.txt"});
}

TEST(OutputFiles, WithoutCommitNothingIsLeftNotEvenTheFoldersItMade) {
  const fs::path dir = scratch();
  {
    OutputFiles out;
    out.write(dir / "a.txt", "x");
    out.write(dir / "new" / "deeper" / "b.txt", "y");
    std::ofstream(out.scratch(dir, "tool.log")) << "log";
    EXPECT_FALSE(entries(dir).empty());
  }  // as when an exception unwinds past it
  EXPECT_TRUE(entries(dir).empty());
}

TEST(OutputFiles, AFileStagedButNeverWrittenFailsTheCommitAndLeavesNothing) {
  const fs::path dir = scratch();
  OutputFiles out;
  out.write(dir / "a.txt", "x");
  out.stage(dir / "b.svg");  // as when a plotting program produced nothing
  try {
    out.commit();
    FAIL() << "committed a file that was never written";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kIo);
    EXPECT_NE(e.error().where.file.find("b.svg"), std::string::npos);
  }
  EXPECT_TRUE(entries(dir).empty());
}

TEST(OutputFiles, AFolderThatCannotBeWrittenIsRefusedWhenStaging) {
  const fs::path dir = scratch();
  std::ofstream(dir / "plain-file") << "not a folder";
  OutputFiles out;
  try {
    out.stage(dir / "plain-file" / "out.svg");
    FAIL() << "staged into a regular file";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kIo);
  }
  fs::create_directories(dir / "a-folder");
  EXPECT_THROW(out.stage(dir / "a-folder"), HeliodroneError);  // the output is a folder
  if (geteuid() != 0) {                                        // root writes into read-only folders
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(out.stage(dir / "ro" / "out.svg"), HeliodroneError);
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
}

TEST(OutputFiles, StagingFoldersAreUniquePerRun) {
  const fs::path dir = scratch();
  OutputFiles a, b;
  const fs::path sa = a.stage(dir / "same.txt"), sb = b.stage(dir / "same.txt");
  EXPECT_NE(sa.parent_path(), sb.parent_path());
  a.write(dir / "same.txt", "a");
  b.write(dir / "same.txt", "b");
  b.commit();
  a.commit();
  EXPECT_EQ(slurp(dir / "same.txt"), "a");  // the last commit wins, whole
  EXPECT_EQ(entries(dir), std::vector<std::string>{"same.txt"});
}

// In a child process: stage and write, then the signal arrives mid-run.
void expect_signal_leaves_nothing(int sig) {
  const fs::path dir = scratch();
  std::fflush(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    OutputFiles out;
    out.write(dir / "a.txt", "x");
    out.write(dir / "made" / "b.txt", "y");
    std::ofstream(out.scratch(dir, "tool.log")) << "log";
    kill(getpid(), sig);
    _exit(99);  // not reached: the handler ends the process by the signal
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), sig);  // so a shell reports 128 + sig: 130, 143
  EXPECT_TRUE(entries(dir).empty()) << entries(dir).front();
}

TEST(OutputFiles, SigintAndSigtermRemoveTheStagedFilesAndEndByTheSignal) {
  expect_signal_leaves_nothing(SIGINT);
  expect_signal_leaves_nothing(SIGTERM);
}

TEST(OutputFiles, SignalAfterCommitLeavesTheCommittedFiles) {
  const fs::path dir = scratch();
  std::fflush(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    OutputFiles out;
    out.write(dir / "a.txt", "x");
    out.commit();
    kill(getpid(), SIGTERM);
    _exit(99);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(entries(dir), std::vector<std::string>{"a.txt"});
}

}  // namespace
}  // namespace heliodrone
