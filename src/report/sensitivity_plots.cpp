#include "report/sensitivity_plots.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace heliodrone {
namespace {

// A number for a gnuplot data file; NaN is a missing point there.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string("NaN"); }

// A double-quoted data-file string (gnuplot reads "..." as one column).
std::string data_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? '\'' : c;
  return out + "\"";
}

const char* kPalette[] = {"#2e7d32", "#c62828", "#1565c0", "#ef6c00", "#6a1b9a", "#00838f", "#9e9d24", "#5d4037"};

std::string header(const std::string& stem, int width, int height) {
  // reset first: the plots run in one gnuplot process, so one script's arrows, labels and
  // margins would otherwise carry over into the next.
  return fmt::format(
      "reset\n"
      "set terminal svg size {},{} dynamic noenhanced font 'Helvetica,13' background rgb 'white'\n"
      "set output {}\n",
      width, height, gnuplot_quoted(stem + ".svg"));
}

GnuplotPlot tornado(const sensitivity::SensitivityReport& r) {
  const char* unit = objective_def(r.objective).unit;
  struct Row {
    std::string label;
    double low, high;
  };
  std::vector<Row> rows;
  for (const auto& p : r.parameters) {
    const auto& t = p.tornado;
    const double dl = t.objective_low - r.objective_value, dh = t.objective_high - r.objective_value;
    std::string label = fmt::format("{} {:.4g} .. {:.4g} {}", p.name, t.low_value, t.high_value, p.unit);
    if (!std::isfinite(dl) || !std::isfinite(dh)) label += " (a side infeasible or not allowed)";
    rows.push_back({label, dl, dh});
  }
  // Smallest effect first: gnuplot draws row 0 at the bottom, so the largest ends on top.
  auto size = [](const Row& x) {
    return std::max(std::isfinite(x.low) ? std::abs(x.low) : 0.0, std::isfinite(x.high) ? std::abs(x.high) : 0.0);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) { return size(a) < size(b); });
  std::string data = fmt::format("# tornado of {}: label, objective change at -step, at +step [{}]\n", r.name, unit);
  for (const auto& row : rows) data += fmt::format("{} {} {}\n", data_string(row.label), num(row.low), num(row.high));
  GnuplotPlot plot;
  plot.stem = "tornado";
  plot.data = data;
  std::string gp = "# Tornado chart of the sensitivity study, written by heliodrone.\n";
  gp += header(plot.stem, 1100, 160 + 34 * static_cast<int>(std::max<std::size_t>(rows.size(), 1)));
  gp += fmt::format("set title {}\n",
                    gnuplot_quoted(fmt::format("{}: change of the optimal {} ({:.6g} {}) at -/+ each parameter's step",
                                               r.name, to_string(r.objective), r.objective_value, unit)));
  gp += fmt::format("set xlabel {}\n", gnuplot_quoted(fmt::format("change of the optimal objective [{}]", unit)));
  gp += fmt::format("set yrange [-0.7:{}]\n", static_cast<double>(rows.size()) - 0.3);
  gp += "set style fill solid 0.85 border -1\nset grid xtics lc rgb '#dddddd'\nset xzeroaxis lt -1\n";
  gp += "set key outside bottom center horizontal\nset lmargin 62\nset ytics scale 0\n";
  gp += fmt::format(
      "plot {} using ($2/2):0:(abs($2)/2):(0.32):yticlabels(1) with boxxyerror lc rgb '#1565c0' "
      "title 'parameter - step', \\\n     '' using ($3/2):0:(abs($3)/2):(0.32) with boxxyerror lc rgb "
      "'#c62828' title 'parameter + step'\n",
      gnuplot_quoted(plot.stem + ".dat"));
  plot.script = gp;
  return plot;
}

