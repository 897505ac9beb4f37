// The batch as a library call: its records are the design job's answers case by case, the same
// with worker processes as in one process, and the ledger survives what a kill leaves.
#include <fstream>

#include <gtest/gtest.h>

#include "batch/batch.hpp"
#include "batch/ledger.hpp"
#include "batch_test_support.hpp"
#include "catalog/catalog_io.hpp"
#include "jobs/design_job.hpp"

namespace heliodrone::batch {
namespace {

using testing::kCorpus;
using testing::kSource;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::vector<json> without_seconds(std::vector<json> rs) {
  for (auto& r : rs) r.erase("seconds");
  return rs;
}

Study study(const std::string& name) {
  auto s = load_study((kCorpus / name).string());
  if (!s) throw HeliodroneError(s.error());
  return *s;
}

std::vector<json> run(const Study& s, int jobs, const std::string& out = "") {
  BatchOptions o;
  o.jobs = jobs;
  o.out_dir = out;
  auto r = run_batch(s, o);
  if (!r) throw HeliodroneError(r.error());
  EXPECT_EQ(r->summary.by_status.size(), 1u);
  return r->records;
}

// The case run alone: the formulation read with every input as an override, a fresh problem.
json alone(const Study& s, std::size_t id) {
  std::vector<Override> overrides;
  const json inputs = s.inputs(id);
  for (const auto& [k, v] : inputs.items()) overrides.push_back({k, v.dump()});
  auto f = load_formulation(s.formulation_path, overrides);
  if (!f) throw HeliodroneError(f.error());
  auto c = load_catalog(f->catalog_dir);
  auto job = jobs::DesignJob::create(*f, *c);
  jobs::DesignJobOptions o;
  o.nlp = s.solver.nlp;
  o.explain = false;
  return job->run(o).to_json();
}

// A record against the design job's JSON of the same case: status, objective, every design id
// and figure, every constraint's value, limit, slack and activity, exactly.
void expect_same(const json& rec, const json& d) {
  EXPECT_EQ(rec["status"], d["status"]) << rec["inputs"];
  EXPECT_EQ(rec["objective"]["value"], d["objective"]["value"]) << rec["inputs"];
  for (const auto& [k, v] : rec["design"].items()) EXPECT_EQ(v, d["design"][k]) << k << " " << rec["inputs"];
  EXPECT_EQ(rec["performance"], d["design"]["performance"]) << rec["inputs"];
  ASSERT_EQ(rec["constraints"].size(), d["design"]["constraints"].size());
  for (const auto& c : d["design"]["constraints"]) {
    const auto& r = rec["constraints"][c["name"].get<std::string>()];
    for (const char* f : {"value", "limit", "slack", "active"}) EXPECT_EQ(r[f], c[f]) << c["name"] << "." << f;
  }
}

TEST(Batch, RecordsAreTheDesignJobsAnswersCaseByCase) {
  // Re-solved parameters (water, altitude, temperature, a constraint limit) and rebuilt
  // structures (rotor sets, a constraint switched off, a string) against fresh builds.
  for (const char* name : {"one-by-one.toml", "case-list.toml"}) {
    const Study s = study(name);
    const auto recs = run(s, 1);
    ASSERT_EQ(recs.size(), s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_EQ(recs[i]["case"], i);
      expect_same(recs[i], alone(s, i));
    }
  }
}

TEST(Batch, TwoWorkerProcessesGiveTheSameRecordsAsOneProcess) {
  for (const char* name : {"one-by-one.toml", "lhs-distributions.toml", "case-list.toml"}) {
    const Study s = study(name);
    EXPECT_EQ(without_seconds(run(s, 2)), without_seconds(run(s, 1))) << name;
  }
}

TEST(Batch, StructuralKeysRebuildOncePerDistinctSet) {
  const Study s = study("case-list.toml");
  auto runner = CaseRunner::create(s);
  ASSERT_TRUE(runner) << runner.error().to_string();
  for (std::size_t i = 0; i < s.size(); ++i) (void)(*runner)->run(i);
  // base; [4]; [4, 6] + "combinations"; false + [6] (case 3 is case 0's structure: re-solved)
  EXPECT_EQ((*runner)->jobs_built(), 4u);
}

TEST(Batch, AValueTheFormulationReaderRefusesIsRefusedAtItsPositionInTheStudy) {
  const fs::path dir = testing::fresh_dir("reader");
  std::ofstream(dir / "s.toml") << "[study]\nformulation = \""
                                << (kSource / "formulations" / "thesis-40min.toml").string()
                                << "\"\n[[study.parameters]]\nkey = \"design.batteries.capacity_max_mAh\"\n"
                                   "values = [40000, 500]\n";
  auto s = load_study((dir / "s.toml").string());
  ASSERT_TRUE(s) << s.error().to_string();
  auto r = CaseRunner::create(*s);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidInput);
  const std::string text = r.error().to_string();
  EXPECT_EQ(text.rfind((dir / "s.toml").string() + ":5:18:", 0), 0u) << text;
  EXPECT_NE(text.find("capacity_max_mAh = 500"), std::string::npos) << text;
}

TEST(Batch, ACoupledStudyKeepsTheLoopAndTheDrone) {
  const Study s = study("coupled.toml");
  const auto recs = run(s, 1);
  ASSERT_EQ(recs.size(), 2u);
  for (const auto& r : recs) {
    EXPECT_EQ(r["status"], "design");
    EXPECT_EQ(r["loop"]["devices"], 4);  // the thesis's buffer rule
    EXPECT_EQ(r["loop"]["cycles_per_day"], 2);
    EXPECT_TRUE(r["design"]["motor"].is_string());
    EXPECT_TRUE(r["joint"].is_null());  // joint = false
    // The objective carries its unit, as the design job's records do.
    EXPECT_EQ(r["objective"]["name"], "min-fleet-cost");
    EXPECT_EQ(r["objective"]["unit"], "USD");
    EXPECT_GT(r["objective"]["value"].get<double>(), 0);
  }
}

TEST(Batch, InfeasibleAndImpossibleCasesAreRecordedAndTheBatchGoesOn) {
  const Study s = study("outcomes.toml");
  for (int jobs : {1, 2}) {
    BatchOptions o;
    o.jobs = jobs;
    auto r = run_batch(s, o);
    ASSERT_TRUE(r) << r.error().to_string();
    ASSERT_EQ(r->records.size(), 3u);
    EXPECT_EQ(r->records[0]["status"], "optimal");
    EXPECT_EQ(r->records[1]["status"], "infeasible");
    EXPECT_TRUE(r->records[1]["design"].is_null());
    EXPECT_EQ(r->records[2]["status"], "error");
    EXPECT_NE(r->records[2]["message"].get<std::string>().find("below capacity_min_mAh"), std::string::npos);
    EXPECT_EQ(r->summary.by_status,
              (std::map<std::string, std::size_t>{{"error", 1}, {"infeasible", 1}, {"optimal", 1}}));
  }
}

TEST(Batch, ATimeLimitPerCaseIsRecordedAsLimitWithTheBestDesignFound) {
  const Study s = study("one-by-one.toml");
  BatchOptions o;
  o.time_limit_per_case_s = 1e-6;
  auto r = run_batch(s, o);
  ASSERT_TRUE(r) << r.error().to_string();
  for (const auto& rec : r->records) {
    EXPECT_EQ(rec["status"], "limit");
    EXPECT_NE(rec["message"].get<std::string>().find("time limit"), std::string::npos);
    EXPECT_EQ(rec["provenance"]["solver"]["time_limit_per_case_s"], 1e-6);
  }
  // The batch says it is partial, in JSON and on its first line.
  EXPECT_EQ(r->summary.limited(), r->records.size());
  EXPECT_EQ(r->summary.to_json()["status"], "partial");
  const std::string text = r->summary.to_text();
  EXPECT_NE(text.substr(0, text.find('\n')).find("PARTIAL"), std::string::npos) << text;
  // Without the limit: complete.
  auto full = run_batch(s, BatchOptions{});
  ASSERT_TRUE(full) << full.error().to_string();
  EXPECT_EQ(full->summary.limited(), 0u);
  EXPECT_EQ(full->summary.to_json()["status"], "complete");
}

TEST(Ledger, AResumeCutsATornLastLineAndRunsOnlyWhatIsMissing) {
  const Study s = study("case-list.toml");
  const fs::path dir = testing::fresh_dir("torn");
  const auto full = run(s, 1, (dir / "full").string());
  // A ledger as a kill leaves it: two records in, the third half written.
  const fs::path out = dir / "killed";
  BatchOptions o;
  o.out_dir = out.string();
  o.stop_requested = [] { return true; };  // stops before any case: the manifest and an empty ledger
  ASSERT_TRUE(run_batch(s, o));
  {
    std::ofstream l(out / "cases.jsonl", std::ios::app | std::ios::binary);
    l << full[1].dump() << "\n" << full[3].dump() << "\n" << full[0].dump().substr(0, 40);
  }
  o.stop_requested = nullptr;
  o.resume = true;
  auto r = run_batch(s, o);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->summary.previous, 2u);
  EXPECT_EQ(r->summary.run, 2u);
  EXPECT_EQ(testing::records(out / "cases.jsonl"), without_seconds(full));
  // Without --resume the folder is refused; with another study's inputs too.
  o.resume = false;
  auto again = run_batch(s, o);
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("--resume"), std::string::npos);
  Study other = s;
  other.solver.active_tolerance = 0.01;
  o.resume = true;
  auto foreign = run_batch(other, o);
  ASSERT_FALSE(foreign);
  EXPECT_NE(foreign.error().message.find("other inputs"), std::string::npos) << foreign.error().to_string();
  // It names the input that changed, with both values.
  EXPECT_NE(foreign.error().message.find("solver.active_tolerance: was 0.001, now 0.01"), std::string::npos)
      << foreign.error().to_string();
}

TEST(Ledger, TheCsvIsOneRowPerRecordWithAColumnPerLeaf) {
  std::vector<json> rs = {
      json::parse(R"({"case":0,"inputs":{"a.b":[4,6]},"status":"infeasible","design":null,"seconds":1})"),
      json::parse(R"({"case":1,"inputs":{"a.b":[4]},"status":"optimal","design":{"motor":"m, \"x\""},"seconds":2})")};
  EXPECT_EQ(records_csv(rs),
            "case,inputs.a.b,status,design.motor,seconds\n"
            "0,\"[4,6]\",infeasible,,1\n"
            "1,[4],optimal,\"m, \"\"x\"\"\",2\n");
}

}  // namespace
}  // namespace heliodrone::batch
