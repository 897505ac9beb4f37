// The formulation reference names every key the reader accepts and nothing else: the shipped
// docs/reference.md is the generated text; a corpus of formulations that loads cleanly
// holds every documented key; a reader asking for an undocumented key, or checking a number
// against another range, fails as a bug; the defaults the reader falls back to are the
// documented ones.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "batch/study_keys.hpp"
#include "formulation/formulation.hpp"
#include "formulation/reference.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(HELIODRONE_SOURCE_DIR) / "tests" / "formulation" / "corpus";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every key path in a TOML table, as the reference writes them ("a.b[].c").
void collect(const toml::table& t, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& [k, node] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    out.insert(path);
    if (const auto* sub = node.as_table()) collect(*sub, path, out);
    if (const auto* arr = node.as_array()) {
      for (const auto& item : *arr) {
        if (const auto* sub = item.as_table()) collect(*sub, path + "[]", out);
      }
    }
  }
}

std::vector<fs::path> corpus_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kCorpus)) files.push_back(e.path());
  for (const auto& e : fs::directory_iterator(fs::path(HELIODRONE_SOURCE_DIR) / "formulations")) {
    if (e.path().extension() == ".toml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Reference, TheShippedFileIsTheGeneratedText) {
  const std::string shipped = slurp(fs::path(HELIODRONE_SOURCE_DIR) / "docs" / "reference.md");
  EXPECT_EQ(shipped, batch::reference_markdown())  // the formulation reference, then the batch study's
      << "regenerate it: build/heliodrone reference > docs/reference.md";
}

TEST(Reference, EveryDocumentedKeyIsAcceptedByTheReader) {
  std::set<std::string> present;
  for (const auto& file : corpus_files()) {
    const auto f = load_formulation(file.string());
    ASSERT_TRUE(f) << f.error().to_string();
    collect(toml::parse_file(file.string()), "", present);
  }
  // A name of one's own stands for "*".
  std::set<std::string> normalised;
  for (auto p : present) {
    for (const std::string lines : {"design.batteries.lines.", "field.type_areas_m2."}) {
      if (p.rfind(lines, 0) == 0) {
        const auto rest = p.substr(lines.size());
        const auto dot = rest.find('.');
        p = lines + "*" + (dot == std::string::npos ? "" : rest.substr(dot));
      }
    }
    normalised.insert(p);
  }
  for (const auto& k : formulation_keys()) {
    EXPECT_TRUE(normalised.count(k.path)) << k.path << " is documented but no corpus formulation holds it";
  }
  // And nothing the files hold is undocumented (the reader would have refused it anyway).
  for (const auto& p : normalised) EXPECT_NE(find_key_doc(p), nullptr) << p;
}

TEST(Reference, AReaderAskingForAnUndocumentedKeyIsABug) {
  const KeyRegistry only_a = [](std::string_view path) -> std::optional<KeyRule> {
    if (path == "a") return KeyRule{Range::closed(0, 1)};
    return std::nullopt;
  };
  auto doc = TomlDocument::parse("a = 0.5\nb = 2\n", "t.toml", only_a);
  const auto root = doc.root();
  EXPECT_DOUBLE_EQ(root.number("a", Range::closed(0, 1)), 0.5);
  try {
    (void)root.number("b");
    FAIL() << "an undocumented key was read";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInternal);
    EXPECT_NE(e.error().message.find("'b'"), std::string::npos) << e.error().message;
  }
  try {
    (void)root.number("a", Range::closed(0, 2));
    FAIL() << "a range other than the documented one was accepted";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().code, ErrorCode::kInternal);
  }
}

TEST(Reference, TheDefaultsTheReaderTakesAreTheDocumentedOnes) {
  // Formulations that give almost nothing, so the readers fall back to their defaults.
  const char* minimal[] = {
      "[physics]\n[limits]\n[prices]\n[formulation]\n",
      "[design.masses]\nframe_g = 1\n[design.pairing]\nmode = \"rule\"\n",
      "[drone]\n[battery]\n[sweep]\npropellers = [{ diameter_in = 20, pitch_in = 6 }]\n",
      "[field]\n[path]\n[coupled]\n",
      "[field]\nkind = \"radial-stagger\"\n",
  };
  int checked = 0;
  for (const char* text : minimal) {
    const auto f = parse_formulation(text, "minimal.toml");
    ASSERT_TRUE(f) << text << f.error().to_string();
    for (const auto& d : f->defaults) {
      const KeyDoc* doc = find_key_doc(d.path);
      ASSERT_NE(doc, nullptr) << d.path;
      const std::string documented = doc->default_value;
      // Descriptive defaults ("540 (heliopod), 1000 (radial-stagger)") state the value first in
      // one of their comma-separated parts; a few are computed (the file's stem, width x height).
      bool stated = documented.rfind(d.value, 0) == 0;
      std::stringstream parts(documented);
      for (std::string part; std::getline(parts, part, ',');) {
        while (!part.empty() && part.front() == ' ') part.erase(part.begin());
        stated = stated || part.rfind(d.value, 0) == 0;
      }
      const std::string path = doc->path;
      const bool computed = path == "formulation.name" || (path == "field.mirror_area_m2" && d.value == "2.2326");
      if (stated || computed) {
        ++checked;
        continue;
      }
      ADD_FAILURE() << d.path << ": the reader's default is " << d.value << ", the reference says " << documented;
    }
  }
  EXPECT_GE(checked, 60);
}

}  // namespace
}  // namespace heliodrone
