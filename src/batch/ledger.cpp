#include "batch/ledger.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/output_files.hpp"

namespace heliodrone::batch {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr const char* kLedger = "cases.jsonl";
constexpr const char* kCsv = "cases.csv";
constexpr const char* kManifest = "batch.json";

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

Error io(const std::string& where, const std::string& message) {
  return Error{ErrorCode::kIo, message, SourcePos{where, 0, 0, ""}};
}
Error bad(const std::string& where, int line, const std::string& message) {
  return Error{ErrorCode::kInvalidInput, message, SourcePos{where, line, 0, ""}};
}

// Record groups in the order the CSV's columns follow.
int group_rank(const std::string& top) {
  static const char* order[] = {"case",        "inputs",      "status",
                                "message",     "objective",   "design",
                                "performance", "constraints", "infeasible_constraints",
                                "notes",       "loop",        "joint",
                                "seconds"};
  for (int i = 0; i < static_cast<int>(std::size(order)); ++i) {
    if (top == order[i]) return i;
  }
  return top == "provenance" ? 1000 : 500;
}

void flatten(const json& v, const std::string& path, int depth, std::vector<std::pair<std::string, const json*>>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), depth + 1, out);
    return;
  }
  if (v.is_null() && depth <= 1) return;  // a whole group absent (no design): no column of its own
  out.emplace_back(path, &v);
}

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos && (s.empty() || (s.front() != ' ' && s.back() != ' '))) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

json Manifest::to_json() const {
  json j;
  j["study"] = study;
  j["cases"] = cases;
  j["shard"] = {{"index", shard_index}, {"count", shard_count}, {"cases", shard_cases}};
  j["complete"] = complete;
  j["provenance"] = provenance;
  if (complete) j["summary"] = summary;
  return j;
}

Expected<Manifest> Manifest::from_json(const json& j, const std::string& file) {
  try {
    Manifest m;
    m.study = j.at("study").get<std::string>();
    m.cases = j.at("cases").get<std::size_t>();
    m.shard_index = j.at("shard").at("index").get<int>();
    m.shard_count = j.at("shard").at("count").get<int>();
    m.shard_cases = j.at("shard").at("cases").get<std::size_t>();
    m.complete = j.at("complete").get<bool>();
    m.provenance = j.at("provenance");
    if (j.contains("summary")) m.summary = j.at("summary");
    return m;
  } catch (const json::exception& e) {
    return bad(file, 0, fmt::format("not a batch manifest: {}", e.what()));
  }
}

Expected<Manifest> read_manifest(const std::string& dir) {
  const std::string file = (fs::path(dir) / kManifest).string();
  std::ifstream in(file, std::ios::binary);
  if (!in) return io(file, "cannot read the batch manifest (is this a batch's --out folder?)");
  try {
    return Manifest::from_json(json::parse(in), file);
  } catch (const json::exception& e) {
    return bad(file, 0, fmt::format("not valid JSON: {}", e.what()));
  }
}

Ledger::Ledger(Ledger&& o) noexcept
    : dir_(std::move(o.dir_)),
      fd_(o.fd_),
      manifest_(std::move(o.manifest_)),
      previous_(std::move(o.previous_)),
      dropped_(o.dropped_),
      last_sync_(o.last_sync_) {
  o.fd_ = -1;
}

Ledger::~Ledger() {
  if (fd_ >= 0) {
    fdatasync(fd_);
    ::close(fd_);
  }
}

