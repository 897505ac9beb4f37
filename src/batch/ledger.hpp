#pragma once
// A batch's output folder. While the batch runs, DIR/cases.jsonl is an append-only ledger: one
// record (one JSON object) per line, in the order the cases finished, each written by one
// write() as it arrives, so a batch killed at any moment (SIGKILL) leaves every finished case
// on disk; the file is also synced to the disk at most once a second (fdatasync costs ~7 ms
// here, more than a case), so a power loss loses at most the last second of cases. A resumed
// batch reads the ledger back (a torn last line is cut off, an unreadable line dropped) and
// runs only the cases missing. When every case of the batch is in, the ledger is replaced by
// the same records sorted by case id, with cases.csv (flat, one row per case) and batch.json
// (what ran, complete), all three renamed into place together (core/output_files.hpp).
//
// DIR/batch.json is written first (study, provenance, shard, number of cases) so that a resume
// or a merge can refuse a ledger from other inputs. An flock on the ledger keeps a second batch
// from writing into the same folder at once.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../core/expected.hpp"

namespace heliodrone::batch {

// What a batch folder is for: checked on resume and merge.
struct Manifest {
  std::string study;                  // name
  nlohmann::ordered_json provenance;  // the records' provenance
  std::size_t cases = 0;              // in the whole study
  int shard_index = 0, shard_count = 1;
  std::size_t shard_cases = 0;  // the cases of this shard
  bool complete = false;
  nlohmann::ordered_json summary;  // when complete

  nlohmann::ordered_json to_json() const;
  static Expected<Manifest> from_json(const nlohmann::ordered_json& j, const std::string& file);
};

Expected<Manifest> read_manifest(const std::string& dir);

class Ledger {
 public:
  // Opens DIR/cases.jsonl (creating DIR), locked. With `resume`, reads what is there and checks
  // DIR/batch.json against `manifest` (same study, inputs, shard: else kInvalidInput); without,
  // refuses a folder that already holds a batch. Writes DIR/batch.json.
  static Expected<Ledger> open(const std::string& dir, const Manifest& manifest, bool resume);
  Ledger(Ledger&&) noexcept;
  Ledger& operator=(Ledger&&) = delete;
  ~Ledger();

  // Records read back by a resume, by case id (the text as it was written).
  const std::map<std::size_t, std::string>& previous() const { return previous_; }
  std::size_t dropped_lines() const { return dropped_; }
  // Appends one record (one line); kIo when the write fails.
  Status append(const std::string& record_text);
  // Every record (previous and appended) sorted by case id as cases.jsonl, cases.csv and the
  // completed batch.json, renamed into place together; closes the ledger.
  Status finish(const std::vector<std::string>& sorted_records, const nlohmann::ordered_json& summary);
  const std::string& dir() const { return dir_; }

 private:
  Ledger() = default;
  std::string dir_;
  int fd_ = -1;
  Manifest manifest_;
  std::map<std::size_t, std::string> previous_;
  std::size_t dropped_ = 0;
  double last_sync_ = 0;
};

// The flat table of records: one row per record, one column per leaf (dotted path; arrays as
// JSON text), columns grouped in record order (case, inputs, status, ..., provenance).
std::string records_csv(const std::vector<nlohmann::ordered_json>& records);

// Writes `sorted_records` (texts) as DIR/cases.jsonl, cases.csv and `manifest` as batch.json,
// whole or absent (used by Ledger::finish and by merge).
Status write_outputs(const std::string& dir, const std::vector<std::string>& sorted_records, const Manifest& manifest);

}  // namespace heliodrone::batch
