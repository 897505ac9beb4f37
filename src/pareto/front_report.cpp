#include "pareto/front_report.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "core/output_files.hpp"
#include "report/coupled_report.hpp"

namespace heliodrone::pareto {
namespace {

ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

// Colour-blind-safe cycle (Okabe-Ito, then Tol's muted), one per combination.
const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
                          "#882255", "#117733", "#332288", "#999933", "#AA4499", "#44AA99"};
constexpr std::size_t kNumColours = sizeof(kColours) / sizeof(kColours[0]);
constexpr std::size_t kLegendMax = 12;

}  // namespace

ojson objectives_json(const std::vector<ParetoObjective>& objectives) {
  ojson a = ojson::array();
  for (auto o : objectives) {
    const auto& d = pareto_objective_def(o);
    a.push_back(
        {{"name", d.name}, {"sense", d.maximised ? "maximise" : "minimise"}, {"unit", d.unit}, {"meaning", d.meaning}});
  }
  return a;
}

ojson values_json(const std::vector<ParetoObjective>& objectives, const std::vector<double>& values) {
  ojson j = ojson::object();
  for (std::size_t i = 0; i < objectives.size() && i < values.size(); ++i) j[to_string(objectives[i])] = num(values[i]);
  return j;
}

ojson segments_json(const std::vector<ParetoObjective>& objectives, const std::vector<Segment>& segments) {
  ojson a = ojson::array();
  for (const auto& s : segments) {
    a.push_back({{"combination", s.combination},
                 {"capacity_mAh", {{"from", s.capacity_from_mAh}, {"to", s.capacity_to_mAh}}},
                 {"from", values_json(objectives, s.from)},
                 {"to", values_json(objectives, s.to)},
                 {"points", s.points},
                 {"continuous", s.continuous}});
  }
  return a;
}

ojson switches_json(const std::vector<ParetoObjective>& objectives, const std::vector<SwitchPoint>& switches) {
  ojson a = ojson::array();
  for (const auto& s : switches) {
    a.push_back({{"objective", to_string(s.objective)},
                 {"value", num(s.value)},
                 {"tolerance", num(s.tolerance)},
                 {"resolved", s.resolved},
                 {"from", s.from},
                 {"to", s.to},
                 {"before", values_json(objectives, s.before)},
                 {"after", values_json(objectives, s.after)},
                 {"jump", s.jump}});
  }
  return a;
}

ojson hypervolume_json(const std::vector<ParetoObjective>& objectives, const Hypervolume& hv) {
  std::string unit;
  for (auto o : objectives) {
    // A count's factor is named by what it counts (USD x h x devices); a ratio has none.
    std::string u = pareto_objective_def(o).unit;
    if (u.empty() && (o == ParetoObjective::kDrones || o == ParetoObjective::kDevices)) u = to_string(o);
    if (!u.empty()) unit += (unit.empty() ? "" : " x ") + u;
  }
  return {{"value", hv.value}, {"reference", values_json(objectives, hv.reference)},
          {"unit", unit},      {"by", hv.by},
          {"ours", hv.ours},   {"points", hv.points},
          {"upper", hv.upper}, {"counts_curves", hv.counts_curves}};
}

ojson ends_json(const std::vector<FrontEnd>& ends) {
  ojson a = ojson::array();
  for (const auto& e : ends)
    a.push_back({{"objective", to_string(e.objective)}, {"value", num(e.value)}, {"reason", e.reason}});
  return a;
}

