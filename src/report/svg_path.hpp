#pragma once
// Drawings and tables of a simulated flight path (the I/O edge of the flight-path model):
// an SVG of the field for a plant engineer, and the event timeline as CSV.
//
// Two views. The full view draws every leg, coloured by purpose (transport, to a device,
// docking, refill, charging, home), over the heliostats coloured by the drone whose sector holds
// them. Fields over kSummaryAboveHeliostats heliostats get, unless the full view is asked for, a
// summary view instead: the sectors, the stations and a density of the drones' landings (legs of
// 10^4 heliostats drawn one by one are a solid disc). Both carry the plant's name, the field
// time, and the water per fill, per day and over the period, each labelled as such; the legend
// lists only what is drawn.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "../field/field.hpp"
#include "../fieldsim/path_model.hpp"

namespace heliodrone {

enum class DrawingDetail { kAuto, kSummary, kFull };
const char* to_string(DrawingDetail d);                           // "auto", "summary", "full"
DrawingDetail drawing_detail_from_string(std::string_view text);  // throws kInvalidInput

// kAuto draws the summary above this many heliostats.
inline constexpr std::size_t kSummaryAboveHeliostats = 3000;
bool draws_summary(const Field& field, DrawingDetail detail);

// One colour per drone's sector, neighbours in the order distinct (a qualitative palette, cycled).
const char* sector_colour(int drone);

// Landings (touch-downs of the drones) per cell of a square grid over the field.
struct VisitDensity {
  double x0_m = 0, y0_m = 0, cell_m = 1;
  int nx = 0, ny = 0;
  std::vector<int> landings;  // nx * ny, row-major from (x0, y0)
  int most = 0;
  double cell_x(int i) const { return x0_m + (i + 0.5) * cell_m; }
  double cell_y(int j) const { return y0_m + (j + 0.5) * cell_m; }
};
VisitDensity visit_density(const Field& field, const PathResult& result, int cells_across = 60);

// The water figures a drawing labels: tank per fill, most per device per day and over the period.
struct WaterFigures {
  double per_fill_l = 0;
  double per_device_day_l = 0;
  double per_device_period_l = 0;
  double field_l = 0;
};
WaterFigures water_figures(const PathResult& result);

struct PathSvgOptions {
  double width_px = 1000;        // drawing width; the height follows the field's aspect
  std::size_t max_legs = 50000;  // the full view draws the first legs only beyond this (and says so)
  int only_day = -1;             // draw one day's legs (-1: all)
  DrawingDetail detail = DrawingDetail::kAuto;
};

std::string path_svg(const Field& field, const PathResult& result, const PathSvgOptions& options = {});

// One row per event: t_s,duration_s,drone,day,set,event,leg,device,heliostat,from_x_m,
// from_y_m,to_x_m,to_y_m,water_l,energy_j,water_delta_l,fill,station (heliostat by id, empty
// when none; fill and station -1 when none).
std::string timeline_csv(const Field& field, const PathResult& result);

}  // namespace heliodrone
