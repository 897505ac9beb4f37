#pragma once
// The sensitivity study's plots, drawn by gnuplot from data files as the coupled
// job's are (report/coupled_report.hpp says why gnuplot):
//  - tornado.svg: the change of the optimal objective for each parameter at -/+ its natural
//    step (10 % of its value, or the unit's), full re-solves, so a catalogue switch shows;
//    largest effect on top;
//  - range-<parameter>.svg: the optimal objective across the parameter's range (points coloured
//    by the winning design), the chosen design's own optimum (dashed), the parameter's value and
//    the switch points where another design takes over.

#include <string>
#include <vector>

#include "../sensitivity/study.hpp"
#include "coupled_report.hpp"

namespace heliodrone {

// File stem of a parameter's range plot: "range-design-payload-water_g".
std::string range_plot_stem(const std::string& parameter);

// The plots of a report (the range plots of the parameters that have a curve).
std::vector<GnuplotPlot> sensitivity_plots(const sensitivity::SensitivityReport& report);

}  // namespace heliodrone
