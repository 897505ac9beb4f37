// heliodrone: a thin command line over the library. Subcommands live in *_command.cpp.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/command.hpp"
#include "core/error.hpp"

namespace heliodrone::cli {

CommandRegistration::CommandRegistration(int order, CommandSetup setup) {
  registered_commands().push_back({order, std::move(setup)});
}

std::vector<RegisteredCommand>& registered_commands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

int report_error(const Error& error) {
  std::cerr << "heliodrone: " << error.to_string() << "\n";
  return exit_status(error.code);
}

CLI::Validator option_check(std::string_view id) {
  const OptionRecord& r = option_record(id);
  return CLI::Validator(
      [&r](std::string& text) -> std::string {
        if (r.type == OptionType::kChoice) return check_option(r.id, text);
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return "";  // CLI11's conversion names the bad number
        return check_option(r.id, v);
      },
      r.allowed_text());
}

std::string default_data_root() {
  namespace fs = std::filesystem;
  if (fs::exists("catalog/motors.csv") && fs::exists("formulations")) return ".";
  return HELIODRONE_SOURCE_DIR;
}

}  // namespace heliodrone::cli

namespace {
// The main job, run by `heliodrone` with no arguments.
std::vector<std::string> default_arguments() {
  return {"design", heliodrone::cli::default_data_root() + "/formulations/thesis-heliostat-cleaning.toml"};
}
}  // namespace

int main(int argc, char** argv) {
  using namespace heliodrone::cli;
  CLI::App app{
      "heliodrone: designs multirotor drones that carry ultrasonic cleaning robots across\n"
      "heliostat fields. Run with no arguments for the main job on the shipped formulation."};
  app.require_subcommand(0, 1);
  auto& commands = registered_commands();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (auto& command : commands) {
    auto before = app.get_subcommands({});
    auto runner = command.setup(app);
    auto after = app.get_subcommands({});
    CLI::App* added = nullptr;
    for (auto* sub : after) {
      if (std::find(before.begin(), before.end(), sub) == before.end()) added = sub;
    }
    runners.emplace_back(added, std::move(runner));
  }

  std::vector<std::string> args;
  if (argc <= 1) {
    args = default_arguments();
    std::reverse(args.begin(), args.end());  // CLI11 takes the vector in reverse order
  }
  try {
    if (argc <= 1) {
      app.parse(args);
    } else {
      app.parse(argc, argv);
    }
  } catch (const CLI::ParseError& e) {
    int status = app.exit(e);
    // A formulation file given without a subcommand: say which ones take it.
    if (status != 0 && argc >= 2 && std::string_view(argv[1]).ends_with(".toml")) {
      std::vector<std::string> names;
      for (const auto& [sub, runner] : runners) {
        if (sub) names.push_back(sub->get_name());
      }
      std::cerr << "heliodrone: " << argv[1] << " is a formulation: give a subcommand first, e.g. `heliodrone design "
                << argv[1] << "` (subcommands:";
      for (const auto& n : names) std::cerr << " " << n;
      std::cerr << ")\n";
    }
    return status == 0 ? 0 : kExitBadInput;
  }
  for (auto& [sub, runner] : runners) {
    if (sub && sub->parsed()) {
      try {
        return runner();
      } catch (const heliodrone::HeliodroneError& e) {
        // A command's own code (an entry point returns its errors; this is the safety net).
        return report_error(e.error());
      } catch (const std::exception& e) {
        std::cerr << "heliodrone: internal error: " << e.what() << "\n";
        return kExitFailure;
      }
    }
  }
  std::cout << app.help();
  return kExitOk;
}
