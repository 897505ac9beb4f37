#include "core/error.hpp"

#include <utility>

namespace heliodrone {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidInput:
      return "invalid input";
    case ErrorCode::kIo:
      return "i/o error";
    case ErrorCode::kInfeasible:
      return "infeasible";
    case ErrorCode::kSolverFailure:
      return "solver failure";
    case ErrorCode::kUnavailable:
      return "not built";
    case ErrorCode::kInternal:
      return "internal error";
  }
  return "unknown error";
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDone:
      return "done";
    case Outcome::kPartial:
      return "partial";
    case Outcome::kInfeasible:
      return "infeasible";
    case Outcome::kInvalidInput:
      return "invalid input";
    case Outcome::kFailed:
      return "failed";
  }
  return "failed";
}

Outcome outcome_of(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidInput:
      return Outcome::kInvalidInput;
    case ErrorCode::kInfeasible:
      return Outcome::kInfeasible;
    case ErrorCode::kIo:
    case ErrorCode::kSolverFailure:
    case ErrorCode::kUnavailable:
    case ErrorCode::kInternal:
      return Outcome::kFailed;
  }
  return Outcome::kFailed;
}

std::string SourcePos::to_string() const {
  std::string out = file;
  if (line > 0) {
    // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on ":" + std::to_string(...).
    out += ':';
    out += std::to_string(line);
    if (column > 0) {
      out += ':';
      out += std::to_string(column);
    }
  }
  return out;
}

std::string Error::to_string() const {
  std::string out = where.to_string();
  if (!out.empty()) out += ": ";
  if (!where.field.empty()) out += where.field + ": ";
  out += message;
  return out;
}

HeliodroneError::HeliodroneError(Error error) : std::runtime_error(error.to_string()), error_(std::move(error)) {}

void throw_input_error(const SourcePos& where, const std::string& message) {
  throw HeliodroneError(Error{ErrorCode::kInvalidInput, message, where});
}

}  // namespace heliodrone
