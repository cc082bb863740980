#include "filmdem/pore_size.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "filmdem/error.hpp"
#include "filmdem/progress.hpp"
#include "filmdem/rng.hpp"

namespace filmdem {
namespace {

// Neighbours of one pore point, relative to it, with the two bounding planes. The primaries are
// sorted by half their surface distance from the point, lb = (|d| - r) / 2: no sphere through the
// point reaches a primary at a radius below its lb, and |c - d| - r >= 2 lb - |c| for any centre c,
// so both searches below stop early.
struct Neighbourhood {
  std::vector<double> x, y, z, r, lb, num;  // num = |d|^2 - r^2
  double z_lo = 0, z_hi = 0;                // planes, relative to the point

  void clear() {
    for (auto* v : {&x, &y, &z, &r, &lb, &num}) v->clear();
  }
  void push(double dx, double dy, double dz, double rad) {
    const double d2 = dx * dx + dy * dy + dz * dz;
    x.push_back(dx);
    y.push_back(dy);
    z.push_back(dz);
    r.push_back(rad);
    lb.push_back(0.5 * (std::sqrt(d2) - rad));
    num.push_back(d2 - rad * rad);
  }
  void sort_by_bound() {
    // Scratch kept per thread: large neighbourhoods would otherwise allocate (and page-fault)
    // seven arrays per pore point.
    thread_local std::vector<std::size_t> order;
    thread_local std::vector<double> scratch;
    order.resize(x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return lb[a] < lb[b]; });
    scratch.resize(x.size());
    for (auto* v : {&x, &y, &z, &r, &lb, &num}) {
      for (std::size_t i = 0; i < order.size(); ++i) scratch[i] = (*v)[order[i]];
      v->swap(scratch);
    }
  }
  // The primaries whose surface lies within `bound` of c0 (the planes are kept; the order too):
  // enough to get dist(c) right for |c - c0| <= m when bound >= dist(c0) + 2 m, and the anchored
  // radius right when the resulting sphere B(R u, R) has |R u - c0| <= m and R <= dist(c0) + m.
  void filter_from(const Neighbourhood& all, const Vec3& c0, double bound) {
    clear();
    z_lo = all.z_lo;
    z_hi = all.z_hi;
    const std::size_t n = all.x.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = c0.x() - all.x[i], dy = c0.y() - all.y[i], dz = c0.z() - all.z[i];
      const double lim = bound + all.r[i];
      if (dx * dx + dy * dy + dz * dz > lim * lim) continue;
      x.push_back(all.x[i]);
      y.push_back(all.y[i]);
      z.push_back(all.z[i]);
      r.push_back(all.r[i]);
      lb.push_back(all.lb[i]);
      num.push_back(all.num[i]);
    }
  }
  // Distance from c to the nearest surface (negative inside a primary).
  double dist(const Vec3& c) const {
    double d = std::min(c.z() - z_lo, z_hi - c.z());
    const double cn = c.norm();
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (2 * lb[i] - cn >= d) break;  // this and every later primary is farther
      const double dx = c.x() - x[i], dy = c.y() - y[i], dz = c.z() - z[i];
      const double q = dx * dx + dy * dy + dz * dz, lim = d + r[i];
      if (lim > 0 && q >= lim * lim) continue;
      d = std::min(d, std::sqrt(q) - r[i]);
    }
    return d;
  }
  // Steepest ascent direction of dist at c over the surfaces within eps of the nearest one: the
  // minimum-norm point of the convex hull of their outward unit normals (zero when c is a local
  // maximum to that resolution). This follows ridges where several surfaces are equidistant,
  // which fixed pattern directions miss.
  Vec3 ascent(const Vec3& c, double value, double eps) const {
    std::array<Vec3, 8> g;
    int m = 0;
    if (c.z() - z_lo <= value + eps) g[m++] = Vec3::UnitZ();
    if (z_hi - c.z() <= value + eps) g[m++] = -Vec3::UnitZ();
    const double cn = c.norm();
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n && m < 8; ++i) {
      if (2 * lb[i] - cn > value + eps) break;
      const Vec3 d(c.x() - x[i], c.y() - y[i], c.z() - z[i]);
      const double len = d.norm();
      if (len - r[i] <= value + eps && len > 0) g[m++] = d / len;
    }
    if (m == 0) return Vec3::Zero();
    auto valid = [&](const Vec3& w) {
      const double w2 = w.squaredNorm();
      for (int i = 0; i < m; ++i)
        if (g[i].dot(w) < w2 - 1e-12) return false;
      return true;
    };
    Vec3 best = Vec3::Zero();
    double best_norm = 1e300;
    auto consider = [&](const Vec3& w) {
      const double nw = w.squaredNorm();
      if (nw < best_norm && valid(w)) {
        best = w;
        best_norm = nw;
      }
    };
    for (int i = 0; i < m; ++i) consider(g[i]);
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        const Vec3 e = g[j] - g[i];
        const double e2 = e.squaredNorm();
        if (e2 <= 0) continue;
        const double t = -g[i].dot(e) / e2;
        if (t > 0 && t < 1) consider(g[i] + t * e);
      }
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j)
        for (int k = j + 1; k < m; ++k) {
          const Vec3 e1 = g[j] - g[i], e2 = g[k] - g[i];
          Eigen::Matrix2d A;
          A << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
          const Eigen::Vector2d b(-g[i].dot(e1), -g[i].dot(e2));
          if (std::fabs(A.determinant()) < 1e-14) continue;
          const Eigen::Vector2d t = A.inverse() * b;
          if (t[0] > 0 && t[1] > 0 && t[0] + t[1] < 1) consider(g[i] + t[0] * e1 + t[1] * e2);
        }
    return best_norm < 1e300 ? best : Vec3::Zero();
  }
  // Radius of the largest empty sphere through the point (the origin) with its centre along u:
  // the sphere B(R u, R) first touches primary i at R = (|d|^2 - r^2) / (2 (r + u.d)), the plane
  // z = z_lo at R = -z_lo / (1 - u_z) and the plane z = z_hi at R = z_hi / (1 + u_z).
  double anchored(const Vec3& u) const {
    double R = 1e300;
    if (u.z() < 1) R = std::min(R, -z_lo / (1 - u.z()));
    if (u.z() > -1) R = std::min(R, z_hi / (1 + u.z()));
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (lb[i] >= R) break;
      const double den = r[i] + u.x() * x[i] + u.y() * y[i] + u.z() * z[i];
      if (den <= 0 || num[i] >= 2 * R * den) continue;
      R = 0.5 * num[i] / den;
    }
    return R;
  }
};

