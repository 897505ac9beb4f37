#pragma once
// Heliostat fields: plain data (positions, mirror areas, pods, rows) and the generators that
// build them. Importers of real layouts are in field_io.hpp. Coordinates are metres, x East,
// y North, z up; the tower base is `tower` (the origin for generated fields).

#include <cstddef>
#include <string>
#include <vector>

namespace heliodrone {

// Physically meaningful ranges of a field's numbers, checked where fields enter (layout files,
// generators, the simulation). +-10 000 km holds any projected coordinates (UTM eastings and
// northings included); elevations within +-10 km; the largest heliostats built are under
// 200 m^2. Within them every distance, time and grid key the models compute stays finite and
// far from any integer limit.
inline constexpr double kMaxCoordinateM = 1e7;
inline constexpr double kMaxElevationM = 1e4;
inline constexpr double kMaxMirrorAreaM2 = 1000;
inline constexpr int kMaxHeliostats = 10000000;

struct Point2 {
  double x_m = 0;
  double y_m = 0;
};

double distance_m(const Point2& a, const Point2& b);

// One heliostat: one mirror a cleaning device works on.
struct Heliostat {
  std::string id;
  double x_m = 0;
  double y_m = 0;
  double z_m = 0;
  double area_m2 = 2.23;
  int pod = -1;      // index of its Heliopod, -1 when the field has no pods
  int row = -1;      // row index for row-by-row / zig-zag orders, -1 when unknown
  double along = 0;  // position along its row (sort key for row orders)
  std::string type;  // heliostat model from the layout's type column ("" when none)
  Point2 pos() const { return {x_m, y_m}; }
};

struct Field {
  std::string name;
  Point2 tower;  // tower base
  std::vector<Heliostat> heliostats;
  int pods = 0;  // number of distinct pods (0: no pods); pod ids are labels
  double total_area_m2() const;
};

// Throws HeliodroneError (kInvalidInput, naming the heliostat) when the field has more than
// kMaxHeliostats heliostats, or a coordinate, elevation or mirror area that is not finite or out of
// the ranges above.
void check_field_ranges(const Field& field);

// A field of Heliopods: triangular pods of up to 6 heliostats (three vertices and three edge
// midpoints, so neighbours on a pod are side/2 apart), laid in straight rows facing the tower.
// Alternate pods in a row point towards and away from the tower, so the triangles interleave.
struct HeliopodParams {
  int heliostats = 540;        // total; the last pod may hold fewer
  int heliostats_per_pod = 6;  // 1..6
  int pods_per_row = 10;
  double mirror_area_m2 = 2.23;
  double near_pod_side_m = 4.6;  // pods closer to the tower than far_from_m
  double far_pod_side_m = 6.0;   // pods at far_from_m or beyond (less blocking)
  double far_from_m = 1e9;       // distance from the tower where far pods start
  // Gap between neighbouring pods, measured between their edges. Half the pod side gives the
  // same mirror-to-mirror spacing across pods as inside one.
  double pod_gap_m = 2.3;
  double first_row_distance_m = 50;  // tower to the centroid line of the first row (+y side)
  double row_offset_x_m = 0;         // lateral shift of the whole field from the tower axis
};

// Throws HeliodroneError (kInvalidInput) naming the parameter when a value is out of range.
void validate(const HeliopodParams& p);
Field generate_heliopod_field(const HeliopodParams& p);

// A radially staggered surround (or sector) field in the manner of SolarPILOT: rows on
// circles around the tower, alternate rows shifted by half the azimuthal pitch; the azimuthal
// pitch grows with radius until it exceeds reset_limit times its zone's first pitch, where a
// slip plane starts a new zone with a denser row.
struct RadialStaggerParams {
  int heliostats = 1000;
  double heliostat_width_m = 1.83;
  double heliostat_height_m = 1.22;
  double mirror_area_m2 = 2.23;
  double min_radius_m = 20;
  double azimuthal_spacing_factor = 2.0;  // azimuthal pitch at a zone's first row, in widths
  double radial_spacing_factor = 1.5;     // radial row spacing, in heliostat heights (constant)
  double reset_limit = 1.33;              // slip plane when pitch / zone's first pitch exceeds it
  double azimuth_min_deg = -180;          // azimuth range, 0 = North, +90 = East
  double azimuth_max_deg = 180;
};

void validate(const RadialStaggerParams& p);
Field generate_radial_stagger_field(const RadialStaggerParams& p);

// Fills `row` and `along` for fields that do not carry rows (imported layouts): rows are bands
// of y as wide as the median nearest-neighbour spacing, numbered 0, 1, ... over the bands that
// hold heliostats (so the count never exceeds the heliostats'); `along` is x.
void assign_rows_by_bands(Field& field);

// Median distance from a heliostat to its nearest neighbour (k-d tree, O(n log n) whatever the
// field's shape; 1 m for fewer than two heliostats).
double median_nearest_spacing_m(const Field& field);

}  // namespace heliodrone
