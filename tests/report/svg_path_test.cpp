// The flight-path drawing for a plant engineer: the plant's name in the title,
// the water per fill, per device per day and per period labelled as such, a legend of only what
// is drawn (no cart in a central-station run), heliostats coloured per drone's sector, and above
// 3000 heliostats a summary (sectors, stations, landing density) instead of every leg unless the
// full drawing is asked for.
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "field/field.hpp"
#include "fieldsim/path_model.hpp"
#include "report/svg_path.hpp"

namespace heliodrone {
namespace {

// A square grid of n x n heliostats 8 m apart, north of the tower.
Field grid(int n, const std::string& name) {
  Field f;
  f.name = name;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      Heliostat h;
      h.id = std::to_string(i * n + j);
      h.x_m = (j - n / 2) * 8.0;
      h.y_m = 40 + i * 8.0;
      h.row = i;
      h.along = h.x_m;
      f.heliostats.push_back(h);
    }
  }
  return f;
}

int count(const std::string& s, const std::string& what) {
  int c = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++c;
  return c;
}

PathResult run(const Field& f, int drones, Scenario scenario) {
  PathParams p;
  p.devices = 4;
  p.drones = drones;
  p.scenario = scenario;
  p.water_per_device_l = 1.0;
  return simulate_path(f, p, VisitOrder::kZigZag);
}

TEST(PathSvg, TitleWaterLabelsAndALegendOfWhatIsDrawn) {
  const Field f = grid(12, "Test Plant & Co");
  const PathResult r = run(f, 2, Scenario::kCentralStation);
  const std::string svg = path_svg(f, r);
  EXPECT_NE(svg.find("Test Plant &amp; Co: 144 heliostats, 2 drone(s) of 4 devices"), std::string::npos);
  const WaterFigures w = water_figures(r);
  EXPECT_DOUBLE_EQ(w.per_fill_l, 1.0);
  EXPECT_NEAR(w.field_l, 0.03 * 2.23 * 144, 1e-9);
  EXPECT_LE(w.per_device_day_l, w.per_device_period_l);
  EXPECT_NE(svg.find("1.00 L per fill (the tank)"), std::string::npos);
  EXPECT_NE(svg.find("L per device per day"), std::string::npos);
  EXPECT_NE(svg.find("L per device over 7 days"), std::string::npos);
  // Central station: no cart in the legend; the station is there. Both sectors' colours drawn.
  EXPECT_EQ(svg.find("cart"), std::string::npos);
  EXPECT_NE(svg.find("central station (water, charging)"), std::string::npos);
  EXPECT_NE(svg.find("water (via a station)"), std::string::npos);
  EXPECT_GT(count(svg, sector_colour(0)), 0);
  EXPECT_GT(count(svg, sector_colour(1)), 0);
  EXPECT_EQ(svg.find("summary view"), std::string::npos);

  // The cart scenario draws its carts, and says so.
  const PathResult cart = run(f, 1, Scenario::kCart);
  EXPECT_NE(path_svg(f, cart).find("cart"), std::string::npos);
}

TEST(PathSvg, LargeFieldsGetASummaryUnlessTheFullDrawingIsAsked) {
  const Field f = grid(56, "Big");  // 3136 heliostats, above kSummaryAboveHeliostats
  ASSERT_GT(f.heliostats.size(), kSummaryAboveHeliostats);
  const PathResult r = run(f, 3, Scenario::kCentralStation);
  const std::string summary = path_svg(f, r);
  PathSvgOptions o;
  o.detail = DrawingDetail::kFull;
  const std::string full = path_svg(f, r, o);
  EXPECT_NE(summary.find("(summary view)"), std::string::npos);
  EXPECT_NE(summary.find("drone landings per"), std::string::npos);
  EXPECT_EQ(full.find("(summary view)"), std::string::npos);
  // The full drawing has a line per leg; the summary none of them.
  EXPECT_GT(count(full, "<line"), static_cast<int>(r.legs) / 2);
  EXPECT_LT(count(summary, "<line"), 20);  // the legend's samples only
  EXPECT_TRUE(draws_summary(f, DrawingDetail::kAuto));
  EXPECT_FALSE(draws_summary(f, DrawingDetail::kFull));
  EXPECT_TRUE(draws_summary(grid(4, "small"), DrawingDetail::kSummary));
  EXPECT_THROW(drawing_detail_from_string("everything"), HeliodroneError);
}

}  // namespace
}  // namespace heliodrone