const std::vector<Vec3>& fibonacci_directions() {
  static const std::vector<Vec3> dirs = [] {
    std::vector<Vec3> d;
    const int n = 192;
    const double golden = M_PI * (3 - std::sqrt(5.0));
    for (int k = 0; k < n; ++k) {
      const double z = 1 - (2 * k + 1.0) / n, s = std::sqrt(1 - z * z), phi = golden * k;
      d.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
    }
    return d;
  }();
  return dirs;
}

const std::array<Vec3, 14>& pattern_directions() {
  static const std::array<Vec3, 14> dirs = [] {
    std::array<Vec3, 14> d;
    int k = 0;
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2) {
        Vec3 v = Vec3::Zero();
        v[a] = s;
        d[k++] = v;
      }
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        for (int sz = -1; sz <= 1; sz += 2) d[k++] = Vec3(sx, sy, sz).normalized();
    return d;
  }();
  return dirs;
}

// A view of the full neighbourhood that evaluates on a small local list around a centre c0 and
// falls back to the full list where the local one cannot be trusted (see filter_from).
class LocalView {
 public:
  explicit LocalView(const Neighbourhood& all) : all_(all) {}
  void centre_on(const Vec3& c0, double margin) {
    c0_ = c0;
    m_ = margin;
    d0_ = all_.dist(c0);
    local_.filter_from(all_, c0, d0_ + 2 * margin);
  }
  bool covers(const Vec3& c) const { return (c - c0_).norm() <= m_; }
  bool covers_ball(const Vec3& c, double radius) const {
    return m_ > 0 && (c - c0_).norm() + radius <= m_;
  }
  double dist(const Vec3& c) const { return covers(c) ? local_.dist(c) : all_.dist(c); }
  Vec3 ascent(const Vec3& c, double value, double eps) const {
    return covers(c) && eps <= m_ ? local_.ascent(c, value, eps) : all_.ascent(c, value, eps);
  }
  double anchored(const Vec3& u) const {
    const double R = local_.anchored(u);
    if (R <= d0_ + m_ && covers(R * u)) return R;
    return all_.anchored(u);
  }

 private:
  const Neighbourhood& all_;
  Neighbourhood local_;
  Vec3 c0_ = Vec3::Zero();
  double m_ = 0, d0_ = 0;
};

// Pattern search on the unit sphere for the largest anchored radius, from u.
double refine_direction(const Neighbourhood& nb, Vec3& u, double value) {
  LocalView view(nb);
  double step = 0.12;
  double margin = -1;
  while (step > 1e-6) {
    // A step of angle `step` moves the centre R u by about R step (plus the change of R).
    if (margin < 0 || !view.covers(value * u)) {
      margin = 6 * step * value + 1e-12;
      view.centre_on(value * u, margin);
    }
    const Vec3 helper = std::fabs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 e1 = u.cross(helper).normalized(), e2 = u.cross(e1);
    double best = value;
    Vec3 best_u = u;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        if (!a && !b) continue;
        const Vec3 v = (u + step * (a * e1 + b * e2)).normalized();
        const double R = view.anchored(v);
        if (R > best) {
          best = R;
          best_u = v;
        }
      }
    if (best > value) {
      value = best;
      u = best_u;
    } else {
      step *= 0.5;
      margin = -1;
    }
  }
  return value;
}

