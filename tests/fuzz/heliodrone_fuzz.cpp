// heliodrone_fuzz: a mutation fuzzer over the inputs a user gives heliodrone. It mutates the
// shipped formulations (formulations/*.toml), catalogue files (catalog/*.csv) and the layout
// seeds of tests/fuzz/corpus/, runs the program on each mutant as a user would (a subprocess,
// so a crash is seen as one), and fails a case when the program
//   - ends by a signal (a crash, an abort, a sanitizer report with halt_on_error),
//   - exits with a status outside 0-3 (the README's table; sanitizers are told to exit 86/87),
//   - prints a sanitizer report or "internal error" on stderr,
//   - prints NaN or infinity on stdout or in an SVG it wrote,
//   - runs over the time limit, or over the memory limit (4 GB of address space; not under
//     AddressSanitizer, which reserves more).
// Each failing case is saved under --out (the mutated input, the command, stdout, stderr and the
// reason) and is reproduced by `heliodrone_fuzz --case N` with the same --seed. Exit status 0
// when no case failed, 1 otherwise, 2 for bad options. No Python, no network: C++ and POSIX only.
//
// Usage (see tests/fuzz/README.md):
//   heliodrone_fuzz --program build/heliodrone --source . [--cases 500] [--seed 1] [--jobs 2]
//                   [--timeout-s 30] [--out fuzz-failures] [--case N] [--keep]
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif

enum class Kind { kFormulation, kCatalogFile, kLayout };

struct Seed {
  Kind kind;
  std::string name;  // file name
  std::string text;
};

