#include "core/options.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace heliodrone {
namespace {

constexpr double kInf = 1e308;

OptionRecord integer(std::string_view id, std::string_view flag, double lo, double hi, std::string_view def,
                     std::string_view doc) {
  return {id, flag, OptionType::kInteger, Range::closed(lo, hi), {}, def, doc};
}
OptionRecord real(std::string_view id, std::string_view flag, Range range, std::string_view def, std::string_view doc) {
  return {id, flag, OptionType::kReal, range, {}, def, doc};
}
OptionRecord choice(std::string_view id, std::string_view flag, std::vector<std::string_view> choices,
                    std::string_view def, std::string_view doc) {
  return {id, flag, OptionType::kChoice, {}, std::move(choices), def, doc};
}

const std::vector<OptionRecord>& records() {
  static const std::vector<OptionRecord> r = {
      // The design job (heliodrone design; jobs::DesignJobOptions; a batch study's [solver]).
      choice("design.solver", "--solver", {"bnb", "enumerate", "bonmin"}, "bnb",
             "bnb (branch-and-bound), enumerate (every leaf), bonmin (the peer baseline, when built)"),
      choice("design.nlp", "--nlp", {"ipopt", "nlopt", "none"}, "ipopt",
             "NLP backend at the branch-and-bound's nodes; none: exact bracketing only (the coupled job's "
             "default, the same answers faster)"),
      integer("design.max_nodes", "--max-nodes", 1, 1e12, "10000000", "node limit of the branch-and-bound"),
      real("design.time_limit_s", "--time-limit", Range::positive(), "3600", "wall-clock limit [s]"),
      integer("design.top", "--top", 1, 10000, "1",
              "the N best distinct designs (by catalogue choice), best first, with what each loses against the "
              "best; exactly enumeration's N best"),
      real("design.active_tolerance", "--active-tolerance", Range::closed(0, 0.5), "0.001",
           "a constraint within this share of its limit is reported active"),
      integer("design.explain_count", "", 0, 1e6, "5", "excluded better designs listed at most"),
      // The coupled job (heliodrone design on a formulation with [field]/[path]).
      choice("coupled.nlp", "--nlp", {"ipopt", "nlopt", "none"}, "none",
             "NLP backend at the nodes of each drone's branch-and-bound"),
      integer("coupled.max_drones", "--max-drones", 1, 1000, "[coupled] max_drones",
              "drones available for the cleaning period"),
      // The branch-and-bound itself (bnb::SolverOptions), for library callers.
      choice("bnb.nlp", "", {"none", "ipopt", "nlopt", "nlopt-*"}, "none",
             "node NLP: none (exact bracketing), ipopt, nlopt (SLSQP) or nlopt-ALGORITHM by NLopt's name"),
      choice("bnb.leaf_nlp", "", {"none", "ipopt", "nlopt", "nlopt-*"}, "none",
             "the certified leaf solves' NLP (none: the leaf's own bracketing)"),
      real("bnb.leaf_relative_gap", "", Range{0, 1, true, true}, "1e-4", "relative gap of a certified leaf solve"),
      real("bnb.relative_gap", "", Range::non_negative(), "1e-9", "relative optimality gap at which a node is pruned"),
      real("bnb.absolute_gap", "", Range::non_negative(), "1e-12", "absolute optimality gap"),
      integer("bnb.enumerate_below", "", 1, 1e12, "48", "a node with this many leaves or fewer is enumerated"),
      integer("bnb.propagation_rounds", "", 0, 1e6, "4", "bound propagation rounds at a node"),
      real("bnb.progress_interval_s", "", Range::positive(), "0.5", "seconds between progress calls"),
      // Pareto fronts (heliodrone pareto; pareto::FrontOptions).
      integer("pareto.points", "--points", 2, 100000, "60",
              "points listed at most: a continuous stretch is sampled to this many (two more beside each switch "
              "point); a finite front is searched to the end and this many listed, the rest counted"),
      real("pareto.hv_tolerance", "--hv-tolerance", Range::left_open(0, 0.5), "0.001",
           "continuous stretches: stop bisecting when the largest open gap is below this share of the hypervolume"),
      real("pareto.switch_tolerance", "--switch-tolerance", Range::left_open(0, 0.05), "1e-6",
           "switch points to this share of the range of the objective they lie in"),
      choice("pareto.nlp", "--nlp", {"none", "ipopt", "nlopt"}, "none",
             "node NLP of the branch-and-bound: none (exact bracketing), ipopt, nlopt"),
      real("pareto.time_limit_s", "--time-limit", Range::positive(), "600",
           "wall-clock limit [s] of a design front (a front it stops is partial, exit status 4)"),
      real("pareto.active_tolerance", "", Range::closed(0, 0.5), "0.001",
           "constraint activity in the points' design records"),
      integer("pareto.max_drones", "--max-drones", 1, 1000, "[coupled] max_drones", "coupled fronts: drones available"),
      // Sensitivity studies (heliodrone sensitivity; sensitivity::StudyOptions).
      choice("sensitivity.nlp", "--nlp", {"ipopt", "nlopt"}, "ipopt",
             "solver of the continuous problem for the multipliers: ipopt, or nlopt (least-squares multipliers "
             "on the active set)"),
      // Batch studies (heliodrone batch; a study's [solver] keys carry the same names).
      integer("batch.jobs", "--jobs,-j", 1, 4096, "1",
              "worker processes (each builds the problem once and re-solves per case)"),
      real("batch.time_limit_per_case_s", "--time-limit-per-case", Range::positive(), "3600",
           "seconds per case (checked between NLP solves; with --jobs N >= 2 a case running past twice the "
           "limit, and 5 s more, is stopped and recorded as `limit`)"),
      choice("batch.solver", "", {"bnb", "enumerate", "bonmin"}, "bnb", "design job: as design.solver"),
      choice("batch.nlp", "", {"ipopt", "nlopt", "none"}, "ipopt (design), none (coupled)",
             "node NLP of each case's branch-and-bound"),
      real("batch.active_tolerance", "", Range::closed(0, 0.5), "0.001", "design job: as design.active_tolerance"),
      integer("batch.max_nodes", "", 1, 1e12, "10000000", "design job: node limit per case"),
  };
  return r;
}

bool matches(std::string_view choice, std::string_view value) {
  if (!choice.empty() && choice.back() == '*') {
    const auto prefix = choice.substr(0, choice.size() - 1);
    return value.size() > prefix.size() && value.substr(0, prefix.size()) == prefix;
  }
  return choice == value;
}

std::string choice_words(const std::vector<std::string_view>& choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    std::string c(choices[i]);
    if (!c.empty() && c.back() == '*') c = c.substr(0, c.size() - 1) + "<algorithm>";
    out += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + c;
  }
  return out;
}

}  // namespace