// Ascent of the distance to the nearest surface over centres c whose sphere B(c, dist(c)) still
// contains the origin; a step that leaves that star-shaped set is pulled back radially onto its
// boundary, where the best sphere is the anchored one.
double climb(const Neighbourhood& nb, Vec3& c, double value) {
  LocalView view(nb);
  double step = 0.25 * std::max(value, 1e-10);
  const double stop = 1e-4 * std::max(value, 1e-10);
  while (step > stop) {
    // The local list must cover every candidate c + step e.
    if (!view.covers_ball(c, step)) view.centre_on(c, 4 * step);
    double best = value;
    Vec3 best_c = c;
    std::array<Vec3, 15> dirs;
    std::copy(pattern_directions().begin(), pattern_directions().end(), dirs.begin());
    const Vec3 w = view.ascent(c, value, step);
    dirs[14] = w.squaredNorm() > 1e-20 ? Vec3(w.normalized()) : Vec3(dirs[0]);
    for (const Vec3& e : dirs) {
      Vec3 t = c + step * e;
      double v = view.dist(t);
      const double tn = t.norm();
      if (tn > v) {  // outside: back onto the boundary along the same direction
        const Vec3 u = t / tn;
        v = view.anchored(u);
        t = v * u;
      }
      if (v > best) {
        best = v;
        best_c = t;
      }
    }
    if (best > value * (1 + 1e-12)) {
      value = best;
      c = best_c;
      step = std::min(2 * step, 0.25 * value);  // far from the top: take longer steps
    } else {
      step *= 0.5;
    }
  }
  return value;
}

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> g(n);
  for (int k = 0; k < n; ++k) g[k] = lo * std::pow(hi / lo, k / (n - 1.0));
  return g;
}

}  // namespace

PoreSphere largest_pore_sphere(const SphereGrid& grid, const Vec3& p) {
  thread_local Neighbourhood nb;
  thread_local std::vector<double> gx, gy, gz, gr;
  nb.z_lo = grid.z_min() - p.z();
  nb.z_hi = grid.z_max() - p.z();
  double reach = 6 * grid.max_radius();
  for (int round = 0; round < 40; ++round) {
    nb.clear();
    gx.clear();
    gy.clear();
    gz.clear();
    gr.clear();
    grid.gather(p, reach, gx, gy, gz, gr);
    for (std::size_t i = 0; i < gx.size(); ++i) nb.push(gx[i], gy[i], gz[i], gr[i]);
    nb.sort_by_bound();
    // (1) spheres through p: coarse directions, then the best three refined.
    const auto& dirs = fibonacci_directions();
    std::array<std::pair<double, int>, 3> top{};
    top.fill({-1.0, 0});
    for (int k = 0; k < static_cast<int>(dirs.size()); ++k) {
      const double R = nb.anchored(dirs[k]);
      if (R > top[2].first) {
        top[2] = {R, k};
        std::sort(top.begin(), top.end(), [](auto& a, auto& b) { return a.first > b.first; });
      }
    }
    // With too few neighbours the coarse radius overshoots; gather more before refining.
    if (2 * top[0].first > reach) {
      reach = 2.1 * top[0].first + grid.max_radius();
      continue;
    }
    // Each refined direction is climbed from: the best sphere through p need not lead to the
    // best sphere containing it.
    PoreSphere best;
    best.radius = -1;
    for (const auto& [R, k] : top) {
      Vec3 u = dirs[k];
      const double v = refine_direction(nb, u, R);
      Vec3 c = v * u;
      const double w = climb(nb, c, v);
      if (w > best.radius) best = {c, w};
    }
    // Spheres that contain p without touching it sit around local maxima of the distance to the
    // surfaces: climb from p itself and from the two best centres of a coarse lattice (spacing
    // R/2 over +-1.5 R, R the best radius so far) whose spheres contain p.
    std::array<std::pair<double, Vec3>, 3> starts;
    starts.fill({-1.0, Vec3::Zero()});
    starts[2] = {std::max(nb.dist(Vec3::Zero()), 0.0), Vec3::Zero()};
    const double h = 0.5 * best.radius;
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int e = -3; e <= 3; ++e) {
          const Vec3 c(a * h, b * h, e * h);
          const double v = nb.dist(c);
          if (c.norm() > v) continue;
          if (v > starts[0].first) {
            starts[1] = starts[0];
            starts[0] = {v, c};
          } else if (v > starts[1].first) {
            starts[1] = {v, c};
          }
        }
    for (auto& [v0, c0] : starts) {
      if (v0 < 0) continue;
      Vec3 c = c0;
      const double v = climb(nb, c, v0);
      if (v > best.radius) best = {c, v};
    }
    // Every primary that could cut a sphere of radius R containing p has its surface within 2R
    // of p; if those were all gathered the answer is final.
    if (2 * best.radius <= reach) {
      best.radius = std::min(best.radius, nb.dist(best.centre));  // exact radius at the centre
      best.centre += p;
      return best;
    }
    reach = 2.1 * best.radius + grid.max_radius();
  }
  throw DataError("pore search did not converge (unbounded pore?)");
}

