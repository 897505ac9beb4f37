// The Python module: `import heliodrone`. Two calls over the library, returning plain Python
// values with the JSON's keys (our nlohmann JSON handed through Python's json module):
//
//   heliodrone.design(formulation_path, overrides={...}, ...) -> dict   (heliodrone design --format json)
//   heliodrone.batch(study_path, jobs=N, ...) -> list of dicts           (the records of cases.jsonl)
//
// Errors raise heliodrone.Error, whose text is "file:line:column: field: message" and whose
// attributes (code, file, line, column, field, message) carry the parts.
#include <signal.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <heliodrone/config.hpp>

#include "batch/batch.hpp"
#include "batch/provenance.hpp"
#include "core/options.hpp"
#include "formulation/formulation.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/opening.hpp"

namespace py = pybind11;
using heliodrone::Error;
using heliodrone::ErrorCode;
using json = nlohmann::ordered_json;

namespace {

PyObject* g_error = nullptr;  // heliodrone.Error (kept for the interpreter's life)

[[noreturn]] void raise(const Error& e) {
  py::object cls = py::reinterpret_borrow<py::object>(g_error);
  py::object inst = cls(e.to_string());
  inst.attr("code") = heliodrone::to_string(e.code);
  inst.attr("message") = e.message;
  inst.attr("file") = e.where.file;
  inst.attr("line") = e.where.line;
  inst.attr("column") = e.where.column;
  inst.attr("field") = e.where.field;
  PyErr_SetObject(g_error, inst.ptr());
  throw py::error_already_set();
}

// The batch's messages name the command line's options; in Python they are keyword arguments.
Error pythonic(Error e) {
  static const std::pair<const char*, const char*> kWords[] = {
      {"--resume", "resume=True"}, {"another --out", "another out="}, {"--out", "out="}};
  for (const auto& [cli, py] : kWords) {
    for (std::size_t at = e.message.find(cli); at != std::string::npos;
         at = e.message.find(cli, at + std::strlen(py))) {
      e.message.replace(at, std::strlen(cli), py);
    }
  }
  return e;
}

[[noreturn]] void raise_input(const std::string& message) {
  raise(Error{ErrorCode::kInvalidInput, message, heliodrone::SourcePos{"(arguments)", 0, 0, ""}});
}

py::object from_json(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A Python value as a TOML value (the override's text); JSON's spelling of these is TOML's.
std::string toml_text(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (!std::isfinite(d)) raise_input(key + ": a value must be finite");
    return json(d).dump();
  }
  if (py::isinstance<py::str>(v)) return json(v.cast<std::string>()).dump();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string out = "[";
    bool first = true;
    for (const auto& item : v) {
      out += (first ? "" : ", ") + toml_text(key, item);
      first = false;
    }
    return out + "]";
  }
  raise_input(key + ": an override is a number, boolean, string or list, not " +
              py::str(py::type::of(v).attr("__name__")).cast<std::string>());
}

std::vector<heliodrone::Override> overrides_of(const py::dict& d) {
  std::vector<heliodrone::Override> out;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k)) raise_input("override keys are formulation key paths (strings)");
    const std::string key = k.cast<std::string>();
    out.push_back({key, toml_text(key, v)});
  }
  return out;
}

// The library installs its SIGINT/SIGTERM handlers when it writes files (core/output_files);
// Python keeps its own (KeyboardInterrupt) around each call.
class KeepPythonSignals {
 public:
  KeepPythonSignals() {
    sigaction(SIGINT, nullptr, &int_);
    sigaction(SIGTERM, nullptr, &term_);
  }
  ~KeepPythonSignals() {
    sigaction(SIGINT, &int_, nullptr);
    sigaction(SIGTERM, &term_, nullptr);
  }

 private:
  struct sigaction int_ {
  }, term_{};
};

py::object design(const std::string& path, const py::dict& overrides, const std::string& solver,
                  const std::optional<std::string>& nlp, int top, const std::optional<std::string>& catalog,
                  bool explain) {
  KeepPythonSignals keep;
  namespace jobs = heliodrone::jobs;
  // [design], unless [field]/[path] make it the coupled job.
  auto f = jobs::open_formulation(path, overrides_of(overrides), catalog.value_or(""),
                                  jobs::Needs::Requires::kDesignOrField, "catalog argument");
  if (!f) raise(f.error());
  if (f->field) {
    jobs::CoupledJobOptions o;
    o.nlp = nlp.value_or(std::string(heliodrone::option_record("coupled.nlp").default_text));
    auto cat = jobs::open_catalog(*f, jobs::CatalogUse::kIfNeeded);
    if (!cat) raise(cat.error());
    auto r = jobs::run_coupled(*f, *cat ? &**cat : nullptr, o);
    if (!r) raise(r.error());
    return from_json(r->to_json());
  }
  heliodrone::jobs::DesignJobOptions o;
  o.solver = solver;
  o.nlp = nlp.value_or(std::string(heliodrone::option_record("design.nlp").default_text));
  o.top = top;
  o.explain = explain;
  if (auto why = o.validate(); !why.empty()) raise_input(why);
  auto c = jobs::open_catalog(*f, jobs::CatalogUse::kAlways);
  if (!c) raise(c.error());
  auto job = jobs::DesignJob::create(*f, **c);
  if (!job) raise(job.error());
  const auto r = job->run(o);
  if (!r.call) raise(r.call.error());
  return from_json(r.to_json());
}

