#pragma once
// The flight-path model (docs/model.md section 2) on a formulation's field as a library call, with the
// command line's overrides as options. The result writes itself as JSON and as a table; the
// drawing (path.svg) and the event timeline come from report/svg_path.hpp.

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include <heliodrone/export.hpp>

#include "../field/field.hpp"
#include "../field/field_io.hpp"
#include "../fieldsim/path_model.hpp"
#include "../formulation/formulation.hpp"

#include "../core/expected.hpp"

namespace heliodrone::jobs {

struct HELIODRONE_EXPORT PathJobOptions {
  std::optional<int> devices;  // replaces [path] devices (1..64)
  std::optional<Scenario> scenario;
  std::optional<double> water_l;  // replaces [path] water_per_device_l (> 0)
  bool charging = false;
  std::optional<int> drones;  // 1..1000
  std::optional<VisitOrder> order;
  std::string field_file;  // a layout file in place of the formulation's field
  LayoutFormat field_format = LayoutFormat::kAuto;
  std::optional<double> mirror_area_m2;              // for the layout file's rows without an area (> 0, finite)
  std::optional<std::pair<int, int>> sweep_devices;  // FROM..TO: device counts against idle per set
  bool record_timeline = false;                      // for the drawing and the timeline file
};

struct HELIODRONE_EXPORT PathJobResult {
  std::string name;
  std::shared_ptr<const Field> field;
  PathParams params;
  std::optional<PathResult> run;     // without sweep_devices
  std::optional<DeviceSweep> sweep;  // with sweep_devices

  nlohmann::ordered_json to_json() const;
  std::string to_table() const;
};

// Bad input (no field, an option out of range) is an Error (kInvalidInput) naming the option; an
// infeasible path (a mirror needing more water than a device holds) kInfeasible; never throws.
HELIODRONE_EXPORT Expected<PathJobResult> run_path_job(const Formulation& formulation, const PathJobOptions& options);

}  // namespace heliodrone::jobs
