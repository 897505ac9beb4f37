// heliodrone batch: a study of many cases (src/batch/), locally on worker processes or under
// mpirun across machines; heliodrone batch merge: shards joined. Parses, calls, prints.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "batch/batch.hpp"
#include "batch/batch_mpi.hpp"
#include "cli/command.hpp"
#include "core/output_files.hpp"

namespace heliodrone::cli {
namespace {

struct BatchArgs {
  std::string study;
  int jobs = 1;
  std::string out;
  bool resume = false;
  std::string shard;
  double time_limit = 0;
  std::string format = "text";
  std::vector<std::string> merge_dirs;
  std::string merge_out;
};

std::string duration_text(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const long long t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{} h {:02} min", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{} min {:02} s", t / 60, t % 60);
  return fmt::format("{} s", t);
}

int fail(const Error& e, bool quiet) {
  if (!quiet) std::cerr << "heliodrone: " << e.to_string() << "\n";
  return exit_status(e.code);
}

void parse_shard(const std::string& text, batch::BatchOptions& o) {
  int i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n) {
    throw_input_error(SourcePos{"(options)", 0, 0, "--shard"},
                      fmt::format("'{}': give I/N, the shard index I from 0 to N - 1 of N shards (e.g. 0/4)", text));
  }
  o.shard_index = i;
  o.shard_count = n;
}

int run_merge(const BatchArgs& a) {
  auto s = batch::merge_batches(a.merge_dirs, a.merge_out);
  if (!s) return fail(s.error(), false);
  if (a.format == "json") {
    std::cout << s->to_json().dump(2) << "\n";
  } else {
    std::cout << s->to_text();
  }
  return kExitOk;
}

int run_batch_command(const BatchArgs& a) {
  const bool mpi = batch::mpi_launched();
  const bool quiet = mpi && batch::mpi_rank_hint() != 0;  // rank 0 alone speaks
  if (a.study.empty()) {
    return fail(Error{ErrorCode::kInvalidInput, "give a STUDY file (or `batch merge DIR... --out DIR`)", {}}, quiet);
  }
  if (mpi && !batch::mpi_built()) {
    return fail(Error{ErrorCode::kInvalidInput,
                      "started by mpirun, but this heliodrone was built without MPI (install libopenmpi-dev and "
                      "rebuild): run it without mpirun, with --jobs N",
                      {}},
                quiet);
  }
  if (mpi && a.jobs != 1) {
    return fail(Error{ErrorCode::kInvalidInput, "--jobs is for local runs; under mpirun the ranks are the workers", {}},
                quiet);
  }
  batch::BatchOptions o;
  o.jobs = a.jobs;
  o.resume = a.resume;
  if (!a.shard.empty()) parse_shard(a.shard, o);
  if (a.time_limit > 0) o.time_limit_per_case_s = a.time_limit;
  o.keep_records = false;
  auto study = batch::load_study(a.study);
  if (!study) return fail(study.error(), quiet);
  o.out_dir = a.out.empty() ? "batch-" + study->name : a.out;
  if (auto why = o.validate(); !why.empty())
    return fail(Error{ErrorCode::kInvalidInput, why, {"(options)", 0, 0, ""}}, quiet);
  auto runner = batch::CaseRunner::create(*study, o.time_limit_per_case_s);
  if (!runner) return fail(runner.error(), quiet);

  // Ctrl-C (or SIGTERM) stops handing out cases; the running ones finish and are kept.
  OutputFiles::hold_signals();
  o.stop_requested = [] { return OutputFiles::held_signal() != 0; };
  const bool tty = isatty(fileno(stderr)) && !quiet;
  if (tty) {
    o.progress = [](const batch::BatchProgress& p) {
      std::cerr << fmt::format("\r  {}/{} cases, {:.1f} cases/s, {} left   ", p.done, p.total, p.cases_per_s,
                               duration_text(p.seconds_left))
                << std::flush;
    };
  }
  Expected<batch::BatchResult> r = Error{ErrorCode::kInternal, "not run", {}};
  if (mpi) {
    auto outcome = batch::run_batch_mpi(**runner, o);
    if (!outcome.manager) {
      OutputFiles::release_signals();
      return kExitOk;
    }
    r = std::move(outcome.result);
  } else {
    r = batch::run_batch(**runner, o, nullptr);
  }
  if (tty) std::cerr << "\n";
  if (!r) {
    OutputFiles::release_signals();
    return fail(r.error(), false);
  }
  if (a.format == "json") {
    auto j = r->summary.to_json();
    j["files"] = r->summary.files;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << r->summary.to_text();
  }
  std::cout << std::flush;
  OutputFiles::release_signals();  // stopped by a signal: now end by it (130 for SIGINT)
  return exit_status(r->summary.limited() > 0 ? Outcome::kPartial : Outcome::kDone);
}