py::object batch(const std::string& study_path, int jobs, const std::optional<std::string>& out, bool resume,
                 const std::optional<std::string>& shard, std::optional<double> time_limit_per_case) {
  KeepPythonSignals keep;
  auto study = heliodrone::batch::load_study(study_path);
  if (!study) raise(study.error());
  heliodrone::batch::BatchOptions o;
  o.jobs = jobs;
  o.out_dir = out.value_or("");
  o.resume = resume;
  o.time_limit_per_case_s = time_limit_per_case;
  if (shard) {
    int i = 0, n = 0;
    char tail = 0;
    if (std::sscanf(shard->c_str(), "%d/%d%c", &i, &n, &tail) != 2) raise_input("shard: give \"I/N\", e.g. \"0/4\"");
    o.shard_index = i;
    o.shard_count = n;
  }
  if (auto why = o.validate(); !why.empty()) raise_input(why);
  bool interrupted = false;
  // Ctrl-C: Python's handler flags it; the batch stops after the running cases, then it is raised.
  o.stop_requested = [&interrupted] {
    if (!interrupted && PyErr_CheckSignals() != 0) interrupted = true;
    return interrupted;
  };
  auto r = heliodrone::batch::run_batch(*study, o);
  if (interrupted) throw py::error_already_set();
  if (!r) raise(pythonic(r.error()));
  json records = json::array();
  for (auto& rec : r->records) records.push_back(std::move(rec));
  return from_json(records);
}

}  // namespace

PYBIND11_MODULE(heliodrone, m) {
  m.doc() =
      "heliodrone: designs multirotor drones that carry ultrasonic cleaning robots across heliostat fields.\n"
      "design(formulation_path, overrides={...}) -> dict; batch(study_path, jobs=N) -> list of dicts.";
  g_error = PyErr_NewException("heliodrone.Error", PyExc_Exception, nullptr);
  m.attr("Error") = py::handle(g_error);
  // Keyword defaults and help from the option records (core/options.hpp), as the command line's.
  const auto& rec = [](const char* id) -> const heliodrone::OptionRecord& { return heliodrone::option_record(id); };
  const std::string design_doc =
      fmt::format("\nsolver: {}; nlp: {} (default {}; {} for the coupled job); top: {}.",
                  rec("design.solver").allowed_text(), rec("design.nlp").allowed_text(), rec("design.nlp").default_text,
                  rec("coupled.nlp").default_text, rec("design.top").allowed_text());
  m.def("design", &design, py::arg("formulation_path"), py::arg("overrides") = py::dict(),
        py::arg("solver") = std::string(rec("design.solver").default_text), py::arg("nlp") = py::none(),
        py::arg("top") = 1, py::arg("catalog") = py::none(), py::arg("explain") = true,
        ("Solve one formulation (the design optimiser, or the coupled job for a formulation with [field]/[path]).\n"
         "overrides: {\"design.payload.water_g\": 800, \"design.rotors\": [4, 6]} set formulation keys before\n"
         "reading (checked like the file's). Returns the JSON of `heliodrone design --format json` as a dict.\n"
         "Raises heliodrone.Error (file:line:column) for bad input." +
         design_doc)
            .c_str());
  m.def("batch", &batch, py::arg("study_path"), py::arg("jobs") = 1, py::arg("out") = py::none(),
        py::arg("resume") = false, py::arg("shard") = py::none(), py::arg("time_limit_per_case") = py::none(),
        "Run a batch study (heliodrone batch) on `jobs` worker processes. Returns its records (one dict per case,\n"
        "sorted by case id, the keys of cases.jsonl): pandas.json_normalize(records) is the table of cases.csv.\n"
        "out: also write the output folder (ledger, cases.jsonl, cases.csv); resume continues it.\n"
        "Raises heliodrone.Error (file:line:column) for a bad study.");
  m.attr("version") = heliodrone::kVersion;
}
