#pragma once
// Subcommands register themselves: each src/cli/<name>_command.cpp defines one static
// CommandRegistration, so adding a command touches no other file.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "../core/error.hpp"
#include "../core/options.hpp"

namespace heliodrone::cli {

// Exit statuses shared by every command (README "Exit status").
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // a solver or I/O failure (a file not read or written)
inline constexpr int kExitBadInput = 2;    // a file, option or value was refused
inline constexpr int kExitInfeasible = 3;  // the problem has no solution
inline constexpr int kExitPartial = 4;     // a result stopped before its end (time, node or point limit)

// The one table from how a call ended to the exit status.
constexpr int exit_status(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDone:
      return kExitOk;
    case Outcome::kPartial:
      return kExitPartial;
    case Outcome::kInfeasible:
      return kExitInfeasible;
    case Outcome::kInvalidInput:
      return kExitBadInput;
    case Outcome::kFailed:
      return kExitFailure;
  }
  return kExitFailure;
}
inline int exit_status(ErrorCode code) { return exit_status(outcome_of(code)); }
// Prints "heliodrone: <error>" to stderr and returns its exit status.
int report_error(const Error& error);

// The check of option record `id` (core/options.hpp) as a CLI11 validator: the message the
// library's validate() would give.
CLI::Validator option_check(std::string_view id);

// Adds option record `id`'s flag to `sub`, bound to `value`: its help (with `more` after the
// doc), its allowed values and its default, all from the record.
template <class T>
CLI::Option* add_registered(CLI::App* sub, std::string_view id, T& value, const std::string& more = "") {
  const OptionRecord& r = option_record(id);
  return sub->add_option(std::string(r.flag), value, r.help(more))->check(option_check(id));
}

// Adds a subcommand to `app` and returns the function that runs it after parsing. The runner
// returns an exit status; a HeliodroneError it throws is printed and mapped to a status.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct CommandRegistration {
  // `order` sorts commands in --help.
  CommandRegistration(int order, CommandSetup setup);
};

struct RegisteredCommand {
  int order;
  CommandSetup setup;
};
std::vector<RegisteredCommand>& registered_commands();

// Where the shipped catalogue and formulations live: the working directory when it has them,
// else the source tree the program was built from.
std::string default_data_root();

}  // namespace heliodrone::cli
