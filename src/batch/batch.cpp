#include "batch/batch.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <fmt/format.h>

#include "batch/ledger.hpp"

namespace heliodrone::batch {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// This process solves (--jobs 1, and the Python module's default).
class LocalWorker final : public Workers {
 public:
  explicit LocalWorker(CaseRunner& r) : runner_(r) {}
  int count() const override { return 1; }
  void send(int, std::size_t case_id) override { pending_ = case_id; }
  std::optional<Event> wait(double) override {
    if (!pending_) return std::nullopt;
    const std::size_t id = *pending_;
    pending_.reset();
    return Event{0, runner_.run(id).dump(), ""};
  }
  void close() override {}

 private:
  CaseRunner& runner_;
  std::optional<std::size_t> pending_;
};

// A record the manager writes itself: the worker died or was stopped.
std::string manager_record(const CaseRunner& runner, std::size_t id, const std::string& status,
                           const std::string& message, double seconds) {
  json r;
  r["case"] = id;
  r["inputs"] = runner.study().inputs(id);
  r["status"] = status;
  r["message"] = message;
  r["seconds"] = std::round(seconds * 1e6) / 1e6;
  r["provenance"] = runner.provenance();
  return r.dump();
}

std::string status_of(const std::string& text) {
  try {
    return json::parse(text).value("status", "?");
  } catch (const json::exception&) {
    return "?";
  }
}

std::string plural(std::size_t n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

}  // namespace

std::string BatchOptions::validate() const {
  if (jobs < 1 || jobs > 4096) return fmt::format("jobs = {}: must be in 1..4096", jobs);
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    return fmt::format("shard {}/{}: give I/N with 0 <= I < N", shard_index, shard_count);
  }
  if (time_limit_per_case_s && !(*time_limit_per_case_s > 0 && std::isfinite(*time_limit_per_case_s))) {
    return fmt::format("time limit per case {} s: must be a positive number", *time_limit_per_case_s);
  }
  if (resume && out_dir.empty()) return "--resume continues the batch in an output folder: give --out DIR";
  return "";
}

json BatchSummary::to_json() const {
  json j;
  j["study"] = study;
  j["status"] = limited() > 0 ? "partial" : stopped ? "stopped" : "complete";
  if (limited() > 0) {
    j["partial"] = {{"stopped_by", "limit"},
                    {"missing", fmt::format("{} cases stopped by their solve's limit (status \"limit\") before an "
                                            "optimum was proved",
                                            limited())}};
  }
  j["cases"] = cases;
  j["shard_cases"] = shard_cases;
  j["done"] = done();
  j["previous"] = previous;
  j["run"] = run;
  json s = json::object();
  for (const auto& [k, v] : by_status) s[k] = v;
  j["by_status"] = s;
  j["seconds"] = seconds;
  j["workers"] = workers;
  j["stopped"] = stopped;
  if (merged_shards > 0) j["merged_shards"] = merged_shards;
  return j;
}

std::string BatchSummary::to_text() const {
  std::string o = fmt::format("batch {}: {}{} of {} done", study, limited() > 0 ? "PARTIAL, " : "", done(),
                              plural(shard_cases, "case", "cases"));
  if (shard_cases != cases) o += fmt::format(" (this shard; the study has {})", cases);
  o += "\n";
  if (limited() > 0) {
    o += fmt::format(
        "  PARTIAL    {} stopped by their solve's limit (status limit) before an optimum was proved: "
        "their records hold the best design found, if any (exit status 4)\n",
        plural(limited(), "case was", "cases were"));
  }
  std::string counts;
  for (const auto& [k, v] : by_status) counts += fmt::format("{}{} {}", counts.empty() ? "" : ", ", v, k);
  o += fmt::format("  outcomes   {}\n", counts.empty() ? "none" : counts);
  if (merged_shards > 0) {
    o += fmt::format("  merged     {} from {} (their solves took {:.2f} s)\n", plural(previous, "case", "cases"),
                     plural(static_cast<std::size_t>(merged_shards), "shard", "shards"), seconds);
  } else {
    o += fmt::format("  this run   {} in {:.2f} s ({:.1f} cases/s) on {}", plural(run, "case", "cases"), seconds,
                     seconds > 0 ? static_cast<double>(run) / seconds : 0.0,
                     plural(static_cast<std::size_t>(workers), "worker", "workers"));
    if (previous > 0) o += fmt::format("; {} from the ledger", previous);
    o += "\n";
  }
  if (stopped) o += "  stopped before the end: the ledger is kept; rerun with --resume to finish\n";
  for (const auto& f : files) o += "  wrote      " + f + "\n";
  return o;
}

Expected<BatchResult> run_batch(const Study& study, const BatchOptions& options) {
  if (auto why = options.validate(); !why.empty())
    return Error{ErrorCode::kInvalidInput, why, SourcePos{"(options)", 0, 0, ""}};
  auto runner = CaseRunner::create(study, options.time_limit_per_case_s);
  if (!runner) return runner.error();
  return run_batch(**runner, options, nullptr);
}