GnuplotPlot range_plot(const sensitivity::SensitivityReport& r, const sensitivity::ParameterSensitivity& p) {
  const char* unit = objective_def(r.objective).unit;
  GnuplotPlot plot;
  plot.stem = range_plot_stem(p.name);
  std::string data = fmt::format("# {}: value [{}], optimal objective, chosen design's objective [{}], winner index\n",
                                 p.name, p.unit, unit);
  for (const auto& c : p.curve) {
    data += fmt::format("{} {} {} {}\n", num(c.value), num(c.objective), num(c.chosen_objective), c.winner);
  }
  // One block per winner, for the legend.
  for (std::size_t w = 0; w < p.curve_designs.size(); ++w) {
    data += fmt::format("\n\n# winner {}: {}\n", w, p.curve_designs[w]);
    for (const auto& c : p.curve) {
      if (c.winner == static_cast<int>(w)) data += fmt::format("{} {}\n", num(c.value), num(c.objective));
    }
  }
  plot.data = data;
  std::string gp = "# The optimal objective across a parameter's range, written by heliodrone.\n";
  // The legend in one column below the plot (design labels are long): the canvas grows with it.
  gp += header(plot.stem, 1100, 600 + 22 * static_cast<int>(p.curve_designs.size() + 2));
  gp += fmt::format("set title {}\n", gnuplot_quoted(fmt::format("{}: optimal {} across {} (value {:.6g} {})", r.name,
                                                                 to_string(r.objective), p.name, p.value, p.unit)));
  gp += fmt::format("set xlabel {}\nset ylabel {}\n", gnuplot_quoted(fmt::format("{} [{}]", p.name, p.unit)),
                    gnuplot_quoted(fmt::format("optimal {} [{}]", to_string(r.objective), unit)));
  gp += "set grid lc rgb '#dddddd'\nset key bmargin left Left reverse vertical maxcols 1 font ',11'\n";
  gp += "set border 3\nset tics nomirror\n";
  gp += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lw 1.5 lc rgb '#555555'\n", num(p.value));
  gp += fmt::format("set label {} at {},graph 0.97 left offset 0.4,0 tc rgb '#555555'\n", gnuplot_quoted("value"),
                    num(p.value));
  int mark = 0;
  for (const auto* e : {&p.range.low, &p.range.high}) {
    if (e->reason != sensitivity::RangeEnd::Reason::kSwitch &&
        e->reason != sensitivity::RangeEnd::Reason::kInfeasible) {
      continue;
    }
    const double x = 0.5 * (e->value + e->beyond);
    const std::string what = e->reason == sensitivity::RangeEnd::Reason::kInfeasible
                                 ? "infeasible beyond"
                                 : fmt::format("switch at {:.6g}", x);
    gp += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead lw 2 lc rgb '#c62828'\n", num(x));
    gp += fmt::format("set label {} at {},graph {} {} offset {},0 tc rgb '#c62828'\n", gnuplot_quoted(what), num(x),
                      mark == 0 ? 0.9 : 0.84, mark == 0 ? "right" : "left", mark == 0 ? -0.4 : 0.4);
    ++mark;
  }
  std::string cmd = fmt::format("{} index 0 using 1:2 with lines lw 2 lc rgb '#333333' title 'optimum'",
                                gnuplot_quoted(plot.stem + ".dat"));
  cmd += ", \\\n     '' index 0 using 1:3 with lines dt 3 lw 2 lc rgb '#1565c0' title 'the chosen design, kept'";
  for (std::size_t w = 0; w < p.curve_designs.size(); ++w) {
    cmd += fmt::format(", \\\n     '' index {} using 1:2 with points pt 7 ps 0.7 lc rgb '{}' title {}", w + 1,
                       kPalette[w % (sizeof kPalette / sizeof kPalette[0])],
                       gnuplot_quoted(p.curve_designs[w] + (p.curve_designs[w] == r.design.label ? " (chosen)" : "")));
  }
  gp += "plot " + cmd + "\n";
  plot.script = gp;
  return plot;
}

}  // namespace

std::string range_plot_stem(const std::string& parameter) {
  std::string s = "range-";
  for (char c : parameter) s += (c == '.' || c == '/' || c == ' ') ? '-' : c;
  return s;
}

std::vector<GnuplotPlot> sensitivity_plots(const sensitivity::SensitivityReport& report) {
  std::vector<GnuplotPlot> out;
  if (!report.parameters.empty()) out.push_back(tornado(report));
  for (const auto& p : report.parameters) {
    if (!p.curve.empty()) out.push_back(range_plot(report, p));
  }
  return out;
}

}  // namespace heliodrone
