// The option records (core/options.hpp): one range, one message, wherever an option is taken.
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "batch/study.hpp"
#include "cli/cli_runner.hpp"
#include "core/error.hpp"
#include "core/options.hpp"
#include "formulation/coupled_section.hpp"
#include "jobs/design_job.hpp"
#include "pareto/design_front.hpp"

namespace heliodrone {
namespace {

const std::string kSource = HELIODRONE_SOURCE_DIR;

TEST(Options, EveryRecordIsWellFormedAndItsDefaultIsAllowed) {
  std::set<std::string> ids;
  for (const auto& r : option_records()) {
    EXPECT_TRUE(ids.insert(std::string(r.id)).second) << r.id << " twice";
    EXPECT_NE(r.id.find('.'), std::string_view::npos) << r.id;
    EXPECT_FALSE(r.doc.empty()) << r.id;
    EXPECT_FALSE(r.default_text.empty()) << r.id;
    if (r.type == OptionType::kChoice) {
      ASSERT_FALSE(r.choices.empty()) << r.id;
      // A default that is one name is one of the choices.
      if (r.default_text.find(' ') == std::string_view::npos) {
        EXPECT_EQ(check_option(r.id, r.default_text), "") << r.id;
      }
    } else if (r.default_text.find_first_not_of("0123456789.e-") == std::string_view::npos) {
      EXPECT_EQ(check_option(r.id, std::stod(std::string(r.default_text))), "") << r.id;
    }
  }
  // Flags are unique on each job's command.
  std::set<std::string> flags;
  for (const auto& r : option_records()) {
    if (r.flag.empty()) continue;
    const std::string job(r.id.substr(0, r.id.find('.')));
    EXPECT_TRUE(flags.insert(job + " " + std::string(r.flag)).second) << r.id;
  }
}

TEST(Options, ChecksGiveOneMessage) {
  EXPECT_EQ(check_option("design.active_tolerance", 0.5), "");
  EXPECT_EQ(check_option("design.active_tolerance", 0.6), "active_tolerance = 0.6: must be in [0, 0.5]");
  EXPECT_EQ(check_option("design.top", 2.5), "top = 2.5: must be an integer from 1 to 10000");
  EXPECT_EQ(check_option("design.top", 10001), "top = 10001: must be an integer from 1 to 10000");
  EXPECT_NE(check_option("design.time_limit_s", std::nan("")), "");
  EXPECT_EQ(check_option("bnb.nlp", "nlopt-LD_MMA"), "");
  EXPECT_EQ(check_option("bnb.nlp", "nlopt-"), "nlp = 'nlopt-': must be none, ipopt, nlopt or nlopt-<algorithm>");
  EXPECT_EQ(check_option("sensitivity.nlp", "none"), "nlp = 'none': must be ipopt or nlopt");
  EXPECT_THROW((void)check_option("design.nlp", 1.0), std::logic_error);
  EXPECT_THROW((void)option_record("design.no_such_option"), std::logic_error);
}

TEST(Options, TheLibrarysValidatorsSayWhatTheRecordSays) {
  jobs::DesignJobOptions d;
  d.active_tolerance = 0.6;
  EXPECT_EQ(d.validate(), check_option("design.active_tolerance", 0.6));
  d = {};
  d.top = 20000;
  EXPECT_EQ(d.validate(), check_option("design.top", 20000));
  bnb::SolverOptions s;
  s.top = 20000;  // the branch-and-bound takes the design job's range, not one of its own
  EXPECT_EQ(s.validate(), check_option("design.top", 20000));
  s = {};
  s.nlp = "snopt";
  EXPECT_EQ(s.validate(), check_option("bnb.nlp", "snopt"));
  pareto::FrontOptions f;
  f.hv_tolerance = 0.7;
  EXPECT_EQ(f.validate(), check_option("pareto.hv_tolerance", 0.7));
  f = {};
  f.switch_tolerance = 0.07;
  EXPECT_EQ(f.validate(), check_option("pareto.switch_tolerance", 0.07));
}

TEST(Options, TheCommandLineAndABatchStudyRefuseWhatTheRecordRefuses) {
  const auto dir = cli::testing::scratch_dir("options_");
  const std::string f = kSource + "/formulations/thesis-40min.toml";
  auto r = cli::testing::run_heliodrone(dir, "design '" + f + "' --active-tolerance 0.6");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(check_option("design.active_tolerance", 0.6)), std::string::npos) << r.err;
  r = cli::testing::run_heliodrone(dir, "pareto '" + f + "' --objectives mass,flight-time --hv-tolerance 0.7");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(check_option("pareto.hv_tolerance", 0.7)), std::string::npos) << r.err;
  r = cli::testing::run_heliodrone(dir, "sensitivity '" + f + "' --nlp none");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(check_option("sensitivity.nlp", "none")), std::string::npos) << r.err;
  // --help shows the record's allowed values and default.
  r = cli::testing::run_heliodrone(dir, "design --help");
  EXPECT_NE(r.out.find(std::string(option_record("design.active_tolerance").allowed_text())), std::string::npos);

  const auto study = dir / "study.toml";
  std::ofstream(study) << "[study]\nname = \"t\"\nformulation = \"" << f
                       << "\"\n[[study.parameters]]\nkey = \"design.payload.water_g\"\nvalues = [600]\n"
                          "[study.solver]\nactive_tolerance = 0.6\n";
  const auto s = batch::load_study(study.string());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where.field, "study.solver.active_tolerance") << s.error().to_string();
  EXPECT_NE(s.error().message.find(option_record("batch.active_tolerance").range.to_string()), std::string::npos)
      << s.error().to_string();
}

TEST(Options, AnEnumsNamesAreOneTable) {
  for (const auto& name : joint_objective_names()) {
    JointObjective o{};
    ASSERT_TRUE(joint_objective_from_string(name, o)) << name;
    EXPECT_EQ(to_string(o), name);
  }
  JointObjective o = JointObjective::kMinFieldTime;
  EXPECT_FALSE(joint_objective_from_string("min-cost", o));
  EXPECT_EQ(o, JointObjective::kMinFieldTime);
  EXPECT_EQ(joint_objective_names().size(), 3u);
}

TEST(Outcome, EveryErrorCodeHasOneOutcome) {
  EXPECT_EQ(outcome_of(ErrorCode::kInvalidInput), Outcome::kInvalidInput);
  EXPECT_EQ(outcome_of(ErrorCode::kInfeasible), Outcome::kInfeasible);
  for (auto c : {ErrorCode::kIo, ErrorCode::kSolverFailure, ErrorCode::kUnavailable, ErrorCode::kInternal}) {
    EXPECT_EQ(outcome_of(c), Outcome::kFailed) << to_string(c);
  }
}

}  // namespace
}  // namespace heliodrone