Expected<BatchResult> run_batch(CaseRunner& runner, const BatchOptions& options, Workers* given) {
  if (auto why = options.validate(); !why.empty())
    return Error{ErrorCode::kInvalidInput, why, SourcePos{"(options)", 0, 0, ""}};
  const Study& study = runner.study();
  const auto t0 = Clock::now();
  BatchSummary sum;
  sum.study = study.name;
  sum.cases = study.size();
  std::vector<std::size_t> shard;
  for (std::size_t id = static_cast<std::size_t>(options.shard_index); id < study.size();
       id += static_cast<std::size_t>(options.shard_count)) {
    shard.push_back(id);
  }
  sum.shard_cases = shard.size();

  Manifest manifest;
  manifest.study = study.name;
  manifest.provenance = runner.provenance();
  manifest.cases = study.size();
  manifest.shard_index = options.shard_index;
  manifest.shard_count = options.shard_count;
  manifest.shard_cases = shard.size();
  std::optional<Ledger> ledger;
  std::map<std::size_t, std::string> done;
  if (!options.out_dir.empty()) {
    auto l = capture([&] { return Ledger::open(options.out_dir, manifest, options.resume); });
    if (!l) return l.error();
    if (!*l) return l->error();
    ledger.emplace(std::move(**l));
    done = ledger->previous();
  }
  sum.previous = done.size();
  std::vector<std::size_t> todo;
  for (std::size_t id : shard) {
    if (!done.count(id)) todo.push_back(id);
  }

  std::unique_ptr<Workers> own;
  Workers* workers = given;
  if (!workers && !todo.empty()) {
    if (options.jobs > 1) {
      own = fork_workers(runner, std::min<int>(options.jobs, static_cast<int>(todo.size())));
    } else {
      own = std::make_unique<LocalWorker>(runner);
    }
    workers = own.get();
  }
  sum.workers = workers ? workers->count() : 0;
  const double limit = options.time_limit_per_case_s.value_or(study.solver.time_limit_per_case_s);
  const double hard_limit = std::max(2 * limit, limit + 5);

  std::vector<std::optional<std::size_t>> held(workers ? static_cast<std::size_t>(workers->count()) : 0);
  std::vector<Clock::time_point> started(held.size());
  std::size_t next = 0, busy = 0;
  bool stopping = false;
  Status failure;
  auto last_progress = Clock::now() - std::chrono::seconds(1);
  auto report = [&](bool force) {
    if (!options.progress) return;
    if (!force && since(last_progress) < 0.2) return;
    last_progress = Clock::now();
    BatchProgress p;
    p.done = done.size();
    p.total = shard.size();
    p.seconds = since(t0);
    p.cases_per_s = p.seconds > 0 ? static_cast<double>(sum.run) / p.seconds : 0;
    p.seconds_left = p.cases_per_s > 0 ? static_cast<double>(p.total - p.done) / p.cases_per_s : 0;
    options.progress(p);
  };
  auto accept = [&](std::size_t id, std::string text) {
    if (ledger && failure) {
      if (auto s = ledger->append(text); !s) failure = s;
    }
    done[id] = std::move(text);
    ++sum.run;
  };
  while (workers && (next < todo.size() || busy > 0)) {
    if (!stopping && options.stop_requested && options.stop_requested()) stopping = true;
    if (!failure) stopping = true;
    for (std::size_t w = 0; w < held.size() && !stopping && next < todo.size(); ++w) {
      if (held[w]) continue;
      held[w] = todo[next++];
      started[w] = Clock::now();
      ++busy;
      workers->send(static_cast<int>(w), *held[w]);
    }
    if (busy == 0) break;
    if (auto ev = workers->wait(0.2)) {
      auto& slot = held[static_cast<std::size_t>(ev->worker)];
      if (slot) {
        const std::size_t id = *slot;
        const double secs = since(started[static_cast<std::size_t>(ev->worker)]);
        slot.reset();
        --busy;
        accept(id, ev->record.empty() ? manager_record(runner, id, "failed", ev->death, secs) : std::move(ev->record));
      }
    }
    for (std::size_t w = 0; w < held.size(); ++w) {
      if (!held[w] || since(started[w]) <= hard_limit) continue;
      if (!workers->stop_overrunning(static_cast<int>(w))) continue;
      const std::size_t id = *held[w];
      held[w].reset();
      --busy;
      accept(id,
             manager_record(runner, id, "limit",
                            fmt::format("no answer within {:g} s (twice the time limit per case, at least 5 s more): "
                                        "the worker process was stopped",
                                        hard_limit),
                            since(started[w])));
    }
    report(false);
  }
  if (own) own->close();
  sum.stopped = next < todo.size();
  sum.seconds = since(t0);
  for (const auto& [id, text] : done) ++sum.by_status[status_of(text)];
  report(true);
  if (!failure) return failure.error();

  BatchResult result;
  std::vector<std::string> sorted;
  sorted.reserve(done.size());
  for (auto& [id, text] : done) sorted.push_back(text);
  if (ledger && !sum.stopped) {
    if (auto s = ledger->finish(sorted, sum.to_json()); !s) return s.error();
    for (const char* f : {"cases.jsonl", "cases.csv", "batch.json"})
      sum.files.push_back((fs::path(options.out_dir) / f).string());
  }
  if (options.keep_records) {
    result.records.reserve(sorted.size());
    for (const auto& s : sorted) result.records.push_back(json::parse(s));
  }
  result.summary = std::move(sum);
  return result;
}