CommandRegistration reg(40, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<BatchArgs>();
  const std::string mpi_note =
      batch::mpi_built()
          ? "Across machines: mpirun -n K heliodrone batch STUDY ... (rank 0 hands out the cases and writes the\n"
            "output, ranks 1..K-1 solve; as root add --allow-run-as-root, and --oversubscribe for more ranks than\n"
            "cores)."
          : "MPI: this heliodrone was built without MPI (libopenmpi-dev was not found), so it cannot run under\n"
            "mpirun; use --jobs N here, or --shard I/N on each machine and `batch merge`.";
  auto* sub = app.add_subcommand(
      "batch",
      "Run a batch study: one base formulation solved for many cases (parameters by formulation key path;\n"
      "full factorial, Latin hypercube or a case list; docs/reference.md, \"Batch study reference\").\n"
      "Writes DIR/cases.jsonl (one record per case: case, inputs, status, objective, design, performance,\n"
      "constraints, seconds, provenance), DIR/cases.csv (the same, flat) and DIR/batch.json, and prints a\n"
      "summary. cases.jsonl is an append-only ledger while the batch runs (every finished case is on disk at\n"
      "once): a batch killed at any point continues with --resume; Ctrl-C stops after the running cases.\n"
      "A case that fails or is infeasible is recorded with its status and message and the batch goes on.\n" +
          mpi_note +
          "\nExit status: 0 the batch ran (whatever its cases' outcomes), 2 bad study or option (nothing run),\n"
          "1 I/O failure, 130 stopped by Ctrl-C (resumable).");
  sub->add_option("STUDY", a->study, "batch study TOML file (formulations/studies/)");
  add_registered(sub, "batch.jobs", a->jobs);
  sub->add_option("--out", a->out, "output folder (default: batch-<study name> in the current folder)");
  sub->add_flag("--resume", a->resume, "continue the batch in --out: run only the cases its ledger does not hold");
  sub->add_option("--shard", a->shard,
                  "I/N: run only the cases with id % N == I (0 <= I < N), e.g. --shard $SLURM_ARRAY_TASK_ID/8 in a\n"
                  "Slurm array job with --array=0-7; join the shards' folders with `batch merge`");
  add_registered(sub, "batch.time_limit_per_case_s", a->time_limit, ", replacing the study's");
  sub->add_option("--format", a->format, "summary as text or json")->check(CLI::IsMember({"text", "json"}));
  auto* merge = sub->add_subcommand("merge",
                                    "Join the output folders of the shards of one study (each complete; together\n"
                                    "every case exactly once) into one output folder.");
  merge->add_option("DIR", a->merge_dirs, "the shards' output folders")->required();
  merge->add_option("--out", a->merge_out, "output folder of the merged batch")->required();
  merge->add_option("--format", a->format, "summary as text or json")->check(CLI::IsMember({"text", "json"}));
  return [a, merge]() { return merge->parsed() ? run_merge(*a) : run_batch_command(*a); };
});

}  // namespace
}  // namespace heliodrone::cli
