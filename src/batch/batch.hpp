#pragma once
// The batch job as a library call: a study's cases solved on worker processes (fork), in this
// process, or on MPI ranks (batch_mpi.hpp), with an append-only ledger (ledger.hpp), resume,
// shards and merge. A manager hands out one case at a time to whichever worker is free (dynamic
// distribution: case times vary 10-100x) and alone writes the output; the records are sorted by
// case id at the end, so the output is the same whatever the number of workers.
//
//   auto study = batch::load_study("formulations/studies/thesis-payload-flight-time.toml");
//   batch::BatchOptions o;  o.jobs = 2;  o.out_dir = "out";
//   auto r = batch::run_batch(*study, o);   // r->records: one JSON object per case
//
// Worker processes, not threads: Ipopt 3.11 with MUMPS is not thread-safe. Each worker builds
// the problem once (forked from the manager after it is built) and re-solves it per case.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../core/expected.hpp"
#include "case_runner.hpp"
#include "study.hpp"

namespace heliodrone::batch {

struct HELIODRONE_EXPORT BatchProgress {
  std::size_t done = 0, total = 0;  // of this run (a resume counts what was there as done)
  double seconds = 0;
  double cases_per_s = 0;
  double seconds_left = 0;  // estimate
};

struct HELIODRONE_EXPORT BatchOptions {
  int jobs = 1;                                 // worker processes (1: this process solves)
  std::string out_dir;                          // "": no files, the records are only returned
  bool resume = false;                          // continue the batch in out_dir
  int shard_index = 0, shard_count = 1;         // this run takes the cases with id % count == index
  std::optional<double> time_limit_per_case_s;  // replaces the study's
  bool keep_records = true;                     // return the records (a large batch to files may not want them)
  // Polled between cases: true stops handing out cases; the running ones finish and are kept.
  std::function<bool()> stop_requested;
  std::function<void(const BatchProgress&)> progress;  // about every 0.2 s and at the end
  // "" when valid, else what is wrong.
  std::string validate() const;
};

struct HELIODRONE_EXPORT BatchSummary {
  std::string study;
  std::size_t cases = 0;                         // of the study
  std::size_t shard_cases = 0;                   // of this shard
  std::size_t previous = 0;                      // already in the ledger (resume)
  std::size_t run = 0;                           // solved now
  std::map<std::string, std::size_t> by_status;  // optimal, infeasible, limit, error, failed, ...
  double seconds = 0;
  int workers = 1;
  bool stopped = false;            // by stop_requested: the ledger is resumable
  int merged_shards = 0;           // batch merge: the shards joined (their cases are `previous`)
  std::vector<std::string> files;  // written (complete batches)

  std::size_t done() const { return previous + run; }
  // Cases whose solve was stopped by a limit (time, nodes) before it proved its answer: the
  // batch is then partial (exit status 4), though every case ran.
  std::size_t limited() const {
    const auto it = by_status.find("limit");
    return it == by_status.end() ? 0 : it->second;
  }
  nlohmann::ordered_json to_json() const;
  std::string to_text() const;  // the summary `heliodrone batch` prints
};

struct HELIODRONE_EXPORT BatchResult {
  BatchSummary summary;
  std::vector<nlohmann::ordered_json> records;  // sorted by case id (all done, previous included)
};

// One worker's channel, as the manager sees it (local, fork pool, MPI).
class HELIODRONE_EXPORT Workers {
 public:
  virtual ~Workers() = default;
  virtual int count() const = 0;
  virtual void send(int worker, std::size_t case_id) = 0;
  struct Event {
    int worker = -1;
    std::string record;  // the record's JSON text; "" when the worker died
    std::string death;   // why it died, with the case it held
  };
  // The next finished case (or death) within `timeout_s`; nullopt when none.
  virtual std::optional<Event> wait(double timeout_s) = 0;
  // Stops a worker whose case runs past `hard_limit_s` (fork pool); false when it cannot.
  virtual bool stop_overrunning(int /*worker*/) { return false; }
  virtual void close() = 0;
};

// Runs the study with a ready CaseRunner (the manager's) on `workers` (nullptr: chosen by
// options.jobs: this process, or a fork pool).
HELIODRONE_EXPORT Expected<BatchResult> run_batch(const Study& study, const BatchOptions& options);
HELIODRONE_EXPORT Expected<BatchResult> run_batch(CaseRunner& runner, const BatchOptions& options, Workers* workers);

// Joins the output folders of the shards of one study (each complete; together every case
// exactly once) into `out_dir`.
HELIODRONE_EXPORT Expected<BatchSummary> merge_batches(const std::vector<std::string>& dirs,
                                                       const std::string& out_dir);

// The fork pool (batch_pool.cpp): `n` worker processes forked from this one, each with a copy
// of `runner` (which this process then leaves unused).
HELIODRONE_EXPORT std::unique_ptr<Workers> fork_workers(CaseRunner& runner, int n);

}  // namespace heliodrone::batch