Expected<BatchSummary> merge_batches(const std::vector<std::string>& dirs, const std::string& out_dir) {
  if (dirs.empty()) return Error{ErrorCode::kInvalidInput, "merge: no folders given", SourcePos{"(options)", 0, 0, ""}};
  std::vector<Manifest> ms;
  for (const auto& d : dirs) {
    auto m = read_manifest(d);
    if (!m) return m.error();
    const std::string file = (fs::path(d) / "batch.json").string();
    if (!m->complete) {
      return Error{ErrorCode::kInvalidInput,
                   "this shard is not complete: finish it first (heliodrone batch ... --resume)",
                   SourcePos{file, 0, 0, ""}};
    }
    if (!ms.empty() && (m->provenance != ms.front().provenance || m->cases != ms.front().cases)) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("not a shard of the same batch as {} (study, inputs or options differ)", dirs.front()),
                   SourcePos{file, 0, 0, ""}};
    }
    if (!ms.empty() && m->shard_count != ms.front().shard_count) {
      return Error{ErrorCode::kInvalidInput,
                   fmt::format("shard {}/{} does not go with {}'s {}/{}", m->shard_index, m->shard_count, dirs.front(),
                               ms.front().shard_index, ms.front().shard_count),
                   SourcePos{file, 0, 0, ""}};
    }
    for (std::size_t i = 0; i < ms.size(); ++i) {
      if (ms[i].shard_index == m->shard_index) {
        return Error{ErrorCode::kInvalidInput,
                     fmt::format("shard {}/{} is given twice ({} and {})", m->shard_index, m->shard_count, dirs[i], d),
                     SourcePos{file, 0, 0, ""}};
      }
    }
    ms.push_back(std::move(*m));
  }
  const int n = ms.front().shard_count;
  if (static_cast<int>(ms.size()) != n) {
    std::set<int> have;
    for (const auto& m : ms) have.insert(m.shard_index);
    int missing = 0;
    while (have.count(missing)) ++missing;
    return Error{ErrorCode::kInvalidInput,
                 fmt::format("shards of {} given, {} needed: shard {}/{} is missing", ms.size(), n, missing, n),
                 SourcePos{"(options)", 0, 0, ""}};
  }
  std::map<std::size_t, std::string> all;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const std::string file = (fs::path(dirs[i]) / "cases.jsonl").string();
    std::ifstream in(file, std::ios::binary);
    if (!in) return Error{ErrorCode::kIo, "cannot read the shard's records", SourcePos{file, 0, 0, ""}};
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      std::size_t id = 0;
      try {
        id = json::parse(line).at("case").get<std::size_t>();
      } catch (const json::exception&) {
        return Error{ErrorCode::kInvalidInput, "not a record", SourcePos{file, line_no, 0, ""}};
      }
      if (!all.emplace(id, line).second) {
        return Error{ErrorCode::kInvalidInput, fmt::format("case {} is in two shards", id),
                     SourcePos{file, line_no, 0, ""}};
      }
    }
  }
  for (std::size_t id = 0; id < ms.front().cases; ++id) {
    if (!all.count(id)) {
      return Error{ErrorCode::kInvalidInput, fmt::format("case {} is in no shard", id), SourcePos{"(merge)", 0, 0, ""}};
    }
  }
  BatchSummary sum;
  sum.study = ms.front().study;
  sum.cases = sum.shard_cases = ms.front().cases;
  sum.previous = all.size();
  sum.workers = 0;
  sum.merged_shards = static_cast<int>(ms.size());
  double seconds = 0;
  for (const auto& m : ms) seconds += m.summary.value("seconds", 0.0);
  sum.seconds = seconds;
  std::vector<std::string> sorted;
  for (auto& [id, text] : all) {
    ++sum.by_status[status_of(text)];
    sorted.push_back(std::move(text));
  }
  Manifest out = ms.front();
  out.shard_index = 0;
  out.shard_count = 1;
  out.shard_cases = out.cases;
  out.complete = true;
  out.summary = sum.to_json();
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (fs::exists(fs::path(out_dir) / "batch.json") || fs::exists(fs::path(out_dir) / "cases.jsonl")) {
    return Error{ErrorCode::kInvalidInput, "the folder holds a batch already: give another --out",
                 SourcePos{out_dir, 0, 0, ""}};
  }
  if (auto s = write_outputs(out_dir, sorted, out); !s) return s.error();
  for (const char* f : {"cases.jsonl", "cases.csv", "batch.json"})
    sum.files.push_back((fs::path(out_dir) / f).string());
  return sum;
}

}  // namespace heliodrone::batch
