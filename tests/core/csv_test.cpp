#include "core/csv.hpp"

#include <algorithm>

#include <gtest/gtest.h>

namespace heliodrone {
namespace {

std::string message_of(const std::string& text) {
  try {
    auto table = CsvTable::parse(text, "t.csv");
    for (const auto& row : table) (void)row.positive("mass_g");
  } catch (const HeliodroneError& e) {
    return e.error().to_string();
  }
  return "";
}

TEST(Csv, ReadsQuotedCellsCommentsAndCrlf) {
  auto table =
      CsvTable::parse("\xEF\xBB\xBF# comment\r\nid,name,mass_g\r\na,\"x, \"\"y\"\"\",12.5\r\n\r\nb,z,3\r\n", "t.csv");
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[0].text("name"), "x, \"y\"");
  EXPECT_DOUBLE_EQ(table[0].number("mass_g"), 12.5);
  EXPECT_EQ(table[0].line(), 3);
  EXPECT_EQ(table[1].line(), 5);
  EXPECT_EQ(table[1].text("id"), "b");
}

TEST(Csv, LoneCarriageReturnsEndLinesAsLfAndCrlfDo) {
  // In earlier versions a file with lone CR line ends (classic Mac OS, some spreadsheet
  // exports) was refused with messages about header columns.
  const std::string lf = "# comment\nid,name,mass_g\na,\"x\ny\",12.5\n\nb,z,3\n";
  std::string cr = lf, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  for (const auto& text : {lf, cr, crlf}) {
    auto table = CsvTable::parse(text, "t.csv");
    ASSERT_EQ(table.size(), 2u);
    EXPECT_EQ(table[0].text("id"), "a");
    EXPECT_DOUBLE_EQ(table[1].number("mass_g"), 3.0);
    EXPECT_EQ(table[0].line(), 3);
    EXPECT_EQ(table[1].line(), 6);  // the quoted line break counts as a line
  }
  EXPECT_EQ(message_of("id,mass_g\ra,1\rb,x\r"), "t.csv:3:3: mass_g: 'x' is not a finite number");
}

TEST(Csv, LastLineWithoutNewlineIsRead) {
  auto table = CsvTable::parse("id,mass_g\na,1\nb,2", "t.csv");
  ASSERT_EQ(table.size(), 2u);
  EXPECT_DOUBLE_EQ(table[1].number("mass_g"), 2.0);
}

TEST(Csv, RejectsNanInfinityTextAndNonPositiveWithPosition) {
  EXPECT_EQ(message_of("id,mass_g\na,nan\n"), "t.csv:2:3: mass_g: 'nan' is not a finite number");
  EXPECT_EQ(message_of("id,mass_g\na,inf\n"), "t.csv:2:3: mass_g: 'inf' is not a finite number");
  EXPECT_EQ(message_of("id,mass_g\na,12g\n"), "t.csv:2:3: mass_g: '12g' is not a finite number");
  EXPECT_EQ(message_of("id,mass_g\na,0\n"), "t.csv:2:3: mass_g: 0 must be greater than 0");
  EXPECT_EQ(message_of("id,mass_g\na,-1\n"), "t.csv:2:3: mass_g: -1 must be greater than 0");
}

TEST(Csv, RejectsMissingColumnAndRaggedRows) {
  EXPECT_EQ(message_of("id,mass\na,1\n"), "t.csv:1: mass_g: missing column in the header");
  EXPECT_EQ(message_of("id,mass_g\na,1,2\n"), "t.csv:2:1: expected 2 fields as in the header, found 3");
  EXPECT_EQ(message_of("id,mass_g\na,\"1\n"), "t.csv:2:3: unterminated quoted field");
}

}  // namespace
}  // namespace heliodrone
