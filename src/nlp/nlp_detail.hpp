#pragma once
// Helpers shared by the NLP backends (not part of the public interface).

#include <mutex>
#include <span>
#include <string>

#include "nlp.hpp"

namespace heliodrone::nlp::detail {

// False for +-kInfinity (and beyond) and for non-finite values: "no bound".
bool is_finite_bound(double bound);

// x clipped into [x_lower, x_upper] (infinite bounds ignored); non-finite entries of x become the
// nearest finite bound, or 0.
void clip_into_bounds(std::span<double> x, std::span<const double> x_lower, std::span<const double> x_upper);

// Empty when x0 can start a solve of problem (at least one variable, one entry each), else why not.
std::string start_point_error(const NlpProblem& problem, std::span<const double> x0);

// Held around every Ipopt solve in the process (also Bonmin's, which runs Ipopt): MUMPS in
// Debian's Ipopt 3.11 is not thread-safe.
std::mutex& ipopt_process_mutex();
// Sets the heap padding make_ipopt_solver() sets (see nlp.hpp), for other Ipopt users.
void pad_heap_for_ipopt();

// "%.3g" of a value, for messages.
std::string format_number(double value);

// A violation above this many feasibility tolerances is "clearly" infeasible.
inline constexpr double kClearViolationFactor = 1e3;

// The NLopt backend's verdict from its result code (an nlopt_result value), whether a callback
// failed, whether any feasible point was visited and our re-checked violation at the returned x.
NlpOutcome classify_nlopt_result(int code, bool evaluation_failed, bool saw_feasible, double violation,
                                 double feasibility_tolerance);

}  // namespace heliodrone::nlp::detail
