// heliodrone reference: prints the formulation reference (every section and key the reader
// accepts, with type, unit, default, range and meaning) and the batch study reference, the text
// of docs/reference.md.
#include <iostream>

#include "batch/study_keys.hpp"
#include "cli/command.hpp"

namespace heliodrone::cli {
namespace {

CommandRegistration reg(90, [](CLI::App& app) -> std::function<int()> {
  app.add_subcommand("reference",
                     "Print the formulation reference as Markdown: every section and key a formulation may hold,\n"
                     "its type, unit, default, allowed range and meaning (the table the reader is held to),\n"
                     "then the batch study file's keys (docs/reference.md is this output).");
  return []() {
    std::cout << batch::reference_markdown();
    return kExitOk;
  };
});

}  // namespace
}  // namespace heliodrone::cli