std::string_view OptionRecord::name() const {
  const auto dot = id.find('.');
  return dot == std::string_view::npos ? id : id.substr(dot + 1);
}

std::string OptionRecord::allowed_text() const {
  if (type == OptionType::kChoice) return choice_words(choices);
  if (type == OptionType::kInteger) {
    auto end = [](double x) { return x >= kInf ? std::string("inf") : fmt::format("{:.0f}", x); };
    return fmt::format("{} to {}", end(range.lo), end(range.hi));
  }
  return range.to_string();
}

std::string OptionRecord::help(const std::string& more) const {
  return fmt::format("{}{} (default {})", doc, more, default_text);
}

std::span<const OptionRecord> option_records() { return records(); }

const OptionRecord& option_record(std::string_view id) {
  for (const auto& r : records()) {
    if (r.id == id) return r;
  }
  throw std::logic_error(fmt::format("no option record '{}'", id));
}

std::string check_option(std::string_view id, double value) {
  const auto& r = option_record(id);
  if (r.type == OptionType::kChoice) throw std::logic_error(fmt::format("option '{}' takes a name", id));
  const bool whole = r.type != OptionType::kInteger || std::floor(value) == value;
  if (r.range.contains(value) && whole) return "";
  return fmt::format("{} = {}: must be {}{}", r.name(), value,
                     r.type == OptionType::kInteger ? "an integer from " : "in ", r.allowed_text());
}

std::string check_option(std::string_view id, std::string_view value) {
  const auto& r = option_record(id);
  if (r.type != OptionType::kChoice) throw std::logic_error(fmt::format("option '{}' takes a number", id));
  for (auto c : r.choices) {
    if (matches(c, value)) return "";
  }
  return fmt::format("{} = '{}': must be {}", r.name(), value, choice_words(r.choices));
}

std::string options_reference_markdown() {
  std::string out =
      "# Solver and study options\n\n"
      "Generated by `heliodrone reference` from the option records (src/core/options.cpp), the one\n"
      "table the command line, the library's options, batch studies and the Python module check against.\n"
      "A flag is the option on its job's command; a batch study's `[solver]` keys carry the `batch.` names.\n";
  std::string_view job;
  for (const auto& r : records()) {
    const auto j = r.id.substr(0, r.id.find('.'));
    if (j != job) {
      job = j;
      out += fmt::format(
          "\n## {}\n\n| option | flag | allowed | default | meaning |\n| --- | --- | --- | --- | --- |\n", job);
    }
    out += fmt::format("| `{}` | {} | {} | {} | {} |\n", r.name(), r.flag.empty() ? "" : fmt::format("`{}`", r.flag),
                       r.allowed_text(), r.default_text, r.doc);
  }
  return out;
}

}  // namespace heliodrone