double weighted_quantile(const std::vector<double>& d, int k, double d_min, double q) {
  std::vector<std::pair<double, double>> w;
  double total = 0;
  for (double x : d)
    if (x >= d_min) {
      const double wt = std::pow(x, -k);
      w.push_back({x, wt});
      total += wt;
    }
  if (w.empty()) return 0;
  std::sort(w.begin(), w.end());
  double acc = 0;
  for (const auto& [x, wt] : w) {
    acc += wt;
    if (acc >= q * total) return x;
  }
  return w.back().first;
}

std::vector<double> weighted_cdf(const std::vector<double>& d, int k, double d_min,
                                 const std::vector<double>& grid) {
  std::vector<double> sorted;
  for (double x : d)
    if (x >= d_min) sorted.push_back(x);
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> cum(sorted.size() + 1, 0.0);
  for (std::size_t i = 0; i < sorted.size(); ++i) cum[i + 1] = cum[i] + std::pow(sorted[i], -k);
  std::vector<double> out(grid.size(), 0.0);
  if (sorted.empty()) return out;
  for (std::size_t g = 0; g < grid.size(); ++g) {
    const std::size_t n = std::upper_bound(sorted.begin(), sorted.end(), grid[g]) - sorted.begin();
    out[g] = cum[n] / cum.back();
  }
  return out;
}

PsdResult pore_size_distribution(const SphereGrid& grid, const Region& region, const PsdParams& pp,
                                 std::uint64_t seed, bool quiet) {
  if (!(region.zmax > region.zmin)) throw DataError("the analysed region is empty");
  if (!(pp.tolerance > 0) || pp.batch < 1) throw UsageError("--tolerance and --batch must be > 0");
  const Box& box = grid.box();
  PsdResult res;
  std::vector<double> previous;
  std::uint64_t next = 0;
  ProgressBar bar("psd", 100, quiet);
  while (res.points < pp.max_points) {
    // One batch: candidate points are numbered, so which ones are pore points (and their order)
    // is fixed whatever the thread count.
    std::vector<Vec3> batch_points;
    while (static_cast<long>(batch_points.size()) < pp.batch) {
      CounterRng rng(seed, 40, next++);
      const Vec3 p(box.offset.x() + rng.uniform() * box.edges.x(),
                   box.offset.y() + rng.uniform() * box.edges.y(),
                   region.zmin + rng.uniform() * (region.zmax - region.zmin));
      if (grid.inside(p)) {
        const long accepted = res.points + static_cast<long>(batch_points.size());
        if (++res.solid_rejected > 1000 && res.solid_rejected > 1000 * (accepted + 1))
          throw DataError("the region has (almost) no pore space");
        continue;
      }
      batch_points.push_back(p);
    }
    std::vector<double> diam(batch_points.size());
#pragma omp parallel for schedule(dynamic, 8)
    for (long k = 0; k < static_cast<long>(batch_points.size()); ++k)
      diam[k] = 2 * largest_pore_sphere(grid, batch_points[k]).radius;
    res.diameters.insert(res.diameters.end(), diam.begin(), diam.end());
    res.points = static_cast<long>(res.diameters.size());
    const double dmax = *std::max_element(res.diameters.begin(), res.diameters.end());
    const auto g = log_grid(0.5e-9, std::max(dmax, 1e-9), 200);
    const auto q2 = weighted_cdf(res.diameters, 1, pp.d_min, g);
    if (!previous.empty()) {
      const auto q2_prev = weighted_cdf(previous, 1, pp.d_min, g);
      double change = 0;
      for (std::size_t i = 0; i < g.size(); ++i)
        change = std::max(change, std::fabs(q2[i] - q2_prev[i]));
      res.last_change = change;
      ++res.checks;
      bar.update(static_cast<std::uint64_t>(
          std::min(100.0, 100 * pp.tolerance / std::max(change, 1e-12))));
      if (change < pp.tolerance && res.points >= pp.min_points) break;
    }
    previous = res.diameters;
  }
  return res;
}

}  // namespace filmdem
