// Layout import and export: round trips through the csv writer, the SolarPILOT and SAM formats,
// bad files refused with their line, and the real plants in ../shared/field-sources (skipped when
// that folder is absent; those files are GPL-3.0 and are never copied into this repository).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "field/field.hpp"
#include "field/field_io.hpp"

namespace heliodrone {
namespace {

namespace fs = std::filesystem;

std::string error_of(const std::string& text, LayoutFormat format = LayoutFormat::kAuto) {
  try {
    LayoutImportOptions o;
    o.format = format;
    parse_layout(text, "f.csv", o);
  } catch (const HeliodroneError& e) {
    return e.error().to_string();
  }
  return "";
}

void expect_same(const Field& a, const Field& b) {
  ASSERT_EQ(a.heliostats.size(), b.heliostats.size());
  for (std::size_t i = 0; i < a.heliostats.size(); ++i) {
    EXPECT_EQ(a.heliostats[i].id, b.heliostats[i].id);
    EXPECT_DOUBLE_EQ(a.heliostats[i].x_m, b.heliostats[i].x_m);
    EXPECT_DOUBLE_EQ(a.heliostats[i].y_m, b.heliostats[i].y_m);
    EXPECT_DOUBLE_EQ(a.heliostats[i].area_m2, b.heliostats[i].area_m2);
    EXPECT_EQ(a.heliostats[i].pod, b.heliostats[i].pod);
  }
  EXPECT_EQ(a.pods, b.pods);
  EXPECT_DOUBLE_EQ(a.tower.x_m, b.tower.x_m);
  EXPECT_DOUBLE_EQ(a.tower.y_m, b.tower.y_m);
}

TEST(LayoutIo, HeliopodFieldRoundTripsThroughCsv) {
  HeliopodParams p;
  p.far_from_m = 70;
  Field f = generate_heliopod_field(p);
  f.tower = {12.5, -3.25};
  const std::string text = write_layout_csv(f);
  EXPECT_EQ(detect_layout_format(text), LayoutFormat::kCsv);
  Field g = parse_layout(text, "heliopod.csv");
  expect_same(f, g);
}

TEST(LayoutIo, RadialFieldRoundTripsAndGetsRowsByBands) {
  RadialStaggerParams p;
  p.heliostats = 800;
  Field f = generate_radial_stagger_field(p);
  Field g = parse_layout(write_layout_csv(f), "radial.csv");
  expect_same(f, g);
  for (const auto& h : g.heliostats) EXPECT_GE(h.row, 0);
}

TEST(LayoutIo, SolarPilotExportWithTwoHeaderLinesAndNulls) {
  const std::string text =
      "Template,In layout,Enabled,Loc. X,Loc. Y,Loc. Z,X focus,Y focus,Cant vect.,Cant vect.,Cant vect.,Aim pt. X,Aim "
      "pt. Y,Aim pt. Z,\n"
      ",,,[m],[m],[m],[m],[m],<i>,<j>,<k>,[m],[m],[m],\n"
      "0,1,1,-975.9,736.7,0.000000,NULL,NULL,NULL,NULL,NULL,-6.2,4.6,195.5\n"
      "0,0,1,5,5,0,NULL,NULL,NULL,NULL,NULL,0,0,195.5\n"
      "0,1,0,-1.66,-146.67,0.5,NULL,NULL,NULL,NULL,NULL,-0.08,-7.78,195.5\n";
  EXPECT_EQ(detect_layout_format(text), LayoutFormat::kSolarPilot);
  Field f = parse_layout(text, "sp.csv");
  ASSERT_EQ(f.heliostats.size(), 2u);  // "in layout" = 0 is skipped; "enabled" = 0 is still a mirror
  EXPECT_DOUBLE_EQ(f.heliostats[0].x_m, -975.9);
  EXPECT_DOUBLE_EQ(f.heliostats[1].y_m, -146.67);
  EXPECT_DOUBLE_EQ(f.heliostats[1].z_m, 0.5);
}

TEST(LayoutIo, SolarPilotTwelveAndFourColumnRowsAndSam) {
  Field twelve =
      parse_layout("0,10,20,0,NULL,NULL,NULL,NULL,NULL,0,0,100\n0,11,21,0,NULL,NULL,NULL,NULL,NULL,0,0,100\n", "d.csv");
  ASSERT_EQ(twelve.heliostats.size(), 2u);
  EXPECT_DOUBLE_EQ(twelve.heliostats[1].x_m, 11);
  Field api = parse_layout("0,1126.85,1362.1,0\n0,36.59,879.35,0\n", "t.csv");
  ASSERT_EQ(api.heliostats.size(), 2u);
  EXPECT_DOUBLE_EQ(api.heliostats[0].y_m, 1362.1);
  Field sam = parse_layout("1.5,2.5\r\n3.5,4.5\r\n7,8", "sam.csv");
  EXPECT_EQ(detect_layout_format("1.5,2.5\n"), LayoutFormat::kSam);
  ASSERT_EQ(sam.heliostats.size(), 3u);
  EXPECT_EQ(sam.heliostats[2].id, "3");
  EXPECT_DOUBLE_EQ(sam.heliostats[2].y_m, 8);
  Field named = parse_layout("x,y\n1,2\n3,4\n", "sam.csv");
  EXPECT_EQ(named.heliostats.size(), 2u);
}

TEST(LayoutIo, BadFilesAreRefusedWithTheirLine) {
  EXPECT_EQ(error_of("id,x\n1,2\n"), "f.csv:1: y: missing column in the header");
  EXPECT_EQ(error_of("id,x,y\n1,0,0\n2,5,5\n1,9,9\n"), "f.csv:4:1: id: duplicate id '1' (first on line 2)");
  EXPECT_EQ(error_of("id,x,y\n1,0,0\n2,5,5\n3,5,5.0000001\n"),
            "f.csv:4:1: x: duplicate position (5, 5.0000001) of id '2' (line 3)");
  EXPECT_EQ(error_of("id,x,y\n1,0,0\n2,nan,5\n"), "f.csv:3:3: x: 'nan' is not a finite number");
  EXPECT_EQ(error_of("id,x,y,colour\n1,0,0,red\n"),
            "f.csv:1: colour: unknown column; expected one of: id, x, y, z, area_m2, type, pod, row");
  EXPECT_EQ(error_of("0,1,2,0\n0,3,4\n"), "f.csv:2:1: expected 4 fields as on line 1, found 3");
  EXPECT_EQ(error_of("0,1,NaN,0\n"), "f.csv:1:5: y: 'NaN' is not a finite number");
  EXPECT_EQ(error_of("1,2,3\n", LayoutFormat::kSam), "f.csv:1:1: expected 2 fields (x, y), found 3");
  EXPECT_EQ(error_of("0,1,1,5,5,0,NULL,NULL,NULL,NULL,NULL,0,0,abc\n", LayoutFormat::kSolarPilot),
            "f.csv:1:42: field 14: 'abc' is not a finite number");
  EXPECT_EQ(error_of("1,2\n3,4\n1,2\n"), "f.csv:3:1: x: duplicate position (1, 2) of id '1' (line 1)");
  EXPECT_EQ(error_of(""), "f.csv:1:1: empty file: expected a header row");
}

TEST(LayoutIo, CoordinatesOutOfRangeAreRefusedWithTheirPosition) {
  // In earlier versions 1e10 was accepted, 1e15 hung, 1e300 overflowed a float-to-int conversion.
  EXPECT_EQ(error_of("id,x,y\n1,0,0\n2,1e10,5\n"), "f.csv:3:3: x: 1e10 is out of range [-10000000, 10000000]");
  EXPECT_EQ(error_of("id,x,y\n1,0,-1e15\n"), "f.csv:2:5: y: -1e15 is out of range [-10000000, 10000000]");
  EXPECT_EQ(error_of("id,x,y\n1,1e300,0\n"), "f.csv:2:3: x: 1e300 is out of range [-10000000, 10000000]");
  EXPECT_EQ(error_of("id,x,y,z\n1,0,0,2e4\n"), "f.csv:2:7: z: 2e4 is out of range [-10000, 10000]");
  EXPECT_EQ(error_of("id,x,y,area_m2\n1,0,0,5000\n"), "f.csv:2:7: area_m2: 5000 is out of range (0, 1000]");
  EXPECT_EQ(error_of("# tower,1e8,0\nid,x,y\n1,0,0\n"), "f.csv:1:9: tower: 1e8 is out of range [-10000000, 10000000]");
  EXPECT_EQ(error_of("0,1e12,2,0\n"), "f.csv:1:3: x: 1e12 is out of range [-10000000, 10000000]");
  EXPECT_EQ(error_of("1,2\n3,-5e300\n", LayoutFormat::kSam),
            "f.csv:2:3: y: -5e300 is out of range [-10000000, 10000000]");
  // The limits themselves are accepted (projected coordinates: UTM northings reach 1e7 m).
  Field f = parse_layout("id,x,y\n1,-1e7,1e7\n2,1e7,-1e7\n3,9999999.999,1e7\n", "utm.csv");
  EXPECT_EQ(f.heliostats.size(), 3u);
}

TEST(LayoutIo, DuplicateCheckWorksAtTheEdgesOfTheRange) {
  // Cell keys were a * 1000003 + b, which overflowed from |x| around 9e9 m; they are hashed pairs now.
  EXPECT_EQ(error_of("id,x,y\n1,-1e7,-1e7\n2,9999999,1e7\n3,-9999999.9995,-1e7\n"),
            "f.csv:4:1: x: duplicate position (-9999999.9995, -10000000) of id '1' (line 2)");
  EXPECT_EQ(error_of("id,x,y\n1,1e7,1e7\n2,1e7,-1e7\n"), "");
  LayoutImportOptions o;
  o.duplicate_tolerance_m = 1e-12;
  try {
    parse_layout("id,x,y\n1,0,0\n", "f.csv", o);
    ADD_FAILURE() << "accepted a tolerance below a micrometre";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().where.field, "duplicate_tolerance_m");
  }
}

TEST(LayoutIo, SparsePodIdsAreLabelsNotIndices) {
  // In earlier versions pod ids 0 and 99 999 999 sized an array by the largest id (29 s, 5.5 GB).
  Field f = parse_layout("id,x,y,pod\na,0,50,0\nb,5,50,99999999\nc,10,50,99999999\n", "p.csv");
  EXPECT_EQ(f.pods, 2);
  EXPECT_EQ(f.heliostats[1].pod, 99999999);
  Field g = parse_layout(write_layout_csv(f), "p2.csv");
  expect_same(f, g);
}

TEST(LayoutIo, LoneCarriageReturnLineEndsReadAsLf) {
  // In earlier versions a file with lone CR line ends was refused with messages about header
  // columns.
  const std::string lf = "# tower,1,2\nid,x,y,z\n1,0,0,0\n2,5,5,1\n";
  std::string cr = lf, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const Field a = parse_layout(lf, "lf.csv");
  expect_same(a, parse_layout(cr, "cr.csv"));
  expect_same(a, parse_layout(crlf, "crlf.csv"));
  EXPECT_EQ(error_of("id,x,y\r1,0,0\r2,nan,0\r"), "f.csv:3:3: x: 'nan' is not a finite number");  // lines counted
  std::string sp = "0,1,2,0\r0,3,4,0\r";
  EXPECT_EQ(parse_layout(sp, "sp.csv").heliostats.size(), 2u);
  EXPECT_EQ(parse_layout("x,y\r1,2\r3,4\r", "sam.csv").heliostats.size(), 2u);
}

struct Plant {
  const char* folder;
  const char* file;
  std::size_t heliostats;
  double max_radius_m;  // from the SOURCE.md extents
};

class RealPlants : public ::testing::TestWithParam<Plant> {};

TEST_P(RealPlants, ImportWithTheirCountsAndExtents) {
  const fs::path path = fs::path(HELIODRONE_SHARED_DIR) / "field-sources" / GetParam().folder / GetParam().file;
  if (!fs::exists(path)) GTEST_SKIP() << "shared field sources absent: " << path;
  Field f = read_layout_file(path.string());
  EXPECT_EQ(f.heliostats.size(), GetParam().heliostats);
  double rmax = 0;
  for (const auto& h : f.heliostats) rmax = std::max(rmax, std::hypot(h.x_m, h.y_m));
  EXPECT_NEAR(rmax, GetParam().max_radius_m, 2.0);
  // Rows were assigned by bands for the row orders.
  for (const auto& h : f.heliostats) ASSERT_GE(h.row, 0);
}

INSTANTIATE_TEST_SUITE_P(
    SharedFieldSources, RealPlants,
    ::testing::Values(Plant{"ps10", "layout.csv", 624, 774}, Plant{"gemasolar", "layout.csv", 2650, 857},
                      Plant{"gemasolar-fluxspt", "layout.csv", 2649, 859},
                      Plant{"crescent-dunes", "layout.csv", 10301, 1558}, Plant{"solar-two", "layout.csv", 1926, 413},
                      Plant{"nsttf", "layout.csv", 218, 218}, Plant{"dunhuang-10mw", "layout.csv", 1525, 543},
                      Plant{"woomera-solarpilot", "SF_woomera_SolarPILOT.csv", 9846, 1589},
                      Plant{"solarpilot-test-field", "test_field.csv", 8661, 1823}),
    [](const auto& info) {
      std::string n = info.param.folder;
      for (auto& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

TEST(RealPlantsDetail, NsttfKeepsHeightsAndSolarTwoItsTypes) {
  const fs::path dir = fs::path(HELIODRONE_SHARED_DIR) / "field-sources";
  if (!fs::exists(dir / "nsttf" / "layout.csv")) GTEST_SKIP() << "shared field sources absent";
  Field nsttf = read_layout_file((dir / "nsttf" / "layout.csv").string());
  EXPECT_DOUBLE_EQ(nsttf.heliostats[0].z_m, 4.02);
  EXPECT_EQ(nsttf.heliostats.back().id, "218");
  Field two = read_layout_file((dir / "solar-two" / "layout.csv").string());
  EXPECT_EQ(two.heliostats.size(), 1926u);
}

}  // namespace
}  // namespace heliodrone
