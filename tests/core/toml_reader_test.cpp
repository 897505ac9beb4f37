// The checked TOML reader: every accessor's refusal names file:line:column, the key's dotted
// path and the rule; finish() refuses keys nobody read.
#include "core/toml_reader.hpp"

#include <functional>

#include <gtest/gtest.h>

namespace heliodrone {
namespace {

std::string error_of(const std::string& text, const std::function<void(const TomlTable&)>& read) {
  try {
    auto doc = TomlDocument::parse(text, "t.toml");
    read(doc.root());
    doc.finish();
  } catch (const HeliodroneError& e) {
    return e.error().to_string();
  }
  return "(accepted)";
}

TEST(TomlRange, ContainsAndPrintsItsEnds) {
  EXPECT_TRUE(Range::left_open(0, 1).contains(1));
  EXPECT_FALSE(Range::left_open(0, 1).contains(0));
  EXPECT_FALSE(Range::closed(0, 1).contains(std::nan("")));
  EXPECT_EQ(Range::left_open(0, 1).to_string(), "(0, 1]");
  EXPECT_EQ(Range::positive().to_string(), "(0, inf]");
  EXPECT_EQ(Range::any().to_string(), "[-inf, inf]");
}

TEST(TomlReader, ReadsValuesAndFallbacks) {
  auto doc = TomlDocument::parse("a = 2\nb = 2.5\nc = \"x\"\nd = [1, 2.5]\ne = true\n[t]\nf = 3\n", "t.toml");
  auto r = doc.root();
  EXPECT_EQ(r.number("a"), 2.0);  // an integer is a number
  EXPECT_EQ(r.number_or("b", 0), 2.5);
  EXPECT_EQ(r.number_or("zz", 7), 7.0);
  EXPECT_EQ(r.string("c"), "x");
  EXPECT_EQ(r.numbers("d"), (std::vector<double>{1, 2.5}));
  EXPECT_TRUE(r.boolean_or("e", false));
  EXPECT_EQ(r.table("t").integer("f", 0, 5), 3);
  EXPECT_EQ(r.table("t").path(), "t");
  EXPECT_FALSE(r.optional_table("u").has_value());
  EXPECT_NO_THROW(doc.finish());
}

TEST(TomlReader, RefusalsNamePositionKeyAndRule) {
  EXPECT_EQ(error_of("a = 1.5\n", [](const TomlTable& t) { t.integer("a", 0, 9); }),
            "t.toml:1:5: a: expected an integer, found a number");
  EXPECT_EQ(error_of("[s]\na = 12\n", [](const TomlTable& t) { t.table("s").integer_or("a", 1, 0, 9); }),
            "t.toml:2:5: s.a: 12 is out of range, must be in [0, 9]");
  EXPECT_EQ(error_of("a = [1, \"x\"]\n", [](const TomlTable& t) { t.numbers("a"); }),
            "t.toml:1:9: a: expected a number, found a string");
  EXPECT_EQ(error_of("a = [1, inf]\n", [](const TomlTable& t) { t.numbers("a"); }),
            "t.toml:1:9: a: inf is not a finite number");
  EXPECT_EQ(error_of("a = \"z\"\n",
                     [](const TomlTable& t) {
                       t.choice_or("a", "x", {"x", "y"});
                     }),
            "t.toml:1:5: a: 'z' is not one of: x, y");
  EXPECT_EQ(error_of("a = 1\n", [](const TomlTable& t) { t.boolean_or("a", false); }),
            "t.toml:1:5: a: expected true or false, found an integer");
  EXPECT_EQ(error_of("a = 1\n", [](const TomlTable& t) { t.optional_table("a"); }),
            "t.toml:1:5: a: expected a table, found an integer");
  EXPECT_EQ(error_of("[[p]]\nx = 1\n[[p]]\nx = \"a\"\n",
                     [](const TomlTable& t) {
                       for (const auto& p : t.array_of_tables("p")) p.number("x");
                     }),
            "t.toml:4:5: p[1].x: expected a number, found a string");
  EXPECT_EQ(error_of("", [](const TomlTable& t) { t.number("m"); }), "t.toml:1:1: m: missing required key");
}

TEST(TomlReader, FinishRefusesKeysNobodyReadAtAnyDepth) {
  EXPECT_EQ(error_of("a = 1\nb = 2\n", [](const TomlTable& t) { t.number("a"); }), "t.toml:2:5: b: unknown key");
  EXPECT_EQ(error_of("[s]\na = 1\n[s.t]\nc = 3\n",
                     [](const TomlTable& t) {
                       t.table("s").number("a");
                       t.table("s").table("t");
                     }),
            "t.toml:4:5: s.t.c: unknown key");
  // A whole table nobody asked for is one unknown key.
  EXPECT_EQ(error_of("[extra]\nq = 1\n", [](const TomlTable&) {}), "t.toml:1:1: extra: unknown key");
  EXPECT_EQ(error_of("a = 1\n", [](const TomlTable& t) { t.mark_known("a"); }), "(accepted)");
}

TEST(TomlReader, AnUnknownKeySuggestsTheNearestKeyItsTableKnows) {
  // Read keys and keys only asked about (absent, valid) are both candidates; a far one is not.
  auto reader = [](const TomlTable& t) {
    (void)t.number_or("frame_g", 0);
    (void)t.contains("required_flight_time_min");
  };
  EXPECT_EQ(error_of("required_fligh_time_min = 3\n", reader),
            "t.toml:1:27: required_fligh_time_min: unknown key (did you mean 'required_flight_time_min'?)");
  EXPECT_EQ(error_of("frame_kg = 3\n", reader), "t.toml:1:12: frame_kg: unknown key (did you mean 'frame_g'?)");
  EXPECT_EQ(error_of("payload = 3\n", reader), "t.toml:1:11: payload: unknown key");
}

}  // namespace
}  // namespace heliodrone
