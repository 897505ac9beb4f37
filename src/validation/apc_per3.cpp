#include "validation/apc_per3.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "core/units.hpp"

namespace heliodrone {

Expected<std::vector<PropellerSample>> read_apc_per3_static(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::kIo, fmt::format("cannot read {}", path), {path, 0, 0, ""}};
  std::string line;
  int line_no = 0;
  auto bad = [&](const std::string& why) { return Error{ErrorCode::kInvalidInput, why, {path, line_no, 0, ""}}; };
  if (!std::getline(in, line)) return bad("empty file");
  ++line_no;
  static const std::regex size_re(R"(^\s*(\d+(?:\.\d+)?)x(\d+(?:\.\d+)?)([A-Za-z-]*))");
  std::smatch m;
  if (!std::regex_search(line, m, size_re)) return bad("first line has no propeller size DxP");
  const double diameter_in = std::stod(m[1]);
  const double pitch_in = std::stod(m[2]);
  const std::string id = fmt::format("apc-{}x{}{}", m[1].str(), m[2].str(), m[3].str());
  std::vector<PropellerSample> out;
  double rpm = 0;
  bool want_static = false;
  static const std::regex rpm_re(R"(PROP RPM\s*=\s*(\d+))");
  while (std::getline(in, line)) {
    ++line_no;
    if (std::regex_search(line, m, rpm_re)) {
      rpm = std::stod(m[1]);
      want_static = true;
      continue;
    }
    if (!want_static) continue;
    std::istringstream ss(line);
    double v = 0, j = 0, pe = 0, ct = 0, cp = 0;
    if (!(ss >> v)) continue;  // header lines of the block
    if (!(ss >> j >> pe >> ct >> cp)) return bad("static row must have V, J, Pe, Ct, Cp");
    want_static = false;
    if (v != 0.0) return bad(fmt::format("first row of the {} rpm block is not static (V = {})", rpm, v));
    if (!(ct > 0) || !(cp > 0)) continue;  // a stalled or empty static point carries no hover information
    PropellerSample s;
    s.propeller_id = id;
    s.propeller_class = "APC 2-blade";
    s.blades = 2;
    s.diameter_m = units::inch_to_m(diameter_in);
    s.pitch_m = units::inch_to_m(pitch_in);
    s.rpm = rpm;
    s.ct = ct;
    s.cp = cp;
    out.push_back(s);
  }
  if (out.empty()) return bad("no static row found");
  return out;
}

Expected<std::vector<PropellerSample>> read_apc_per3_folder(const std::string& directory) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(directory, ec)) {
    const auto name = e.path().filename().string();
    if (name.rfind("PER3_", 0) == 0 && e.path().extension() == ".dat") files.push_back(e.path().string());
  }
  if (ec)
    return Error{ErrorCode::kIo, fmt::format("cannot list {}: {}", directory, ec.message()), {directory, 0, 0, ""}};
  std::sort(files.begin(), files.end());
  std::vector<PropellerSample> all;
  for (const auto& f : files) {
    auto s = read_apc_per3_static(f);
    if (!s) return s.error();
    all.insert(all.end(), s->begin(), s->end());
  }
  if (all.empty()) {
    return Error{ErrorCode::kInvalidInput, fmt::format("no PER3_*.dat file in {}", directory), {directory, 0, 0, ""}};
  }
  return all;
}

}  // namespace heliodrone
