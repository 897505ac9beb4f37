#include "pareto/front_math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <pagmo/utils/hypervolume.hpp>

namespace heliodrone::pareto {

bool weakly_dominates(const Vec& a, const Vec& b, const Vec& tol) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i] + tol[i]) return false;
  }
  return true;
}

bool dominates(const Vec& a, const Vec& b, const Vec& tol) {
  if (!weakly_dominates(a, b, tol)) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] < b[i] - tol[i]) return true;
  }
  return false;
}

std::vector<std::size_t> nondominated(const std::vector<Vec>& points, const Vec& tol) {
  std::vector<std::size_t> out;
  if (std::all_of(tol.begin(), tol.end(), [](double t) { return t == 0; })) {
    // Exact dominance: in lexicographic order a point can only be dominated (or duplicated) by an
    // earlier one, and dominance is transitive, so checking the kept ones is enough: O(n front).
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return points[a] < points[b]; });
    for (std::size_t i : order) {
      const bool beaten = std::any_of(out.begin(), out.end(), [&](std::size_t k) {
        return weakly_dominates(points[k], points[i], tol);  // dominates, or an earlier duplicate
      });
      if (!beaten) out.push_back(i);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  // Every way out needs a j that weakly dominates i within tol. In 2-D those j have y0 <= y0_i +
  // t0, a prefix of the order by y0: when the least y1 there (i left out) exceeds y1_i + t1,
  // i stays without the pairwise scan (the fronts call this once per switch round).
  std::vector<char> clear(points.size(), 0);
  if (points.size() > 16 && points.front().size() == 2) {
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return points[a][0] < points[b][0]; });
    // Prefix minima of y1: the least and the second least, with the least's index.
    std::vector<double> least(points.size()), second(points.size());
    std::vector<std::size_t> least_at(points.size());
    double l = std::numeric_limits<double>::infinity(), s2 = l;
    std::size_t at = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const double y = points[order[k]][1];
      if (y < l) {
        s2 = l;
        l = y;
        at = order[k];
      } else if (y < s2) {
        s2 = y;
      }
      least[k] = l;
      second[k] = s2;
      least_at[k] = at;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double reach = points[i][0] + tol[0];
      const auto end = std::upper_bound(order.begin(), order.end(), reach,
                                        [&](double v, std::size_t k) { return v < points[k][0]; });
      if (end == order.begin()) {
        clear[i] = 1;
        continue;
      }
      const auto k = static_cast<std::size_t>(end - order.begin()) - 1;
      const double best_other = least_at[k] == i ? second[k] : least[k];
      if (best_other > points[i][1] + tol[1]) clear[i] = 1;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (clear[i]) {
      out.push_back(i);
      continue;
    }
    bool keep = true;
    for (std::size_t j = 0; j < points.size() && keep; ++j) {
      if (j == i) continue;
      if (dominates(points[j], points[i], tol)) keep = false;
      // A duplicate within tol: the first one stays.
      if (j < i && weakly_dominates(points[j], points[i], tol) && weakly_dominates(points[i], points[j], tol)) {
        keep = false;
      }
    }
    if (keep) out.push_back(i);
  }
  return out;
}

namespace {

// 2-D: sort by the first objective, sweep keeping the best second so far.
double hv2(std::vector<std::pair<double, double>> pts, double r0, double r1) {
  std::sort(pts.begin(), pts.end());
  double area = 0, best1 = r1;
  for (const auto& [x, y] : pts) {
    if (!(x < r0) || !(y < best1)) continue;
    area += (r0 - x) * (best1 - y);
    best1 = y;
  }
  return area;
}

}  // namespace

double hypervolume(const std::vector<Vec>& points, const Vec& reference) {
  const std::size_t m = reference.size();
  if (m != 2 && m != 3) throw std::invalid_argument("hypervolume: 2 or 3 objectives");
  std::vector<Vec> pts;
  for (const auto& p : points) {
    if (p.size() != m) throw std::invalid_argument("hypervolume: point size differs from the reference's");
    bool inside = true;
    for (std::size_t i = 0; i < m; ++i) inside = inside && p[i] < reference[i];
    if (inside) pts.push_back(p);
  }
  if (m == 2) {
    std::vector<std::pair<double, double>> two;
    for (const auto& p : pts) two.emplace_back(p[0], p[1]);
    return hv2(std::move(two), reference[0], reference[1]);
  }
  // 3-D: between consecutive third-objective values z_k <= z < z_{k+1}, the dominated slice is
  // the 2-D hypervolume of the points with z_i <= z_k.
  std::sort(pts.begin(), pts.end(), [](const Vec& a, const Vec& b) { return a[2] < b[2]; });
  double volume = 0;
  std::vector<std::pair<double, double>> slice;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    slice.emplace_back(pts[k][0], pts[k][1]);
    const double z_next = k + 1 < pts.size() ? pts[k + 1][2] : reference[2];
    const double depth = z_next - pts[k][2];
    if (depth > 0) volume += depth * hv2(slice, reference[0], reference[1]);
  }
  return volume;
}

