#include "report/svg_path.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"

namespace heliodrone {
namespace {

struct LegStyle {
  LegKind kind;
  const char* colour;
  const char* dash;
  const char* label;
};

// Distinct hues for the legs an engineer reads off the drawing (thesis Figures 3.6-3.10).
constexpr LegStyle kStyles[] = {
    {LegKind::kTransport, "#2e7d32", "", "transport (device to its next mirror)"},
    {LegKind::kReposition, "#9e9d24", "4 3", "to a device (empty)"},
    {LegKind::kDocking, "#8e24aa", "", "docking on the cart"},
    {LegKind::kRefill, "#1565c0", "", "water"},  // labelled per scenario in the legend
    {LegKind::kCharging, "#c62828", "6 3", "to and from charging"},
    {LegKind::kHome, "#616161", "2 2", "home (day start and end, devices back)"},
};

const LegStyle& style(LegKind k) {
  for (const auto& s : kStyles) {
    if (s.kind == k) return s;
  }
  return kStyles[0];
}

// A qualitative palette (ColorBrewer Set1/Dark2-like hues), ordered so neighbours differ.
constexpr const char* kSectorColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                          "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939"};

std::string csv_number(double v) { return fmt::format("{:.6g}", v); }

std::string hours(double s) {
  const long long t = std::llround(s);
  if (t >= 3600) return fmt::format("{} h {:02} min", t / 3600, (t % 3600) / 60);
  return fmt::format("{} min {:02} s", t / 60, t % 60);
}

// XML text: the plant's name comes from a file.
std::string xml(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

}  // namespace

const char* to_string(DrawingDetail d) {
  switch (d) {
    case DrawingDetail::kAuto:
      return "auto";
    case DrawingDetail::kSummary:
      return "summary";
    case DrawingDetail::kFull:
      return "full";
  }
  return "auto";
}

DrawingDetail drawing_detail_from_string(std::string_view text) {
  for (auto d : {DrawingDetail::kAuto, DrawingDetail::kSummary, DrawingDetail::kFull}) {
    if (text == to_string(d)) return d;
  }
  throw_input_error(SourcePos{"", 0, 0, "drawing"},
                    fmt::format("'{}' is not a drawing detail; expected auto, summary or full", text));
}

bool draws_summary(const Field& field, DrawingDetail detail) {
  if (detail == DrawingDetail::kAuto) return field.heliostats.size() > kSummaryAboveHeliostats;
  return detail == DrawingDetail::kSummary;
}

const char* sector_colour(int drone) {
  const int n = static_cast<int>(std::size(kSectorColours));
  return kSectorColours[((drone % n) + n) % n];
}

VisitDensity visit_density(const Field& field, const PathResult& result, int cells_across) {
  VisitDensity v;
  double minx = 1e300, maxx = -1e300, miny = 1e300, maxy = -1e300;
  for (const auto& h : field.heliostats) {
    minx = std::min(minx, h.x_m), maxx = std::max(maxx, h.x_m);
    miny = std::min(miny, h.y_m), maxy = std::max(maxy, h.y_m);
  }
  for (const auto& s : result.stations) {
    minx = std::min(minx, s.x_m), maxx = std::max(maxx, s.x_m);
    miny = std::min(miny, s.y_m), maxy = std::max(maxy, s.y_m);
  }
  if (minx > maxx) return v;
  v.cell_m = std::max({maxx - minx, maxy - miny, 1.0}) / std::max(cells_across, 1);
  v.x0_m = minx - v.cell_m / 2;
  v.y0_m = miny - v.cell_m / 2;
  v.nx = static_cast<int>((maxx - v.x0_m) / v.cell_m) + 1;
  v.ny = static_cast<int>((maxy - v.y0_m) / v.cell_m) + 1;
  v.landings.assign(static_cast<std::size_t>(v.nx) * v.ny, 0);
  for (const auto& e : result.timeline) {
    if (e.kind != EventKind::kLanding) continue;
    const int i = std::clamp(static_cast<int>((e.to.x_m - v.x0_m) / v.cell_m), 0, v.nx - 1);
    const int j = std::clamp(static_cast<int>((e.to.y_m - v.y0_m) / v.cell_m), 0, v.ny - 1);
    int& c = v.landings[static_cast<std::size_t>(j) * v.nx + i];
    v.most = std::max(v.most, ++c);
  }
  return v;
}

WaterFigures water_figures(const PathResult& r) {
  WaterFigures w;
  w.per_fill_l = r.tank_l;
  w.per_device_period_l = r.water_per_device_l;
  w.field_l = r.water_total_l;
  for (const auto& d : r.drones) {
    const double days = std::max<std::size_t>(1, d.airborne_per_day_s.size());
    for (double used : d.water_per_device_l) w.per_device_day_l = std::max(w.per_device_day_l, used / days);
  }
  return w;
}

std::string path_svg(const Field& field, const PathResult& result, const PathSvgOptions& options) {
  const bool summary = draws_summary(field, options.detail);
  double minx = result.station.x_m, maxx = minx, miny = result.station.y_m, maxy = miny;
  for (const auto& h : field.heliostats) {
    minx = std::min(minx, h.x_m), maxx = std::max(maxx, h.x_m);
    miny = std::min(miny, h.y_m), maxy = std::max(maxy, h.y_m);
  }
  for (const auto& s : result.stations) {
    minx = std::min(minx, s.x_m), maxx = std::max(maxx, s.x_m);
    miny = std::min(miny, s.y_m), maxy = std::max(maxy, s.y_m);
  }
  if (!summary) {
    for (const auto& e : result.timeline) {
      if (e.kind != EventKind::kFlight) continue;
      minx = std::min({minx, e.to.x_m, e.from.x_m}), maxx = std::max({maxx, e.to.x_m, e.from.x_m});
      miny = std::min({miny, e.to.y_m, e.from.y_m}), maxy = std::max({maxy, e.to.y_m, e.from.y_m});
    }
  }
  const double pad = std::max({maxx - minx, maxy - miny, 1.0}) * 0.04 + 2;
  minx -= pad, maxx += pad, miny -= pad, maxy += pad;
  const double legend_w = 360;
  const double plot_w = options.width_px;
  const double scale = plot_w / (maxx - minx);
  const double plot_h = (maxy - miny) * scale;
  const double header_h = 78;
  const double width = plot_w + legend_w;
  const double height = std::max(plot_h, 420.0) + header_h;
  auto X = [&](double x) { return (x - minx) * scale; };
  auto Y = [&](double y) { return header_h + (maxy - y) * scale; };  // north up
  const int drones = static_cast<int>(result.drones.size());
  const bool sectors = drones > 1 && result.sector_of.size() == field.heliostats.size();
  const WaterFigures water = water_figures(result);

  std::string s;
  s.reserve(1 << 20);
  s += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\" "
      "font-family=\"sans-serif\">\n",
      width, height, width, height);
  s += fmt::format("<rect width=\"{:.0f}\" height=\"{:.0f}\" fill=\"white\"/>\n", width, height);
  s += fmt::format(
      "<text x=\"10\" y=\"22\" font-size=\"16\">{}: {} heliostats, {} drone(s) of {} devices, {} station(s), {} "
      "scenario, {} order{}</text>\n",
      xml(field.name.empty() ? "field" : field.name), field.heliostats.size(), drones, result.devices,
      result.stations.size(), to_string(result.scenario), to_string(result.order), summary ? " (summary view)" : "");
  s += fmt::format(
      "<text x=\"10\" y=\"44\" font-size=\"13\">field time {} (the longest drone{}), airborne {} (all drones), "
      "charging {}{}, idle per set {:.0f} s, {:.1f} km flown</text>\n",
      hours(result.total_s), drones > 1 ? fmt::format("; the least busy {}", hours(result.shortest_drone_s)) : "",
      hours(result.airborne_s), hours(result.charging_s),
      result.queue_s > 0 ? fmt::format(", waiting for a charger {}", hours(result.queue_s)) : "", result.idle_per_set_s,
      result.distance_m / 1000);
  s += fmt::format(
      "<text x=\"10\" y=\"64\" font-size=\"13\">water: {:.2f} L per fill (the tank), at most {:.2f} L per device per "
      "day and {:.2f} L per device over {} days, {:.0f} L for the field; {} fills{}</text>\n",
      water.per_fill_l, water.per_device_day_l, water.per_device_period_l, result.period_days, water.field_l,
      result.fills,
      result.multi_fill_heliostats > 0 ? fmt::format(" ({} heliostats in more than one, up to {} each)",
                                                     result.multi_fill_heliostats, result.max_fills)
                                       : std::string(", one per heliostat"));

