#pragma once
// Progress reporting of the search: the clock, when a report is due (every
// SolverOptions::progress_interval_s, or forced) and the filling of the Progress handed to the
// callback. Kept apart from the search (solver.cpp), which only says what its state is.

#include <chrono>
#include <functional>

#include "solver.hpp"

namespace heliodrone::bnb {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class ProgressReporter {
 public:
  // start: the search's start (Progress::seconds counts from it).
  ProgressReporter(const std::function<bool(const Progress&)>& callback, double interval_s, Clock::time_point start)
      : callback_(callback), interval_s_(interval_s), start_(start) {}
  // Whether a report is due: there is a callback, and `force` or the interval has passed since the
  // last report. A report due starts the next interval.
  bool due(bool force);
  // Calls the callback (objective units; incumbent NaN when none); false when it asks to stop.
  bool report(long nodes, long open_nodes, double incumbent, double bound) const;

 private:
  const std::function<bool(const Progress&)>& callback_;
  double interval_s_;
  Clock::time_point start_;
  Clock::time_point last_ = Clock::now();
};

}  // namespace heliodrone::bnb
