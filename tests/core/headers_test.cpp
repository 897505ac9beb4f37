// Installed headers include each other relatively (include/heliodrone/<concept>/x.hpp must not
// need src/ on the include path): no header under src/ includes "<concept>/..." by the short form
// the sources use. scripts/relative-includes.py rewrites offenders. The umbrella, src/heliodrone.hpp,
// sits where the concept folders do, so its "<concept>/x.hpp" is already relative.
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

TEST(Headers, IncludeEachOtherRelatively) {
  const fs::path src = fs::path(HELIODRONE_SOURCE_DIR) / "src";
  std::set<std::string> concepts;
  for (const auto& e : fs::directory_iterator(src)) {
    if (e.is_directory()) concepts.insert(e.path().filename().string());
  }
  const std::regex include(R"re(#include "([a-z_]+)/)re");
  int headers = 0;
  for (const auto& e : fs::recursive_directory_iterator(src)) {
    if (e.path().extension() != ".hpp") continue;
    ++headers;
    if (e.path().parent_path() == src) continue;
    std::ifstream in(e.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (std::regex_search(line, m, include) && concepts.count(m[1])) {
        ADD_FAILURE() << e.path().string() << ":" << n << ": " << line << " (run scripts/relative-includes.py)";
      }
    }
  }
  EXPECT_GE(headers, 50);
}

}  // namespace