struct Options {
  fs::path program;
  fs::path source;
  fs::path corpus;  // default: source/tests/fuzz/corpus
  fs::path out = "fuzz-failures";
  int cases = 500;
  unsigned long long seed = 1;
  int jobs = 2;
  double timeout_s = 30;
  long long only_case = -1;
  bool keep = false;  // keep every case's folder, not only failing ones
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// --- mutations --------------------------------------------------------------------------------

// Values that probe ranges, integer limits and float-to-int conversions. Counts that are valid
// but huge (10^7 heliostats) are left out: a legitimately long run is not a finding.
const char* const kInteresting[] = {
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "0.5",
    "-0.5",
    "64",
    "65",
    "1000",
    "1e-300",
    "1e-8",
    "4.9e-324",
    "1e300",
    "-1e300",
    "1.7976931348623157e308",
    "1e15",
    "-1e15",
    "9e9",
    "1e10",
    "2147483647",
    "2147483648",
    "-2147483649",
    "4294967296",
    "9223372036854775807",
    "9223372036854775808",
    "99999999",
    "100000000",
    "100000001",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "1e",
    "0x10",
    "1_000",
    "\"\"",
    "true",
    "[]",
    "{}",
    "NULL",
    "",
    "00",
    "1.5e-7",
    "36000",
    "366",
    "367",
    "10001",
};

struct Span {
  std::size_t begin, end;
};

bool is_word(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; }

// Numbers in the text: digits with an optional sign, fraction and exponent, not inside a word.
std::vector<Span> numbers(const std::string& s) {
  std::vector<Span> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const bool start =
        std::isdigit(static_cast<unsigned char>(s[i])) ||
        ((s[i] == '-' || s[i] == '+') && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])));
    if (!start || (i > 0 && is_word(s[i - 1]))) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == 'e' ||
                            s[j] == 'E' || ((s[j] == '-' || s[j] == '+') && (s[j - 1] == 'e' || s[j - 1] == 'E')))) {
      ++j;
    }
    if (j >= s.size() || !std::isalpha(static_cast<unsigned char>(s[j])) || s[j] == 'e') out.push_back({i, j});
    i = j;
  }
  return out;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : s) {
    cur += c;
    if (c == '\n') {
      lines.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l;
  return s;
}

class Mutator {
 public:
  Mutator(std::mt19937_64& rng, const std::vector<Seed>& seeds) : rng_(rng), seeds_(seeds) {}

  std::string mutate(const Seed& seed, std::vector<std::string>& log) {
    std::string s = seed.text;
    const int rounds =
        1 + static_cast<int>(pick(4) == 0) + static_cast<int>(pick(8) == 0) + static_cast<int>(pick(16) == 0);
    for (int r = 0; r < rounds; ++r) s = once(s, seed, log);
    return s;
  }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

  std::string once(std::string s, const Seed& seed, std::vector<std::string>& log) {
    const std::size_t what = pick(100);
    auto nums = numbers(s);
    if (what < 45 && !nums.empty()) {
      const Span sp = nums[pick(nums.size())];
      const std::string value = kInteresting[pick(std::size(kInteresting))];
      log.push_back("number '" + s.substr(sp.begin, sp.end - sp.begin) + "' at " + std::to_string(sp.begin) + " -> '" +
                    value + "'");
      return s.substr(0, sp.begin) + value + s.substr(sp.end);
    }
    if (what < 55 && !nums.empty()) {
      const Span sp = nums[pick(nums.size())];
      const int exp = static_cast<int>(pick(25)) - 12;
      const std::string value =
          s.substr(sp.begin, sp.end - sp.begin) +
          (s.substr(sp.begin, sp.end - sp.begin).find_first_of("eE") == std::string::npos ? "e" + std::to_string(exp)
                                                                                          : "");
      log.push_back("number at " + std::to_string(sp.begin) + " scaled -> '" + value + "'");
      return s.substr(0, sp.begin) + value + s.substr(sp.end);
    }
    if (what < 68 && !s.empty()) {
      const std::size_t at = pick(s.size());
      const std::size_t op = pick(3);
      static const char kBytes[] = {'\0', '\r', '\n', ',',  '"', '\'', '#', '=', '[',    ']',    '{',
                                    '}',  '\\', ' ',  '\t', '-', '.',  'e', 'x', '\x7f', '\xff', '\xc3'};
      const char b = pick(2) ? kBytes[pick(sizeof kBytes)] : static_cast<char>(pick(256));
      if (op == 0) {
        log.push_back("byte at " + std::to_string(at) + " replaced");
        s[at] = b;
      } else if (op == 1) {
        log.push_back("byte inserted at " + std::to_string(at));
        s.insert(s.begin() + static_cast<long>(at), b);
      } else {
        const std::size_t n = 1 + pick(8);
        log.push_back(std::to_string(n) + " bytes deleted at " + std::to_string(at));
        s.erase(at, n);
      }
      return s;
    }
    auto lines = lines_of(s);
    if (what < 80 && lines.size() > 1) {
      const std::size_t a = pick(lines.size()), b = pick(lines.size());
      const std::size_t op = pick(3);
      if (op == 0) {
        log.push_back("line " + std::to_string(a + 1) + " deleted");
        lines.erase(lines.begin() + static_cast<long>(a));
      } else if (op == 1) {
        log.push_back("line " + std::to_string(a + 1) + " duplicated");
        lines.insert(lines.begin() + static_cast<long>(a), lines[a]);
      } else {
        log.push_back("lines " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " swapped");
        std::swap(lines[a], lines[b]);
      }
      return join(lines);
    }
    if (what < 86) {
      const std::size_t op = pick(4);
      std::string t;
      if (op == 0) {
        log.push_back("line ends -> lone CR");
        for (char c : s) t += c == '\n' ? '\r' : c;
      } else if (op == 1) {
        log.push_back("line ends -> CRLF");
        for (char c : s) t += c == '\n' ? std::string("\r\n") : std::string(1, c);
      } else if (op == 2) {
        log.push_back("UTF-8 BOM added");
        t = "\xEF\xBB\xBF" + s;
      } else {
        log.push_back("last line end removed");
        t = s;
        while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
      }
      return t;
    }
    if (what < 91 && !s.empty()) {
      const std::size_t at = pick(s.size());
      log.push_back("truncated at " + std::to_string(at));
      return s.substr(0, at);
    }
    // Splice: a line of another seed of the same kind at a random place.
    std::vector<const Seed*> same;
    for (const auto& o : seeds_) {
      if (o.kind == seed.kind) same.push_back(&o);
    }
    const Seed& donor = *same[pick(same.size())];
    auto donor_lines = lines_of(donor.text);
    if (donor_lines.empty()) return s;
    const std::size_t from = pick(donor_lines.size()), at = pick(lines.size() + 1);
    log.push_back("line " + std::to_string(from + 1) + " of " + donor.name + " inserted at line " +
                  std::to_string(at + 1));
    lines.insert(lines.begin() + static_cast<long>(at), donor_lines[from]);
    return join(lines);
  }

  std::mt19937_64& rng_;
  const std::vector<Seed>& seeds_;
};

// --- cases ------------------------------------------------------------------------------------

struct Case {
  long long index = 0;
  const Seed* seed = nullptr;
  fs::path dir;
  fs::path input;                 // the mutated file
  std::vector<std::string> args;  // argv[1..]
  std::vector<fs::path> outputs;  // files the program may write, scanned for NaN and infinity
  std::vector<std::string> log;   // the mutations
  pid_t pid = 0;
  std::chrono::steady_clock::time_point started;
};

// The command a seed is run with, from what the seed is (not the mutant).
std::vector<std::string> formulation_command(const Seed& seed, const fs::path& file) {
  const std::string& t = seed.text;
  if (t.find("[coupled]") != std::string::npos || t.find("[design]") != std::string::npos) {
    return {"design", file.string(), "--nlp", "none"};
  }
  if (t.find("[sweep]") != std::string::npos) return {"sweep", file.string()};
  return {"path", file.string()};
}

Case make_case(const Options& o, const std::vector<Seed>& seeds, long long index) {
  Case c;
  c.index = index;
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + static_cast<unsigned long long>(index));
  c.seed = &seeds[std::uniform_int_distribution<std::size_t>(0, seeds.size() - 1)(rng)];
  Mutator m(rng, seeds);
  const std::string text = m.mutate(*c.seed, c.log);
  c.dir = o.out / "work" / ("case-" + std::to_string(index));
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
  switch (c.seed->kind) {
    case Kind::kFormulation: {
      // As shipped: formulations/ beside catalog/, which the formulation finds by default.
      c.input = c.dir / "formulations" / c.seed->name;
      spit(c.input, text);
      fs::create_directory_symlink(fs::absolute(o.source / "catalog"), c.dir / "catalog");
      c.args = formulation_command(*c.seed, c.input);
      break;
    }
    case Kind::kCatalogFile: {
      const fs::path cat = c.dir / "catalog";
      fs::create_directories(cat);
      for (const auto& e : fs::directory_iterator(o.source / "catalog")) {
        if (e.path().extension() == ".csv" && e.path().filename() != c.seed->name) {
          fs::create_symlink(fs::absolute(e.path()), cat / e.path().filename());
        }
      }
      c.input = cat / c.seed->name;
      spit(c.input, text);
      c.args = {"catalog", "check", cat.string()};
      break;
    }
    case Kind::kLayout: {
      c.input = c.dir / c.seed->name;
      spit(c.input, text);
      const fs::path svg = c.dir / "out" / "path.svg";
      c.outputs.push_back(svg);
      c.args = {"path",       (o.source / "formulations" / "thesis-field.toml").string(),
                "--field",    c.input.string(),
                "--svg",      svg.string(),
                "--timeline", (c.dir / "out" / "timeline.csv").string()};
      break;
    }
  }
  return c;
}