double pagmo_hypervolume(const std::vector<Vec>& points, const Vec& reference, std::string* by) {
  std::vector<pagmo::vector_double> pts;
  for (const auto& p : points) {
    bool inside = true;
    for (std::size_t i = 0; i < reference.size(); ++i) inside = inside && p[i] < reference[i];
    if (inside) pts.push_back(p);
  }
  if (by) *by = reference.size() == 2 ? "pagmo2 hypervolume (hv2d)" : "pagmo2 hypervolume (hv3d)";
  if (pts.empty()) return 0.0;
  pagmo::hypervolume hv(pts, true);
  return hv.compute(reference);
}

Vec default_reference(const std::vector<Vec>& points) {
  if (points.empty()) return {};
  const std::size_t m = points.front().size();
  Vec lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
  for (const auto& p : points) {
    for (std::size_t i = 0; i < m; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  Vec ref(m);
  for (std::size_t i = 0; i < m; ++i) {
    double pad = 0.1 * (hi[i] - lo[i]);
    if (!(pad > 0)) pad = std::abs(hi[i]) > 0 ? 0.01 * std::abs(hi[i]) : 1.0;
    ref[i] = hi[i] + pad;
  }
  return ref;
}

int knee_index(const std::vector<Vec>& points) {
  if (points.size() < 3) return -1;
  const std::size_t m = points.front().size();
  Vec lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
  for (const auto& p : points) {
    for (std::size_t i = 0; i < m; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  std::vector<Vec> s;
  for (const auto& p : points) {
    Vec q(m);
    for (std::size_t i = 0; i < m; ++i) q[i] = hi[i] > lo[i] ? (p[i] - lo[i]) / (hi[i] - lo[i]) : 0.0;
    s.push_back(q);
  }
  // The extremes: the best point in each objective (ties: the best sum of the others).
  std::vector<Vec> ext;
  for (std::size_t i = 0; i < m; ++i) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < s.size(); ++k) {
      const double sk = std::accumulate(s[k].begin(), s[k].end(), 0.0),
                   sb = std::accumulate(s[best].begin(), s[best].end(), 0.0);
      if (s[k][i] < s[best][i] || (s[k][i] == s[best][i] && sk < sb)) best = k;
    }
    ext.push_back(s[best]);
  }
  // The hyperplane through the extremes whose normal is nearest the ideal's direction (1, ..., 1):
  // the ones vector less its projection on the extremes' differences (Gram-Schmidt). With m
  // distinct extremes that is the plane through them; when extremes coincide (two objectives
  // optimal at one design) it is the plane through the distinct ones that faces the ideal most.
  std::vector<Vec> basis;
  auto remove_projections = [&](Vec& v) {  // onto the orthonormal basis so far
    for (const auto& b : basis) {
      double dot = 0;
      for (std::size_t k = 0; k < m; ++k) dot += v[k] * b[k];
      for (std::size_t k = 0; k < m; ++k) v[k] -= dot * b[k];
    }
  };
  for (std::size_t i = 1; i < m; ++i) {
    Vec d(m);
    for (std::size_t k = 0; k < m; ++k) d[k] = ext[i][k] - ext[0][k];
    remove_projections(d);
    double len = 0;
    for (double x : d) len += x * x;
    len = std::sqrt(len);
    if (len < 1e-9) continue;  // a repeated extreme
    for (double& x : d) x /= len;
    basis.push_back(d);
  }
  Vec n(m, 1.0);
  remove_projections(n);
  double norm = 0;
  for (double x : n) norm += x * x;
  norm = std::sqrt(norm);
  int best = -1;
  if (norm > 1e-9) {
    // n . ones = |n|^2 > 0, so the ideal (origin) side is n . x < c.
    double c = 0;
    for (std::size_t i = 0; i < m; ++i) c += n[i] * ext[0][i];
    double best_d = 1e-9;
    for (std::size_t k = 0; k < s.size(); ++k) {
      double d = c;
      for (std::size_t i = 0; i < m; ++i) d -= n[i] * s[k][i];
      d /= norm;  // > 0: on the ideal's side
      if (d > best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
  }
  if (best >= 0) return best;
  // No point beyond the plane (a concave front) or no plane: the point nearest the normalised ideal.
  double best_r = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.size(); ++k) {
    double r = 0;
    for (double x : s[k]) r += x * x;
    if (r < best_r) {
      best_r = r;
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace heliodrone::pareto