namespace {

// The leaves where two provenance records differ, as "study.sha256: was X, now Y" (a dotted path
// from the root; the sha256 of the study, case list, formulation or catalogue names the input).
void differences(const json& was, const json& now, const std::string& path, std::vector<std::string>& out) {
  if (was.is_object() && now.is_object()) {
    for (auto it = was.begin(); it != was.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      differences(it.value(), now.contains(it.key()) ? now[it.key()] : json(), p, out);
    }
    for (auto it = now.begin(); it != now.end(); ++it) {
      if (!was.contains(it.key()))
        differences(json(), it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
    }
    return;
  }
  if (was != now) out.push_back(fmt::format("{}: was {}, now {}", path, was.dump(), now.dump()));
}

}  // namespace

Expected<Ledger> Ledger::open(const std::string& dir, const Manifest& manifest, bool resume) {
  Ledger l;
  l.dir_ = dir;
  l.manifest_ = manifest;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return io(dir, "cannot create the output folder");
  const std::string path = (fs::path(dir) / kLedger).string();
  l.fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (l.fd_ < 0) return io(path, fmt::format("cannot open the ledger: {}", std::strerror(errno)));
  if (flock(l.fd_, LOCK_EX | LOCK_NB) != 0) {
    return io(dir, "another batch is writing into this folder (its ledger is locked)");
  }
  const bool has_manifest = fs::exists(fs::path(dir) / kManifest);
  std::ostringstream buf;
  {
    std::ifstream in(path, std::ios::binary);
    buf << in.rdbuf();
  }
  const std::string text = buf.str();
  if (!resume && (has_manifest || !text.empty())) {
    return bad(dir, 0, "the folder holds a batch already: --resume continues it, or give another --out");
  }
  if (resume && has_manifest) {
    auto old = read_manifest(dir);
    if (!old) return old.error();
    const std::string file = (fs::path(dir) / kManifest).string();
    if (old->provenance != manifest.provenance || old->cases != manifest.cases) {
      // Say which input changed, with both values (hashes for files).
      std::vector<std::string> changed;
      differences(old->provenance, manifest.provenance, "", changed);
      if (old->cases != manifest.cases) {
        changed.push_back(fmt::format("cases: was {}, now {}", old->cases, manifest.cases));
      }
      std::string what;
      for (std::size_t i = 0; i < changed.size() && i < 4; ++i) what += (i ? "; " : "") + changed[i];
      if (changed.size() > 4) what += fmt::format("; and {} more", changed.size() - 4);
      return bad(file, 0,
                 fmt::format("the batch in this folder was run from other inputs ({}): it cannot be resumed "
                             "with these; give another --out",
                             what));
    }
    if (old->shard_index != manifest.shard_index || old->shard_count != manifest.shard_count) {
      return bad(file, 0,
                 fmt::format("the batch in this folder is shard {}/{}, not {}/{}", old->shard_index, old->shard_count,
                             manifest.shard_index, manifest.shard_count));
    }
  } else if (resume && !text.empty()) {
    return bad(path, 0, "a ledger without its batch.json: not resumable (give another --out)");
  }
  // Read back: complete lines only (a kill can tear the last one); unreadable lines dropped.
  std::size_t start = 0, good_end = 0;
  std::string kept;
  bool rewrite = false;
  int line_no = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      ++l.dropped_;  // torn
      break;
    }
    ++line_no;
    const std::string line = text.substr(start, nl - start);
    start = nl + 1;
    json j;
    bool ok = false;
    try {
      j = json::parse(line);
      ok = j.is_object() && j.contains("case") && j["case"].is_number_unsigned() && j.contains("status");
    } catch (const json::exception&) {
    }
    if (!ok) {
      ++l.dropped_;
      rewrite = true;
      continue;
    }
    const auto id = j["case"].get<std::size_t>();
    if (id >= manifest.cases ||
        static_cast<int>(id % static_cast<std::size_t>(manifest.shard_count)) != manifest.shard_index) {
      return bad(path, line_no,
                 fmt::format("case {} is not a case of this batch (shard {}/{} of {} cases)", id, manifest.shard_index,
                             manifest.shard_count, manifest.cases));
    }
    if (j.value("provenance", json()) != manifest.provenance) {
      return bad(path, line_no, fmt::format("case {} was run from other inputs (its provenance differs)", id));
    }
    if (!l.previous_.emplace(id, line).second) {
      ++l.dropped_;
      rewrite = true;
      continue;
    }
    kept += line + "\n";
    good_end = start;
  }
  if (rewrite) {
    OutputFiles out;
    out.write(path, kept);
    ::close(l.fd_);
    out.commit();
    l.fd_ = ::open(path.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
    if (l.fd_ < 0 || flock(l.fd_, LOCK_EX | LOCK_NB) != 0) return io(path, "cannot reopen the repaired ledger");
  } else if (good_end < text.size()) {
    if (ftruncate(l.fd_, static_cast<off_t>(good_end)) != 0) return io(path, "cannot cut the torn last line");
  }
  Manifest m = manifest;
  m.complete = false;
  OutputFiles out;
  out.write(fs::path(dir) / kManifest, m.to_json().dump(2) + "\n");
  out.commit();
  l.last_sync_ = now_s();
  return l;
}

Status Ledger::append(const std::string& record_text) {
  const std::string line = record_text + "\n";
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return io((fs::path(dir_) / kLedger).string(),
                fmt::format("cannot append to the ledger: {}", std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (now_s() - last_sync_ >= 1.0) {
    fdatasync(fd_);
    last_sync_ = now_s();
  }
  return {};
}

std::string records_csv(const std::vector<json>& records) {
  std::vector<std::vector<std::pair<std::string, const json*>>> rows(records.size());
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> index;
  for (std::size_t r = 0; r < records.size(); ++r) {
    flatten(records[r], "", 0, rows[r]);
    for (const auto& [name, v] : rows[r]) {
      if (index.emplace(name, columns.size()).second) columns.push_back(name);
    }
  }
  std::stable_sort(columns.begin(), columns.end(), [](const std::string& a, const std::string& b) {
    return group_rank(a.substr(0, a.find('.'))) < group_rank(b.substr(0, b.find('.')));
  });
  for (std::size_t c = 0; c < columns.size(); ++c) index[columns[c]] = c;
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c) out += ',';
    out += csv_quoted(columns[c]);
  }
  out += "\n";
  for (const auto& row : rows) {
    std::vector<std::string> cells(columns.size());
    for (const auto& [name, v] : row) cells[index[name]] = csv_quoted(cell(*v));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) out += ',';
      out += cells[c];
    }
    out += "\n";
  }
  return out;
}

Status write_outputs(const std::string& dir, const std::vector<std::string>& sorted, const Manifest& manifest) {
  try {
    std::string jsonl;
    std::vector<json> parsed;
    parsed.reserve(sorted.size());
    for (const auto& s : sorted) {
      jsonl += s + "\n";
      parsed.push_back(json::parse(s));
    }
    OutputFiles out;
    out.write(fs::path(dir) / kLedger, jsonl);
    out.write(fs::path(dir) / kCsv, records_csv(parsed));
    out.write(fs::path(dir) / kManifest, manifest.to_json().dump(2) + "\n");
    out.commit();
    return {};
  } catch (const HeliodroneError& e) {
    return e.error();
  }
}

Status Ledger::finish(const std::vector<std::string>& sorted, const json& summary) {
  if (fd_ >= 0) {
    fdatasync(fd_);
    ::close(fd_);
    fd_ = -1;
  }
  Manifest m = manifest_;
  m.complete = true;
  m.summary = summary;
  return write_outputs(dir_, sorted, m);
}

}  // namespace heliodrone::batch
