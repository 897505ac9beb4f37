// Where the stations go: the central one, then the candidate sites that most shorten the
// water-weighted distance from each heliostat to its nearest station (a p-median, solved greedily
// and improved by one pass of interchanges; deterministic).
#include <algorithm>
#include <cmath>
#include <map>

#include "field/station_sites.hpp"
#include "fieldsim/path_model.hpp"

namespace heliodrone {
namespace {

struct Demand {
  Point2 pos;
  double weight = 0;
};

// Heliostats summed into cells (weight = water need), so the search costs the same on 10^5
// heliostats as on 10^3.
std::vector<Demand> demand_of(const Field& field, double water_l_per_m2) {
  double minx = 1e300, maxx = -1e300, miny = 1e300, maxy = -1e300;
  for (const auto& h : field.heliostats) {
    minx = std::min(minx, h.x_m), maxx = std::max(maxx, h.x_m);
    miny = std::min(miny, h.y_m), maxy = std::max(maxy, h.y_m);
  }
  const double cell = std::max({maxx - minx, maxy - miny, 1e-3}) / 64;
  std::map<std::pair<long long, long long>, Demand> cells;
  for (const auto& h : field.heliostats) {
    const double w = std::max(water_l_per_m2 * h.area_m2, 1e-9);
    auto& d = cells[{static_cast<long long>(std::floor((h.x_m - minx) / cell)),
                     static_cast<long long>(std::floor((h.y_m - miny) / cell))}];
    d.pos.x_m += w * h.x_m;
    d.pos.y_m += w * h.y_m;
    d.weight += w;
  }
  std::vector<Demand> out;
  out.reserve(cells.size());
  for (auto& [key, d] : cells) {
    d.pos.x_m /= d.weight;
    d.pos.y_m /= d.weight;
    out.push_back(d);
  }
  return out;
}

double cost_of(const std::vector<Demand>& demand, const std::vector<Point2>& chosen) {
  double c = 0;
  for (const auto& d : demand) {
    double best = 1e300;
    for (const auto& s : chosen) best = std::min(best, distance_m(d.pos, s));
    c += d.weight * best;
  }
  return c;
}

}  // namespace

std::vector<Point2> choose_stations(const Field& field, const PathParams& params) {
  const Point2 central = params.station.value_or(field.tower);
  std::vector<Point2> chosen{central};
  if (params.station_count <= 1 || field.heliostats.empty()) return chosen;
  std::vector<Point2> candidates;
  if (!params.station_sites.empty()) {
    candidates = params.station_sites;
  } else {
    for (const auto& s : candidate_station_sites(field)) candidates.push_back(s.pos);
  }
  candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                  [&](const Point2& c) { return distance_m(c, central) < 1.0; }),
                   candidates.end());
  const auto demand = demand_of(field, params.water_l_per_m2);
  std::vector<double> cur(demand.size());
  for (std::size_t i = 0; i < demand.size(); ++i) cur[i] = distance_m(demand[i].pos, central);
  std::vector<char> used(candidates.size(), 0);
  std::vector<int> picks;
  for (int s = 1; s < params.station_count; ++s) {
    int best = -1;
    double best_gain = 1e-9;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      double gain = 0;
      for (std::size_t i = 0; i < demand.size(); ++i) {
        gain += demand[i].weight * std::max(0.0, cur[i] - distance_m(demand[i].pos, candidates[c]));
      }
      if (gain > best_gain) best_gain = gain, best = static_cast<int>(c);
    }
    if (best < 0) break;  // no site shortens anything
    used[best] = 1;
    picks.push_back(best);
    chosen.push_back(candidates[best]);
    for (std::size_t i = 0; i < demand.size(); ++i)
      cur[i] = std::min(cur[i], distance_m(demand[i].pos, candidates[best]));
  }
  // One pass of interchanges: swap each chosen site for the best unused one when that helps.
  double cost = cost_of(demand, chosen);
  for (std::size_t s = 1; s < chosen.size(); ++s) {
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      const Point2 keep = chosen[s];
      chosen[s] = candidates[c];
      const double trial = cost_of(demand, chosen);
      if (trial < cost - 1e-9 * std::max(1.0, cost)) {
        cost = trial;
        used[picks[s - 1]] = 0;
        used[c] = 1;
        picks[s - 1] = static_cast<int>(c);
      } else {
        chosen[s] = keep;
      }
    }
  }
  return chosen;
}

}  // namespace heliodrone
