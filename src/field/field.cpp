#include "field/field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "core/error.hpp"
#include "field/point_index.hpp"

namespace heliodrone {
namespace {

void require(bool ok, const char* field, const std::string& message) {
  if (!ok) throw_input_error(SourcePos{"", 0, 0, field}, message);
}

// Lengths of a generated field's parts (pod sides, gaps, heliostat sizes, offsets) in metres.
constexpr double kMaxPartM = 1000;
constexpr double kMaxDistanceM = 1e6;

bool within(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
bool positive_upto(double v, double hi) { return std::isfinite(v) && v > 0 && v <= hi; }

}  // namespace

// Plain sqrt, not hypot (a fifth of a plant's simulation time): coordinates are within
// kMaxCoordinateM, so the squares cannot overflow.
double distance_m(const Point2& a, const Point2& b) {
  const double dx = a.x_m - b.x_m, dy = a.y_m - b.y_m;
  return std::sqrt(dx * dx + dy * dy);
}

double Field::total_area_m2() const {
  double sum = 0;
  for (const auto& h : heliostats) sum += h.area_m2;
  return sum;
}

void validate(const HeliopodParams& p) {
  require(p.heliostats >= 1 && p.heliostats <= kMaxHeliostats, "heliostats",
          fmt::format("{} must be in [1, {}]", p.heliostats, kMaxHeliostats));
  require(p.heliostats_per_pod >= 1 && p.heliostats_per_pod <= 6, "heliostats_per_pod",
          fmt::format("{} must be in [1, 6]", p.heliostats_per_pod));
  require(p.pods_per_row >= 1 && p.pods_per_row <= kMaxHeliostats, "pods_per_row",
          fmt::format("{} must be in [1, {}]", p.pods_per_row, kMaxHeliostats));
  require(positive_upto(p.mirror_area_m2, kMaxMirrorAreaM2), "mirror_area_m2",
          fmt::format("{} must be in (0, {:g}]", p.mirror_area_m2, kMaxMirrorAreaM2));
  require(positive_upto(p.near_pod_side_m, kMaxPartM), "near_pod_side_m",
          fmt::format("must be in (0, {:g}]", kMaxPartM));
  require(positive_upto(p.far_pod_side_m, kMaxPartM), "far_pod_side_m", fmt::format("must be in (0, {:g}]", kMaxPartM));
  require(within(p.pod_gap_m, 0, kMaxPartM), "pod_gap_m", fmt::format("must be in [0, {:g}]", kMaxPartM));
  require(positive_upto(p.first_row_distance_m, kMaxDistanceM), "first_row_distance_m",
          fmt::format("must be in (0, {:g}]", kMaxDistanceM));
  require(std::isfinite(p.far_from_m) && p.far_from_m >= 0, "far_from_m", "must be a finite distance >= 0");
  require(within(p.row_offset_x_m, -kMaxDistanceM, kMaxDistanceM), "row_offset_x_m",
          fmt::format("must be in [-{:g}, {:g}]", kMaxDistanceM, kMaxDistanceM));
  // A mirror is about sqrt(area) across; pods narrower than two mirrors would overlap them.
  double min_side = 2.0 * std::sqrt(p.mirror_area_m2) * 0.9;
  require(std::min(p.near_pod_side_m, p.far_pod_side_m) >= min_side, "near_pod_side_m",
          fmt::format("pod side must be at least {:.2f} m for {} m^2 mirrors", min_side, p.mirror_area_m2));
}

Field generate_heliopod_field(const HeliopodParams& p) {
  validate(p);
  Field field;
  field.name = "heliopod";
  const int pods = (p.heliostats + p.heliostats_per_pod - 1) / p.heliostats_per_pod;
  const int rows = (pods + p.pods_per_row - 1) / p.pods_per_row;
  const double s3 = std::sqrt(3.0);
  // Vertex-first choice for partial pods keeps the triangle's footprint; the perimeter order
  // (v0, m01, v1, m12, v2, m20) is used by the visiting orders.
  static const int kFillOrder[6] = {0, 2, 4, 1, 3, 5};
  int left = p.heliostats;
  int pod = 0;
  double row_y = p.first_row_distance_m;  // centre line of the current row
  double prev_half_height = 0;
  for (int r = 0; r < rows && left > 0; ++r) {
    // The pod size is chosen from where the row starts (its near edge).
    double side = p.near_pod_side_m;
    if (r > 0) {
      double edge = row_y + prev_half_height + p.pod_gap_m;
      side = edge >= p.far_from_m ? p.far_pod_side_m : p.near_pod_side_m;
      row_y = edge + side * s3 / 4;
    } else if (row_y >= p.far_from_m) {
      side = p.far_pod_side_m;
    }
    const double height = side * s3 / 2;
    prev_half_height = height / 2;
    const double pitch_x = side / 2 + p.pod_gap_m * 2 / s3;
    const int in_row = std::min(p.pods_per_row, pods - pod);
    const double x0 = p.row_offset_x_m - pitch_x * (in_row - 1) / 2;
    for (int c = 0; c < in_row && left > 0; ++c, ++pod) {
      const double cx = x0 + c * pitch_x;
      // Pods alternate apex towards the tower (-y) and away, so neighbours interleave in a
      // strip of one triangle height about the row's centre line.
      const bool apex_down = (c % 2) == 0;
      const double sgn = apex_down ? -1.0 : 1.0;
      Point2 v[3] = {{cx, row_y + sgn * height / 2},
                     {cx + side / 2, row_y - sgn * height / 2},
                     {cx - side / 2, row_y - sgn * height / 2}};
      Point2 sites[6] = {v[0], {(v[0].x_m + v[1].x_m) / 2, (v[0].y_m + v[1].y_m) / 2},
                         v[1], {(v[1].x_m + v[2].x_m) / 2, (v[1].y_m + v[2].y_m) / 2},
                         v[2], {(v[2].x_m + v[0].x_m) / 2, (v[2].y_m + v[0].y_m) / 2}};
      const int n = std::min(p.heliostats_per_pod, left);
      bool chosen[6] = {false, false, false, false, false, false};
      for (int i = 0; i < n; ++i) chosen[kFillOrder[i]] = true;
      for (int i = 0; i < 6; ++i) {
        if (!chosen[i]) continue;
        Heliostat h;
        h.id = fmt::format("P{}-{}", pod + 1, i + 1);
        h.x_m = sites[i].x_m;
        h.y_m = sites[i].y_m;
        h.area_m2 = p.mirror_area_m2;
        h.pod = pod;
        h.row = r;
        h.along = cx;
        field.heliostats.push_back(h);
      }
      left -= n;
    }
  }
  field.pods = pod;
  check_field_ranges(field);
  return field;
}

void validate(const RadialStaggerParams& p) {
  require(p.heliostats >= 1 && p.heliostats <= kMaxHeliostats, "heliostats",
          fmt::format("{} must be in [1, {}]", p.heliostats, kMaxHeliostats));
  // Below a centimetre a heliostat is a mirror tile, not a heliostat; above 100 m none was built.
  require(within(p.heliostat_width_m, 0.01, 100), "heliostat_width_m", "must be in [0.01, 100]");
  require(within(p.heliostat_height_m, 0.01, 100), "heliostat_height_m", "must be in [0.01, 100]");
  require(positive_upto(p.mirror_area_m2, kMaxMirrorAreaM2), "mirror_area_m2",
          fmt::format("{} must be in (0, {:g}]", p.mirror_area_m2, kMaxMirrorAreaM2));
  require(positive_upto(p.min_radius_m, kMaxDistanceM), "min_radius_m",
          fmt::format("must be in (0, {:g}]", kMaxDistanceM));
  require(within(p.azimuthal_spacing_factor, 1, 100), "azimuthal_spacing_factor",
          "must be in [1, 100] (below 1 heliostats would touch)");
  require(within(p.radial_spacing_factor, 1, 100), "radial_spacing_factor", "must be in [1, 100]");
  require(std::isfinite(p.reset_limit) && p.reset_limit > 1 && p.reset_limit <= 100, "reset_limit",
          "must be in (1, 100]");
  require(std::isfinite(p.azimuth_min_deg) && std::isfinite(p.azimuth_max_deg), "azimuth_max_deg",
          "azimuths must be finite");
  require(p.azimuth_max_deg > p.azimuth_min_deg && p.azimuth_max_deg - p.azimuth_min_deg <= 360, "azimuth_max_deg",
          "azimuth range must be non-empty and at most 360 degrees");
}

Field generate_radial_stagger_field(const RadialStaggerParams& p) {
  validate(p);
  Field field;
  field.name = "radial-stagger";
  const double pi = std::numbers::pi;
  const double span = (p.azimuth_max_deg - p.azimuth_min_deg) * pi / 180;
  const bool full = span >= 2 * pi - 1e-9;
  const double pitch0 = p.azimuthal_spacing_factor * p.heliostat_width_m;
  const double dr = p.radial_spacing_factor * p.heliostat_height_m;
  double r = p.min_radius_m;
  // Heliostats a row of radius r holds, converted with a bound (a huge radius over a narrow pitch
  // is past int; no row ever needs 2^30).
  auto row_slots = [&](double radius) {
    return static_cast<int>(std::clamp(std::floor(span * radius / pitch0), 1.0, 1073741824.0));
  };
  int per_row = row_slots(r);
  double zone_pitch = span * r / per_row;
  int row = 0;
  int left = p.heliostats;
  while (left > 0) {
    double pitch = span * r / per_row;
    if (pitch > p.reset_limit * zone_pitch) {
      // Slip plane: a new zone, denser again.
      per_row = row_slots(r);
      pitch = span * r / per_row;
      zone_pitch = pitch;
    }
    const double step = span / per_row;
    const double shift = (row % 2) ? 0.5 : 0.0;  // stagger
    const int n = std::min(per_row, left);
    for (int i = 0; i < n; ++i) {
      double az = p.azimuth_min_deg * pi / 180 + (i + (full ? shift : 0.5 * (1 + shift) - 0.25)) * step;
      Heliostat h;
      h.id = fmt::format("R{}-{}", row + 1, i + 1);
      h.x_m = r * std::sin(az);
      h.y_m = r * std::cos(az);
      h.area_m2 = p.mirror_area_m2;
      h.row = row;
      h.along = az;
      field.heliostats.push_back(h);
    }
    left -= n;
    ++row;
    r += dr;
  }
  check_field_ranges(field);
  return field;
}

double median_nearest_spacing_m(const Field& field) {
  const auto& hs = field.heliostats;
  if (hs.size() < 2) return 1.0;
  std::vector<Point2> pts;
  pts.reserve(hs.size());
  for (const auto& h : hs) pts.push_back(h.pos());
  const PointIndex index(pts);
  std::vector<double> nearest;
  nearest.reserve(hs.size());
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    for (int j : index.k_nearest(i, 1)) nearest.push_back(distance_m(pts[i], pts[j]));
  }
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

void assign_rows_by_bands(Field& field) {
  if (field.heliostats.empty()) return;
  const double band = std::max(median_nearest_spacing_m(field), 1e-3);
  double miny = field.heliostats.front().y_m;
  for (const auto& h : field.heliostats) miny = std::min(miny, h.y_m);
  // Band numbers stay doubles (a 20 000 km spread over 1 mm bands is 2e10 of them, past int) and
  // are then ranked, which keeps the order and numbers rows by the heliostats.
  std::vector<double> bands;
  bands.reserve(field.heliostats.size());
  for (const auto& h : field.heliostats) bands.push_back(std::floor((h.y_m - miny) / band + 0.5));
  std::vector<double> distinct = bands;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (std::size_t i = 0; i < field.heliostats.size(); ++i) {
    auto& h = field.heliostats[i];
    h.row = static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), bands[i]) - distinct.begin());
    h.along = h.x_m;
  }
}

