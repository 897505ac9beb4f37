#pragma once
// Reports of the coupled job: the summary in the spirit of the thesis's Table 4.8
// and Table 4.5, design.json, and the two plots drawn by gnuplot from data files:
// hover time against all-up mass for the chosen motor with each propeller (thesis Figures 3.14
// and 4.2, the design marked) and the field with the drone's path.
//
// Why gnuplot: a well-kept plotting program packaged by Debian (gnuplot-nox, no X needed)
// with a native SVG terminal, so the axes, ticks and legends are a plotting program's, not
// hand-drawn; it runs as a subprocess on a data file and a script we also write, so an
// engineer can re-plot or restyle them.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../design/coupled_loop.hpp"
#include "../design/joint.hpp"
#include "../field/field.hpp"
#include "svg_path.hpp"

namespace heliodrone {

class OutputFiles;

struct CoupledReport {
  std::string name;   // formulation name
  std::string file;   // formulation file
  std::string sizer;  // DroneSizer::describe()
  const Field* field = nullptr;
  PathParams path;  // the final run's parameters
  CoupledSpec spec;
  LoopResult loop;
  std::optional<JointResult> joint;
  PathResult final_run;  // the loop design's charging run, with its timeline
  std::vector<HoverCurve> curves;
  DrawingDetail drawing = DrawingDetail::kAuto;  // field-path.svg: summary above a few thousand heliostats
};

// The plant's name in titles: the field's, else the formulation's.
std::string plant_name(const CoupledReport& r);

// "7 h 52 min", "1 min 23 s".
std::string hms_text(double seconds);

std::string coupled_summary(const CoupledReport& r);
nlohmann::ordered_json coupled_json(const CoupledReport& r);
// {"status": "infeasible" | "failed", "message": ...} for a run without a design.
nlohmann::ordered_json coupled_failure_json(const std::string& status, const std::string& message);

// gnuplot on PATH with its version line; nullopt when missing.
std::optional<std::string> gnuplot_version();

// One gnuplot plot: its data (stem.dat) and its script (stem.gp), which reads stem.dat and
// writes stem.svg, naming them relatively.
struct GnuplotPlot {
  std::string stem, data, script;
};
// Stages each plot's three files in `out` (core/output_files.hpp: they appear with its commit(),
// all or none) and runs one gnuplot over every script, in the staging folder of `dir`. Throws
// HeliodroneError (kIo) when a file cannot be written or gnuplot fails.
void plot_with_gnuplot(OutputFiles& out, const std::string& dir, const std::vector<GnuplotPlot>& plots);
// A gnuplot string literal in single quotes.
std::string gnuplot_quoted(const std::string& s);

// Writes `stem`.dat and `stem`.gp into dir and runs gnuplot to make `stem`.svg. Throws
// HeliodroneError (kIo) when a file cannot be written or gnuplot fails. With `out`, the three
// files are staged in it (core/output_files.hpp) and appear with its commit(), all or none, with
// the rest of the report; without, each plot is committed on its own. Either way gnuplot runs in
// a staging folder of this run, and its log is removed.
void write_hover_plot(const CoupledReport& r, OutputFiles& out, const std::string& dir, const std::string& stem);
void write_field_plot(const CoupledReport& r, OutputFiles& out, const std::string& dir, const std::string& stem);
void write_hover_plot(const CoupledReport& r, const std::string& dir, const std::string& stem);
void write_field_plot(const CoupledReport& r, const std::string& dir, const std::string& stem);

// The plotting path above for other reports (the Pareto front's front.svg): writes `stem`.dat and
// `stem`.gp (whose script must name stem.dat and set output to stem.svg) staged in `out`, and runs
// gnuplot in their staging folder. Throws HeliodroneError (kIo) when gnuplot fails.
void plot_with_gnuplot_staged(OutputFiles& out, const std::string& dir, const std::string& stem,
                              const std::string& data, const std::string& script);
// One drone as design.json writes it.
nlohmann::ordered_json drone_design_json(const DroneDesign& d);

}  // namespace heliodrone
