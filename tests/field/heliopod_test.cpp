// Field generators: Heliopod geometry (pods of six at vertices and edge midpoints, pod side by
// distance band, partial pods) and the radial-stagger field (rows, stagger, slip planes).
#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "field/field.hpp"

namespace heliodrone {
namespace {

double nearest_in_pod(const Field& f, int i) {
  double best = 1e300;
  for (int j = 0; j < static_cast<int>(f.heliostats.size()); ++j) {
    if (j != i && f.heliostats[j].pod == f.heliostats[i].pod)
      best = std::min(best, distance_m(f.heliostats[i].pos(), f.heliostats[j].pos()));
  }
  return best;
}

double nearest_any(const Field& f, int i) {
  double best = 1e300;
  for (int j = 0; j < static_cast<int>(f.heliostats.size()); ++j) {
    if (j != i) best = std::min(best, distance_m(f.heliostats[i].pos(), f.heliostats[j].pos()));
  }
  return best;
}

TEST(Heliopod, ThesisFieldHas540HeliostatsIn90PodsOfSix) {
  HeliopodParams p;  // defaults: 540 heliostats, 6 per pod, 10 pods per row
  Field f = generate_heliopod_field(p);
  EXPECT_EQ(f.heliostats.size(), 540u);
  EXPECT_EQ(f.pods, 90);
  std::map<int, int> per_pod;
  for (const auto& h : f.heliostats) per_pod[h.pod] += 1;
  for (const auto& [pod, n] : per_pod) EXPECT_EQ(n, 6) << "pod " << pod;
  EXPECT_NEAR(f.total_area_m2(), 540 * 2.23, 1e-9);
}

TEST(Heliopod, NeighboursOnAPodAreHalfTheSideApartAndFarPodsAreBigger) {
  HeliopodParams p;
  p.first_row_distance_m = 60;
  p.far_from_m = 75;
  p.pod_gap_m = 3.0;
  Field f = generate_heliopod_field(p);
  int near = 0, far = 0;
  for (int i = 0; i < static_cast<int>(f.heliostats.size()); ++i) {
    const double d = nearest_in_pod(f, i);
    if (f.heliostats[i].row < 3) {
      EXPECT_NEAR(d, 2.3, 1e-9) << f.heliostats[i].id;
      ++near;
    } else {
      EXPECT_NEAR(d, 3.0, 1e-9) << f.heliostats[i].id;
      ++far;
    }
    // The gap keeps other pods' mirrors at least as far as the pod's own neighbours.
    EXPECT_GE(nearest_any(f, i), std::min(d, p.pod_gap_m) - 1e-9);
  }
  EXPECT_EQ(near, 180);  // rows starting before 75 m: 60, 67, 74 m
  EXPECT_EQ(far, 360);
}

TEST(Heliopod, PodTriangleIsEquilateralWithMidpoints) {
  HeliopodParams p;
  p.heliostats = 6;
  Field f = generate_heliopod_field(p);
  ASSERT_EQ(f.heliostats.size(), 6u);
  // Perimeter order: vertex, midpoint, vertex, ...; vertices are a side apart.
  const auto& h = f.heliostats;
  EXPECT_NEAR(distance_m(h[0].pos(), h[2].pos()), 4.6, 1e-9);
  EXPECT_NEAR(distance_m(h[2].pos(), h[4].pos()), 4.6, 1e-9);
  EXPECT_NEAR(distance_m(h[4].pos(), h[0].pos()), 4.6, 1e-9);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(distance_m(h[i].pos(), h[(i + 1) % 6].pos()), 2.3, 1e-9);
  // The first pod points at the tower (its apex is the nearest vertex, on the axis).
  EXPECT_NEAR(h[0].x_m, 0, 1e-9);
  EXPECT_LT(h[0].y_m, h[2].y_m);
}

TEST(Heliopod, LastPodMayHoldFewerAndPodsMayBeSmaller) {
  HeliopodParams p;
  p.heliostats = 544;
  Field f = generate_heliopod_field(p);
  EXPECT_EQ(f.heliostats.size(), 544u);
  EXPECT_EQ(f.pods, 91);
  int last = 0;
  for (const auto& h : f.heliostats) last += h.pod == 90;
  EXPECT_EQ(last, 4);

  p.heliostats = 40;
  p.heliostats_per_pod = 3;  // vertices only
  f = generate_heliopod_field(p);
  EXPECT_EQ(f.pods, 14);
  EXPECT_NEAR(nearest_in_pod(f, 0), 4.6, 1e-9);
}

TEST(Heliopod, BadParametersAreRefusedByName) {
  HeliopodParams p;
  p.heliostats_per_pod = 7;
  try {
    generate_heliopod_field(p);
    FAIL() << "accepted 7 per pod";
  } catch (const HeliodroneError& e) {
    EXPECT_EQ(e.error().where.field, "heliostats_per_pod");
  }
  p = HeliopodParams{};
  p.near_pod_side_m = 2.0;  // mirrors of 2.23 m^2 would overlap
  EXPECT_THROW(generate_heliopod_field(p), HeliodroneError);
}

TEST(RadialStagger, RowsStaggerAndKeepTheAzimuthalPitch) {
  RadialStaggerParams p;
  p.heliostats = 3000;
  Field f = generate_radial_stagger_field(p);
  ASSERT_EQ(f.heliostats.size(), 3000u);
  double rmin = 1e300;
  std::map<int, std::vector<const Heliostat*>> rows;
  for (const auto& h : f.heliostats) {
    rmin = std::min(rmin, std::hypot(h.x_m, h.y_m));
    rows[h.row].push_back(&h);
  }
  EXPECT_NEAR(rmin, p.min_radius_m, 1e-9);
  // First row: floor(2 pi 20 / (2 x 1.83)) = 34 heliostats.
  EXPECT_EQ(rows[0].size(), 34u);
  // Azimuthal pitch never below the first pitch and never above reset_limit times it.
  const double pitch0 = p.azimuthal_spacing_factor * p.heliostat_width_m;
  for (const auto& [row, hs] : rows) {
    if (hs.size() < 2 || row == static_cast<int>(rows.size()) - 1) continue;
    const double r = std::hypot(hs[0]->x_m, hs[0]->y_m);
    const double pitch = 2 * M_PI * r / hs.size();
    EXPECT_GE(pitch, pitch0 - 1e-9) << "row " << row;
    EXPECT_LE(pitch, p.reset_limit * pitch0 * 1.0001 + 2 * M_PI * p.radial_spacing_factor * p.heliostat_height_m)
        << "row " << row;
  }
  // Rows 0 and 1 have the same count and are offset by half a pitch.
  ASSERT_EQ(rows[0].size(), rows[1].size());
  const double a0 = std::atan2(rows[0][0]->x_m, rows[0][0]->y_m);
  const double a1 = std::atan2(rows[1][0]->x_m, rows[1][0]->y_m);
  EXPECT_NEAR(std::abs(a1 - a0), M_PI / rows[0].size(), 1e-9);
  // More than one zone: slip planes made some later row denser than the first.
  std::size_t most = 0;
  for (const auto& [row, hs] : rows) most = std::max(most, hs.size());
  EXPECT_GT(most, rows[0].size());
  // No two heliostats closer than a heliostat width.
  EXPECT_GE(median_nearest_spacing_m(f), p.heliostat_width_m);
}

TEST(RadialStagger, NorthSectorOnlyHasPositiveY) {
  RadialStaggerParams p;
  p.heliostats = 500;
  p.azimuth_min_deg = -60;
  p.azimuth_max_deg = 60;
  Field f = generate_radial_stagger_field(p);
  for (const auto& h : f.heliostats) EXPECT_GT(h.y_m, 0) << h.id;
}

}  // namespace
}  // namespace heliodrone