void start(const Options& o, Case& c) {
  std::fflush(nullptr);
  c.started = std::chrono::steady_clock::now();
  c.pid = fork();
  if (c.pid < 0) {
    std::perror("fork");
    std::exit(2);
  }
  if (c.pid == 0) {
    setpgid(0, 0);  // its own group, so a time-out kills gnuplot and any other child too
    const int out = open((c.dir / "stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open((c.dir / "stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = open("/dev/null", O_RDONLY);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    if (!kAsan) {
      rlimit lim{4LL << 30, 4LL << 30};
      setrlimit(RLIMIT_AS, &lim);
    }
    // Sanitizer reports must not hide among the statuses 0-3.
    std::string asan = "exitcode=86:abort_on_error=0:detect_leaks=1";
    std::string ubsan = "halt_on_error=1:exitcode=87:print_stacktrace=1";
    if (const char* a = std::getenv("ASAN_OPTIONS")) asan = std::string(a) + ":" + asan;
    if (const char* u = std::getenv("UBSAN_OPTIONS")) ubsan = std::string(u) + ":" + ubsan;
    setenv("ASAN_OPTIONS", asan.c_str(), 1);
    setenv("UBSAN_OPTIONS", ubsan.c_str(), 1);
    std::vector<std::string> argv_s{o.program.string()};
    argv_s.insert(argv_s.end(), c.args.begin(), c.args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
}

bool has_non_finite(const std::string& text) {
  // "nan", "inf", "infinity" as words, any case (fmt and iostreams print them so); not part of
  // "infeasible" or "info".
  for (std::size_t i = 0; i < text.size(); ++i) {
    auto word_at = [&](const char* w) {
      const std::size_t n = std::strlen(w);
      if (i + n > text.size()) return false;
      for (std::size_t k = 0; k < n; ++k) {
        if (std::tolower(static_cast<unsigned char>(text[i + k])) != w[k]) return false;
      }
      const bool before = i == 0 || !std::isalpha(static_cast<unsigned char>(text[i - 1]));
      const bool after = i + n == text.size() || !std::isalpha(static_cast<unsigned char>(text[i + n]));
      return before && after;
    };
    if (word_at("nan") || word_at("inf") || word_at("infinity")) return true;
  }
  return false;
}

// "" when the case passed, else why it failed.
std::string judge(const Case& c, int status, bool timed_out, double seconds, double timeout_s) {
  const std::string out = slurp(c.dir / "stdout"), err = slurp(c.dir / "stderr");
  if (timed_out) return "time-out: still running after " + std::to_string(timeout_s) + " s";
  if (WIFSIGNALED(status))
    return "ended by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  const int code = WEXITSTATUS(status);
  if (code == 127) return "could not run the program";
  if (code == 86 || code == 87) return "sanitizer report (exit " + std::to_string(code) + ")";
  if (code > 4) return "exit status " + std::to_string(code) + ", outside 0-4";
  for (const char* marker : {"runtime error:", "AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer"}) {
    if (err.find(marker) != std::string::npos) return std::string("sanitizer report on stderr: ") + marker;
  }
  if (err.find("internal error") != std::string::npos) return "internal error on stderr";
  if (has_non_finite(out)) return "NaN or infinity on stdout";
  for (const auto& f : c.outputs) {
    if (fs::exists(f) && has_non_finite(slurp(f))) return "NaN or infinity in " + f.filename().string();
  }
  (void)seconds;
  return "";
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

void save_failure(const Options& o, const Case& c, const std::string& why) {
  const fs::path dir = o.out / ("case-" + std::to_string(c.index));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(c.input, dir / c.input.filename(), fs::copy_options::overwrite_existing);
  std::string cmd = quoted(o.program.string());
  for (const auto& a : c.args) cmd.append(" ").append(quoted(a));
  std::ostringstream reason;
  reason << why << "\nseed file: " << c.seed->name << "\nmutations:\n";
  for (const auto& l : c.log) reason << "  " << l << "\n";
  reason << "command:\n  " << cmd << "\nreproduce:\n  heliodrone_fuzz --program " << quoted(o.program.string())
         << " --source " << quoted(o.source.string()) << " --seed " << o.seed << " --case " << c.index << "\n";
  spit(dir / "reason.txt", reason.str());
  fs::copy_file(c.dir / "stdout", dir / "stdout", fs::copy_options::overwrite_existing);
  fs::copy_file(c.dir / "stderr", dir / "stderr", fs::copy_options::overwrite_existing);
}

std::vector<Seed> load_seeds(const Options& o) {
  std::vector<Seed> seeds;
  auto add_all = [&](const fs::path& dir, const std::string& ext, Kind kind) {
    if (!fs::is_directory(dir)) return;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ext) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());  // the same order on every machine: cases reproduce
    for (const auto& p : files) seeds.push_back({kind, p.filename().string(), slurp(p)});
  };
  add_all(o.source / "formulations", ".toml", Kind::kFormulation);
  add_all(o.source / "catalog", ".csv", Kind::kCatalogFile);
  add_all(o.corpus, ".csv", Kind::kLayout);
  add_all(o.corpus, ".txt", Kind::kLayout);
  return seeds;
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "heliodrone_fuzz: " << why
            << "\nusage: heliodrone_fuzz --program PATH --source DIR [--corpus DIR] [--cases N] [--seed S] [--jobs J]\n"
               "                       [--timeout-s T] [--out DIR] [--case N] [--keep]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--program")
        o.program = value();
      else if (a == "--source")
        o.source = value();
      else if (a == "--corpus")
        o.corpus = value();
      else if (a == "--out")
        o.out = value();
      else if (a == "--cases")
        o.cases = std::stoi(value());
      else if (a == "--seed")
        o.seed = std::stoull(value());
      else if (a == "--jobs")
        o.jobs = std::stoi(value());
      else if (a == "--timeout-s")
        o.timeout_s = std::stod(value());
      else if (a == "--case")
        o.only_case = std::stoll(value());
      else if (a == "--keep")
        o.keep = true;
      else
        usage("unknown option " + a);
    } catch (const std::exception&) {
      usage("bad value for " + a);
    }
  }
  if (o.program.empty() || o.source.empty()) usage("--program and --source are required");
  if (o.corpus.empty()) o.corpus = o.source / "tests" / "fuzz" / "corpus";
  if (o.cases < 0 || o.jobs < 1 || !(o.timeout_s > 0)) usage("--cases >= 0, --jobs >= 1, --timeout-s > 0");
  o.program = fs::absolute(o.program);
  o.source = fs::absolute(o.source);
  o.out = fs::absolute(o.out);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (!fs::exists(o.program)) usage("no program at " + o.program.string());
  const auto seeds = load_seeds(o);
  if (seeds.empty()) usage("no seeds under " + o.source.string() + " and " + o.corpus.string());
  std::map<Kind, int> per_kind;
  for (const auto& s : seeds) per_kind[s.kind] += 1;
  std::cerr << "heliodrone_fuzz: " << seeds.size() << " seeds (" << per_kind[Kind::kFormulation] << " formulations, "
            << per_kind[Kind::kCatalogFile] << " catalogue files, " << per_kind[Kind::kLayout] << " layouts), seed "
            << o.seed << ", " << (o.only_case >= 0 ? 1 : o.cases) << " case(s), " << o.jobs << " job(s), time limit "
            << o.timeout_s << " s" << (kAsan ? " (AddressSanitizer build)" : "") << "\n";

  std::vector<long long> todo;
  if (o.only_case >= 0) {
    todo.push_back(o.only_case);
  } else {
    for (long long i = 0; i < o.cases; ++i) todo.push_back(i);
  }
  std::vector<Case> running;
  std::size_t next = 0;
  int failures = 0, done = 0;
  std::map<std::string, int> statuses;
  const auto t0 = std::chrono::steady_clock::now();
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < o.jobs) {
      Case c = make_case(o, seeds, todo[next++]);
      start(o, c);
      running.push_back(std::move(c));
    }
    bool reaped = false;
    for (std::size_t i = 0; i < running.size(); ++i) {
      Case& c = running[i];
      int status = 0;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.started).count();
      const pid_t r = waitpid(c.pid, &status, WNOHANG);
      const bool timed_out = r == 0 && seconds > o.timeout_s;
      if (r == 0 && !timed_out) continue;
      if (timed_out) {
        kill(-c.pid, SIGKILL);
        kill(c.pid, SIGKILL);
        waitpid(c.pid, &status, 0);
      }
      const std::string why = judge(c, status, timed_out, seconds, o.timeout_s);
      ++done;
      statuses[WIFEXITED(status) && !timed_out ? "exit " + std::to_string(WEXITSTATUS(status)) : "failed"] += 1;
      if (!why.empty()) {
        ++failures;
        save_failure(o, c, why);
        std::cerr << "FAIL case " << c.index << " (" << c.seed->name << "): " << why << "; saved in "
                  << (o.out / ("case-" + std::to_string(c.index))).string() << "\n";
      }
      if (!o.keep) fs::remove_all(c.dir);
      running.erase(running.begin() + static_cast<long>(i));
      reaped = true;
      break;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!o.keep) fs::remove_all(o.out / "work");
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "heliodrone_fuzz: " << done << " case(s) in " << total << " s:";
  for (const auto& [k, n] : statuses) std::cerr << " " << k << " x" << n;
  std::cerr << "; " << failures << " failure(s)" << (failures ? " saved in " + o.out.string() : std::string()) << "\n";
  return failures ? 1 : 0;
}