std::string axis_label(ParetoObjective o) {
  const auto& d = pareto_objective_def(o);
  std::string name = d.name;
  for (char& c : name) {
    if (c == '-') c = ' ';
  }
  return std::string(d.unit).empty() ? name : fmt::format("{} [{}]", name, d.unit);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void write_front_plot(OutputFiles& out, const std::string& dir, const std::string& stem, const FrontPlot& p) {
  const std::string dat = gnuplot_quoted(stem + ".dat");
  const bool three = p.objectives.size() == 3;
  std::map<std::string, std::size_t> colour_of;
  auto colour = [&](const std::string& combination) {
    auto it = colour_of.find(combination);
    if (it == colour_of.end()) it = colour_of.emplace(combination, colour_of.size()).first;
    return it->second;
  };
  std::string data, plot;
  int index = 0;
  auto add = [&](const std::string& item) { plot += (plot.empty() ? "" : ", \\\n     ") + item; };
  if (!three) {
    std::map<std::size_t, bool> titled;
    for (const auto& s : p.segments) {
      const std::size_t c = colour(s.combination);
      data += fmt::format("# segment: {}\n", s.combination);
      const auto& pts = s.curve.empty() ? std::vector<std::vector<double>>{s.from, s.to} : s.curve;
      for (const auto& v : pts) data += fmt::format("{:.9g} {:.9g}\n", v[0], v[1]);
      data += "\n\n";
      const bool title = !titled[c] && c < kLegendMax;
      titled[c] = true;
      add(fmt::format("{} index {} with {} lw 2.5 lc rgb '{}' {}", dat, index++,
                      s.continuous ? "lines" : "linespoints pt 7 ps 0.6", kColours[c % kNumColours],
                      title ? "title " + gnuplot_quoted(s.combination) : std::string("notitle")));
    }
    data += "# points\n";
    for (const auto& v : p.points) data += fmt::format("{:.9g} {:.9g}\n", v[0], v[1]);
    data += "\n\n";
    add(fmt::format("{} index {} with points pt 6 ps 0.7 lc rgb '#333333' title {}", dat, index++,
                    gnuplot_quoted(fmt::format("front points ({})", p.points.size()))));
    if (!p.switches.empty()) {
      data += "# switch points (the design after the switch)\n";
      for (const auto& s : p.switches) {
        data += fmt::format("{:.9g} {:.9g}\n", s.before[0], s.before[1]);
        data += fmt::format("{:.9g} {:.9g}\n", s.after[0], s.after[1]);
      }
      data += "\n\n";
      add(fmt::format("{} index {} with points pt 2 ps 1.6 lw 2 lc rgb '#000000' title {}", dat, index++,
                      gnuplot_quoted(fmt::format("switch points ({})", p.switches.size()))));
    }
  } else {
    data += "# points: x y colour\n";
    for (const auto& v : p.points) data += fmt::format("{:.9g} {:.9g} {:.9g}\n", v[0], v[1], v[2]);
    data += "\n\n";
    add(fmt::format(
        "{} index {} using 1:2:3 with points pt 7 ps 1.0 palette title {}", dat, index++,
        gnuplot_quoted(fmt::format("front points ({}), colour: {}", p.points.size(), axis_label(p.objectives[2])))));
  }
  if (p.knee >= 0 && p.knee < static_cast<int>(p.points.size())) {
    const auto& v = p.points[static_cast<std::size_t>(p.knee)];
    data += fmt::format("# knee\n{:.9g} {:.9g}\n\n\n", v[0], v[1]);
    // The legend's sample is a smaller ring (the plot's would overflow the legend's box).
    add(fmt::format("{} index {} with points pt 6 ps 3 lw 2.5 lc rgb '#c62828' notitle", dat, index++));
    add(fmt::format(
        "keyentry with points pt 6 ps 1.4 lw 2.5 lc rgb '#c62828' title {}",
        gnuplot_quoted(fmt::format("knee: {:.6g} {}, {:.6g} {}", v[0], pareto_objective_def(p.objectives[0]).unit, v[1],
                                   pareto_objective_def(p.objectives[1]).unit))));
  }
  std::string gp;
  gp += "# A Pareto front, written by heliodrone (heliodrone pareto).\n";
  gp += "set terminal svg size 1000,900 dynamic enhanced font 'Helvetica,13' background rgb 'white'\n";
  gp += fmt::format("set output {}\n", gnuplot_quoted(stem + ".svg"));
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t) {
      if (c == '"' || c == '\\') o += '\\';
      o += c;
    }
    return o;
  };
  gp += "set title \"" + esc(p.title) + "\\n" + esc(p.subtitle) + "\" noenhanced\n";
  // An empty second line under the x label: the legend below the plot is placed for gnuplot's
  // font metrics and covered half the label as SVG viewers render it.
  gp += "set xlabel \"" + esc(axis_label(p.objectives[0])) + "\\n\" noenhanced\n";
  gp += fmt::format("set ylabel {} noenhanced\n", gnuplot_quoted(axis_label(p.objectives[1])));
  if (three)
    gp += fmt::format("set cblabel {} noenhanced\nset palette rgbformulae 30,31,32\n",
                      gnuplot_quoted(axis_label(p.objectives[2])));
  gp +=
      "set grid lc rgb '#dddddd'\nset key outside below left box opaque spacing 1.1 maxcols 1 noenhanced font ',10'\n";
  gp += "set border 3\nset tics nomirror\n";
  if (colour_of.size() > kLegendMax) {
    gp += fmt::format("set label 1 {} at graph 1.0, graph -0.08 right font ',10' noenhanced\n",
                      gnuplot_quoted(fmt::format("(+{} more combinations)", colour_of.size() - kLegendMax)));
  }
  gp += "plot " + plot + "\n";
  plot_with_gnuplot_staged(out, dir, stem, data, gp);
}

}  // namespace heliodrone::pareto
