#pragma once
// Errors that cross the library boundary: a code, a message, and where in the input it arose.

#include <stdexcept>
#include <string>

#include <heliodrone/export.hpp>

namespace heliodrone {

enum class ErrorCode {
  kInvalidInput,   // a file or value broke a rule; `where` names it
  kIo,             // a file could not be read or written
  kInfeasible,     // the problem has no solution (not a failure of the call)
  kSolverFailure,  // a numerical solver could not finish
  kUnavailable,    // asked for something this build leaves out (e.g. the Bonmin solver)
  kInternal,       // a bug
};

HELIODRONE_EXPORT const char* to_string(ErrorCode code);

// How a call ended, the one list every job reports (its result's outcome(), or the code of the
// Error it returns) and the command line maps to exit statuses (cli/exit_status.cpp).
enum class Outcome {
  kDone,          // a result
  kPartial,       // a result stopped before its end (time, node or point limit): not final
  kInfeasible,    // the problem has no solution
  kInvalidInput,  // a file, option or value was refused
  kFailed,        // a solver, I/O or internal failure, or a limit reached with no result
};

HELIODRONE_EXPORT const char* to_string(Outcome outcome);
HELIODRONE_EXPORT Outcome outcome_of(ErrorCode code);

// A position in an input: file, 1-based line and column (0 when unknown), and the field or key.
struct HELIODRONE_EXPORT SourcePos {
  std::string file;
  int line = 0;
  int column = 0;
  std::string field;

  // "file:line:column" with the parts that are known.
  std::string to_string() const;
};

struct HELIODRONE_EXPORT Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
  SourcePos where;

  // "file:line:column: field: message", leaving out unknown parts.
  std::string to_string() const;
};

// Thrown inside loaders and models, caught at the boundary (CLI, solver callbacks) and turned
// into an Error. Never let it cross a C callback.
class HELIODRONE_EXPORT HeliodroneError : public std::runtime_error {
 public:
  explicit HeliodroneError(Error error);
  const Error& error() const { return error_; }

 private:
  Error error_;
};

// Shorthand for the common case: bad input at a position.
[[noreturn]] void throw_input_error(const SourcePos& where, const std::string& message);

}  // namespace heliodrone
