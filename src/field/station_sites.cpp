#include "field/station_sites.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace heliodrone {
namespace {

long long cell_key(long long cx, long long cy) { return cx * 1000003LL + cy; }

}  // namespace

const char* to_string(SiteKind k) {
  switch (k) {
    case SiteKind::kTower:
      return "tower";
    case SiteKind::kGap:
      return "gap";
    case SiteKind::kEdge:
      return "edge";
    case SiteKind::kGiven:
      return "given";
  }
  return "?";
}

std::vector<StationSite> candidate_station_sites(const Field& field, const StationSiteOptions& options) {
  std::vector<StationSite> out{{field.tower, SiteKind::kTower}};
  const auto& hs = field.heliostats;
  if (hs.size() < 2) return out;
  double minx = 1e300, maxx = -1e300, miny = 1e300, maxy = -1e300, area = 0;
  for (const auto& h : hs) {
    minx = std::min(minx, h.x_m), maxx = std::max(maxx, h.x_m);
    miny = std::min(miny, h.y_m), maxy = std::max(maxy, h.y_m);
    area = std::max(area, h.area_m2);
  }
  const double spacing = median_nearest_spacing_m(field);
  const double extent = std::max(maxx - minx, maxy - miny);
  const double pitch = options.pitch_m > 0 ? options.pitch_m : std::max(extent / 24, 2 * spacing);
  const double clearance =
      options.clearance_m > 0 ? options.clearance_m : std::max(0.4 * spacing, std::sqrt(area) / 2 + 1);
  // Heliostats binned on a grid of `pitch` for the neighbourhood queries.
  std::unordered_map<long long, std::vector<int>> grid;
  auto cx = [&](double x) { return static_cast<long long>(std::floor((x - minx) / pitch)); };
  auto cy = [&](double y) { return static_cast<long long>(std::floor((y - miny) / pitch)); };
  for (int i = 0; i < static_cast<int>(hs.size()); ++i) grid[cell_key(cx(hs[i].x_m), cy(hs[i].y_m))].push_back(i);
  const double reach = 2 * pitch;  // a gap has heliostats within this on every side
  for (double y = miny - pitch / 2; y <= maxy + pitch / 2 + 1e-9; y += pitch) {
    for (double x = minx - pitch / 2; x <= maxx + pitch / 2 + 1e-9; x += pitch) {
      const Point2 q{x, y};
      double nearest = 1e300;
      bool quadrant[4] = {false, false, false, false};
      const long long gx = cx(x), gy = cy(y);
      for (long long a = gx - 2; a <= gx + 2; ++a) {
        for (long long b = gy - 2; b <= gy + 2; ++b) {
          auto it = grid.find(cell_key(a, b));
          if (it == grid.end()) continue;
          for (int j : it->second) {
            const double d = distance_m(q, hs[j].pos());
            nearest = std::min(nearest, d);
            if (d <= reach) quadrant[(hs[j].x_m >= x ? 1 : 0) + (hs[j].y_m >= y ? 2 : 0)] = true;
          }
        }
      }
      if (nearest < clearance || nearest > reach) continue;  // on a heliostat, or off the field
      if (distance_m(q, field.tower) < clearance) continue;  // the tower is already a site
      const bool inside = quadrant[0] && quadrant[1] && quadrant[2] && quadrant[3];
      out.push_back({q, inside ? SiteKind::kGap : SiteKind::kEdge});
    }
  }
  return out;
}

}  // namespace heliodrone