void check_field_ranges(const Field& field) {
  require(field.heliostats.size() <= static_cast<std::size_t>(kMaxHeliostats), "heliostats",
          fmt::format("{} heliostats is more than {}", field.heliostats.size(), kMaxHeliostats));
  auto coordinate = [](double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinateM; };
  require(coordinate(field.tower.x_m) && coordinate(field.tower.y_m), "tower",
          fmt::format("({}, {}) is out of range [-{:g}, {:g}] m", field.tower.x_m, field.tower.y_m, kMaxCoordinateM,
                      kMaxCoordinateM));
  for (const auto& h : field.heliostats) {
    if (!coordinate(h.x_m) || !coordinate(h.y_m)) {
      throw_input_error(SourcePos{"", 0, 0, "x"},
                        fmt::format("heliostat '{}' at ({}, {}) is out of range [-{:g}, {:g}] m", h.id, h.x_m, h.y_m,
                                    kMaxCoordinateM, kMaxCoordinateM));
    }
    if (!(std::isfinite(h.z_m) && std::abs(h.z_m) <= kMaxElevationM)) {
      throw_input_error(SourcePos{"", 0, 0, "z"}, fmt::format("heliostat '{}': z = {} is out of range [-{:g}, {:g}] m",
                                                              h.id, h.z_m, kMaxElevationM, kMaxElevationM));
    }
    if (!(h.area_m2 > 0 && h.area_m2 <= kMaxMirrorAreaM2)) {
      throw_input_error(SourcePos{"", 0, 0, "area_m2"}, fmt::format("heliostat '{}': {} m^2 is out of range (0, {:g}]",
                                                                    h.id, h.area_m2, kMaxMirrorAreaM2));
    }
  }
}

}  // namespace heliodrone