  // Heliostats as squares of their mirror size (at least one pixel), coloured by sector.
  s += "<g stroke=\"#546e7a\" stroke-width=\"0.3\">\n";
  for (std::size_t i = 0; i < field.heliostats.size(); ++i) {
    const auto& h = field.heliostats[i];
    const double side = std::max(std::sqrt(h.area_m2) * scale, summary ? 1.6 : 1.0);
    const char* fill = sectors && result.sector_of[i] >= 0 ? sector_colour(result.sector_of[i]) : "#cfd8dc";
    s += fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\"{}/>\n",
                     X(h.x_m) - side / 2, Y(h.y_m) - side / 2, side, side, fill,
                     sectors ? " fill-opacity=\"0.55\"" : "");
  }
  s += "</g>\n";

  std::vector<LegKind> drawn_kinds;
  std::size_t drawn = 0, total = 0;
  bool carts = false;
  VisitDensity density;
  if (summary) {
    density = visit_density(field, result);
    s += "<g fill=\"#263238\">\n";
    for (int j = 0; j < density.ny; ++j) {
      for (int i = 0; i < density.nx; ++i) {
        const int c = density.landings[static_cast<std::size_t>(j) * density.nx + i];
        if (c == 0) continue;
        const double x = X(density.x0_m + i * density.cell_m), y = Y(density.y0_m + (j + 1) * density.cell_m);
        s += fmt::format(
            "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill-opacity=\"{:.3f}\"/>\n", x, y,
            density.cell_m * scale, density.cell_m * scale,
            0.06 + 0.64 * std::sqrt(static_cast<double>(c) / density.most));
      }
    }
    s += "</g>\n";
    for (const auto& e : result.timeline) total += e.kind == EventKind::kFlight;
  } else {
    std::vector<Point2> cart_points;
    s += "<g fill=\"none\" stroke-width=\"1.4\" stroke-opacity=\"0.75\" stroke-linecap=\"round\">\n";
    for (const auto& e : result.timeline) {
      if (e.kind == EventKind::kRefill && result.scenario == Scenario::kCart) cart_points.push_back(e.from);
      if (e.kind != EventKind::kFlight) continue;
      if (options.only_day >= 0 && e.day != options.only_day) continue;
      ++total;
      if (drawn >= options.max_legs) continue;
      ++drawn;
      const auto& st = style(e.leg);
      if (std::find(drawn_kinds.begin(), drawn_kinds.end(), e.leg) == drawn_kinds.end()) drawn_kinds.push_back(e.leg);
      s += fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\"{}/>\n",
                       X(e.from.x_m), Y(e.from.y_m), X(e.to.x_m), Y(e.to.y_m), st.colour,
                       *st.dash ? fmt::format(" stroke-dasharray=\"{}\"", st.dash) : std::string());
    }
    s += "</g>\n";
    carts = !cart_points.empty();
    for (const auto& c : cart_points) {
      s += fmt::format(
          "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"7\" height=\"7\" fill=\"#ef6c00\" transform=\"rotate(45 {:.2f} "
          "{:.2f})\"/>\n",
          X(c.x_m) - 3.5, Y(c.y_m) - 3.5, X(c.x_m), Y(c.y_m));
    }
  }
  // Stations: the central one as a large square, those inside the field smaller, numbered.
  for (std::size_t k = 0; k < result.stations.size(); ++k) {
    const auto& st = result.stations[k];
    const double side = k == 0 ? 14 : 11;
    s += fmt::format(
        "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"{}\" stroke=\"white\"/>\n",
        X(st.x_m) - side / 2, Y(st.y_m) - side / 2, side, side, k == 0 ? "#0d47a1" : "#1976d2");
    const std::string label =
        k == 0 ? (result.scenario == Scenario::kCart ? std::string("depot") : std::string("central station"))
               : fmt::format("S{}", k + 1);
    s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"12\">{}</text>\n", X(st.x_m) + 9, Y(st.y_m) + 4,
                     label);
  }
  // Scale bar of 1, 2 or 5 x 10^n metres, about a quarter of the drawing.
  const double quarter = (maxx - minx) / 4;
  const double decade = std::pow(10.0, std::floor(std::log10(quarter)));
  const double bar_m = quarter >= 5 * decade ? 5 * decade : quarter >= 2 * decade ? 2 * decade : decade;
  s += fmt::format(
      "<line x1=\"10\" y1=\"{0:.1f}\" x2=\"{1:.1f}\" y2=\"{0:.1f}\" stroke=\"black\" stroke-width=\"2\"/>\n",
      height - 12, 10 + bar_m * scale);
  s += fmt::format("<text x=\"10\" y=\"{:.1f}\" font-size=\"11\">{:g} m</text>\n", height - 16, bar_m);

  // Legend: what is drawn, and nothing else.
  const double lx = plot_w + 16;
  double ly = header_h + 10;
  std::string legend;
  auto line_item = [&](const char* colour, const char* dash, const std::string& label) {
    legend += fmt::format(
        "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"{}\" stroke-width=\"3\"{}/>\n", lx, ly,
        lx + 34, ly, colour, *dash ? fmt::format(" stroke-dasharray=\"{}\"", dash) : std::string());
    legend += fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"12\">{}</text>\n", lx + 42, ly + 4, xml(label));
    ly += 22;
  };
  auto box_item = [&](const char* colour, double opacity, const std::string& label) {
    legend += fmt::format(
        "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"12\" height=\"12\" fill=\"{}\" fill-opacity=\"{:.2f}\" "
        "stroke=\"#546e7a\" stroke-width=\"0.5\"/>\n",
        lx + 11, ly - 6, colour, opacity);
    legend += fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"12\">{}</text>\n", lx + 42, ly + 4, xml(label));
    ly += 22;
  };
  legend +=
      fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-weight=\"bold\">Legend</text>\n", lx, ly + 4);
  ly += 24;
  for (const auto& st : kStyles) {
    if (std::find(drawn_kinds.begin(), drawn_kinds.end(), st.kind) == drawn_kinds.end()) continue;
    // Water comes from the stations or from the cart, never both in one run: say which.
    const char* label = st.kind != LegKind::kRefill          ? st.label
                        : result.scenario == Scenario::kCart ? "water (to and from the cart)"
                                                             : "water (via a station)";
    line_item(st.colour, st.dash, label);
  }
  if (sectors) {
    box_item(sector_colour(0), 0.55, fmt::format("heliostats, coloured by drone ({} sectors)", drones));
  } else {
    box_item("#cfd8dc", 1.0, "heliostat (mirror to scale)");
  }
  if (summary && density.most > 0) {
    box_item("#263238", 0.7,
             fmt::format("drone landings per {:.0f} m cell (darkest {})", density.cell_m, density.most));
  }
  box_item("#0d47a1", 1.0,
           result.scenario == Scenario::kCart ? "depot (days start here)" : "central station (water, charging)");
  if (result.stations.size() > 1) {
    box_item("#1976d2", 1.0,
             fmt::format("stations inside the field ({}, {} charger(s) each)", result.stations.size() - 1,
                         result.chargers_per_station));
  }
  if (carts) box_item("#ef6c00", 1.0, "cart where a device was refilled");
  if (summary) {
    ly += 6;
    legend += fmt::format(
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"11\">summary of {} legs; the full drawing "
        "draws each</text>\n",
        lx, ly, total);
    ly += 16;
  } else if (drawn < total) {
    legend += fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"11\">first {} of {} legs drawn</text>\n", lx, ly,
                          drawn, total);
    ly += 16;
  }
  s += fmt::format(
      "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#fafafa\" stroke=\"#bdbdbd\"/>\n",
      lx - 8, header_h + 4, legend_w - 16, ly - header_h);
  s += legend;
  s += "</svg>\n";
  return s;
}

std::string timeline_csv(const Field& field, const PathResult& result) {
  std::string s =
      "t_s,duration_s,drone,day,set,event,leg,device,heliostat,from_x_m,from_y_m,to_x_m,to_y_m,water_l,energy_j,"
      "water_delta_l,fill,station\n";
  s.reserve(result.timeline.size() * 100 + s.size());
  for (const auto& e : result.timeline) {
    const std::string helio = e.heliostat >= 0 ? field.heliostats[e.heliostat].id : std::string();
    s += fmt::format("{:.3f},{:.3f},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", e.t_s, e.duration_s, e.drone,
                     e.day, e.set, to_string(e.kind), to_string(e.leg), e.device, helio, csv_number(e.from.x_m),
                     csv_number(e.from.y_m), csv_number(e.to.x_m), csv_number(e.to.y_m), csv_number(e.water_l),
                     csv_number(e.energy_j), csv_number(e.water_delta_l), e.fill, e.station);
  }
  return s;
}

}  // namespace heliodrone
