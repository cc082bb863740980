#include "filmdem/pore_size.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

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
  std::vector<double> x, y, z, r, lb, lbo, num;  // num = |d|^2 - r^2
  double z_lo = 0, z_hi = 0;                     // planes, relative to the point
  Vec3 ref = Vec3::Zero();  // lb is measured from here (the point, or a local list's centre)
  bool ref_is_origin = true;

  void clear() {
    for (auto* v : {&x, &y, &z, &r, &lb, &lbo, &num}) v->clear();
  }
  void push(double dx, double dy, double dz, double rad) {
    const double d2 = dx * dx + dy * dy + dz * dz;
    x.push_back(dx);
    y.push_back(dy);
    z.push_back(dz);
    r.push_back(rad);
    lb.push_back(0.5 * (std::sqrt(d2) - rad));
    lbo.push_back(lb.back());
    num.push_back(d2 - rad * rad);
  }
  void sort_by_bound() {
    // Scratch kept per thread: large neighbourhoods would otherwise allocate (and page-fault)
    // seven arrays per pore point.
    // The sort key is the bound as a float (a non-negative float's bits order like the number)
    // packed with the index: one plain integer sort, about three times faster than sorting
    // indices through a comparator.
    thread_local std::vector<std::uint64_t> order;
    thread_local std::vector<double> scratch;
    const std::size_t n = x.size();
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float key = static_cast<float>(std::max(lb[i], 0.0));
      std::uint32_t bits;
      std::memcpy(&bits, &key, sizeof bits);
      order[i] = (static_cast<std::uint64_t>(bits) << 32) | i;
    }
    std::sort(order.begin(), order.end());
    // Then exact: the early stops need lb ascending (one insertion pass, the order is nearly so).
    for (std::size_t i = 1; i < n; ++i) {
      const std::uint64_t o = order[i];
      const double key = lb[o & 0xffffffffu];
      std::size_t j = i;
      for (; j > 0 && lb[order[j - 1] & 0xffffffffu] > key; --j) order[j] = order[j - 1];
      order[j] = o;
    }
    scratch.resize(n);
    for (auto* v : {&x, &y, &z, &r, &lb, &lbo, &num}) {
      for (std::size_t i = 0; i < n; ++i) scratch[i] = (*v)[order[i] & 0xffffffffu];
      v->swap(scratch);
    }
  }
  // The primaries whose surface lies within `bound` of c0 (the planes are kept), sorted by their
  // bound from c0: enough to get dist(c) right for |c - c0| <= m when bound >= dist(c0) + 2 m,
  // and the anchored radius right when the resulting sphere B(R u, R) has |R u - c0| <= m and
  // R <= dist(c0) + m.
  void filter_from(const Neighbourhood& all, const Vec3& c0, double bound) {
    clear();
    z_lo = all.z_lo;
    z_hi = all.z_hi;
    ref = c0;
    ref_is_origin = false;
    const std::size_t n = all.x.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = c0.x() - all.x[i], dy = c0.y() - all.y[i], dz = c0.z() - all.z[i];
      const double lim = bound + all.r[i], q = dx * dx + dy * dy + dz * dz;
      if (q > lim * lim) continue;
      x.push_back(all.x[i]);
      y.push_back(all.y[i]);
      z.push_back(all.z[i]);
      r.push_back(all.r[i]);
      lb.push_back(0.5 * (std::sqrt(q) - all.r[i]));
      lbo.push_back(all.lbo[i]);
      num.push_back(all.num[i]);
    }
    sort_by_bound();
  }
  // Distance from c to the nearest surface (negative inside a primary).
  // With a floor: stops as soon as the value is known to lie below it (then returns a value
  // below the floor, not the distance).
  double dist(const Vec3& c, double floor = -1e300) const {
    double d = std::min(c.z() - z_lo, z_hi - c.z());
    const double cn = (c - ref).norm();
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (2 * lb[i] - cn >= d) break;  // this and every later primary is farther
      const double dx = c.x() - x[i], dy = c.y() - y[i], dz = c.z() - z[i];
      const double q = dx * dx + dy * dy + dz * dz, lim = d + r[i];
      if (lim > 0 && q >= lim * lim) continue;
      d = std::min(d, std::sqrt(q) - r[i]);
      if (d < floor) return d;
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
    const double cn = (c - ref).norm();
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
  // With a floor: stops once the radius is known not to exceed it.
  double anchored(const Vec3& u, double floor = -1e300) const {
    double R = 1e300;
    if (u.z() < 1) R = std::min(R, -z_lo / (1 - u.z()));
    if (u.z() > -1) R = std::min(R, z_hi / (1 + u.z()));
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (lbo[i] >= R) {
        if (ref_is_origin) break;  // sorted by lbo
        continue;
      }
      const double den = r[i] + u.x() * x[i] + u.y() * y[i] + u.z() * z[i];
      if (den <= 0 || num[i] >= 2 * R * den) continue;
      R = 0.5 * num[i] / den;
      if (R <= floor) return R;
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
  double margin() const { return m_; }
  bool covers_ball(const Vec3& c, double radius) const {
    return m_ > 0 && (c - c0_).norm() + radius <= m_;
  }
  double dist(const Vec3& c, double floor = -1e300) const {
    return covers(c) ? local_.dist(c, floor) : all_.dist(c, floor);
  }
  Vec3 ascent(const Vec3& c, double value, double eps) const {
    return covers(c) && eps <= m_ ? local_.ascent(c, value, eps) : all_.ascent(c, value, eps);
  }
  double anchored(const Vec3& u, double floor = -1e300) const {
    // The local list is a subset: its radius bounds the full one from above.
    const double R = local_.anchored(u, floor);
    if (R <= floor || (R <= d0_ + m_ && covers(R * u))) return R;
    return all_.anchored(u, floor);
  }

 private:
  const Neighbourhood& all_;
  Neighbourhood local_;
  Vec3 c0_ = Vec3::Zero();
  double m_ = 0, d0_ = 0;
};

// Pattern search on the unit sphere for the largest anchored radius, from u.
double refine_direction(const Neighbourhood& nb, Vec3& u, double value, double min_step) {
  LocalView view(nb);
  double step = 0.12;
  double margin = -1;
  while (step > min_step) {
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
        const double R = view.anchored(v, best);
        if (R > best) {
          best = R;
          best_u = v;
        }
      }
    if (best > value * (1 + 1e-12)) {  // (tiny gains would otherwise never shrink the step)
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
double climb(const Neighbourhood& nb, Vec3& c, double value, double relative_stop,
             double relative_start = 0.25) {
  LocalView view(nb);
  double step = relative_start * std::max(value, 1e-10);
  const double stop = relative_stop * std::max(value, 1e-10);
  while (step > stop) {
    // The local list must cover every candidate c + step e.
    // (and must stay small: a list built for long steps would make every later query slow).
    if (!view.covers_ball(c, step) || view.margin() > 16 * step) view.centre_on(c, 4 * step);
    double best = value;
    Vec3 best_c = c;
    auto try_step = [&](const Vec3& e) {
      // Only whether t beats `best` matters, so the queries stop early. Inside (dist >= |t|)
      // the value is dist(t); outside, the anchored radius along t, which is below |t|: with
      // |t| <= best neither can win once dist(t) < best.
      Vec3 t = c + step * e;
      const double tn = t.norm();
      double v = view.dist(t, std::max(best, tn));
      if (v < tn) {  // outside: back onto the boundary along the same direction
        if (tn <= best) return;
        const Vec3 u = t / tn;
        v = view.anchored(u, best);
        t = v * u;
      }
      if (v > best) {
        best = v;
        best_c = t;
      }
    };
    // The steepest-ascent direction first: where it gains, the 14 pattern directions (which
    // only matter on ridges and at the boundary) are not needed this step.
    const Vec3 w = view.ascent(c, value, step);
    const bool stationary = w.squaredNorm() <= 1e-20;
    if (!stationary) try_step(w.normalized());
    // Inside, a zero ascent direction means c is a maximum at this step's resolution: halve.
    // On the boundary (|c| = dist(c)) the constraint can block the ascent, and off a maximum it
    // can miss ridges: there the pattern directions search.
    const bool on_boundary = c.norm() >= value * (1 - 1e-6);
    if (!(best > value * (1 + 1e-12)) && (on_boundary || !stationary))
      for (const Vec3& e : pattern_directions()) try_step(e);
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

}  // namespace

PoreSphere largest_pore_sphere(const SphereGrid& grid, const Vec3& p) {
  constexpr double coarse_stop = 1e-2, fine_stop = 1e-4;  // climb steps, relative to the radius
  thread_local Neighbourhood nb;
  thread_local std::vector<double> gx, gy, gz, gr;
  // The substrate and the film top bound the pores of a film; a box periodic in z has neither.
  nb.z_lo = grid.periodic_z() ? -1e300 : grid.z_min() - p.z();
  nb.z_hi = grid.periodic_z() ? 1e300 : grid.z_max() - p.z();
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
      const double R = nb.anchored(dirs[k], top[2].first);
      if (R > top[2].first) {
        top[2] = {R, k};
        std::sort(top.begin(), top.end(), [](auto& a, auto& b) { return a.first > b.first; });
      }
    }
    // With too few neighbours the coarse radius overshoots; gather more before refining.
    if (2 * top[0].first > reach) {
      reach = std::min(2.1 * top[0].first + grid.max_radius(), 2 * reach);
      continue;
    }
    // Each refined direction is climbed from: the best sphere through p need not lead to the
    // best sphere containing it. Every start is climbed coarsely (steps down to 1% of the
    // radius); only those within 1% of the best are then climbed on to steps of 1e-4 of it.
    std::array<PoreSphere, 6> found;
    int nfound = 0;
    double coarse_best = -1;
    auto climb_coarse = [&](Vec3 c, double v0) {
      const double v = climb(nb, c, v0, coarse_stop);
      found[nfound++] = {c, v};
      coarse_best = std::max(coarse_best, v);
    };
    for (const auto& [R, k] : top) {
      Vec3 u = dirs[k];
      const double v = refine_direction(nb, u, R, 1e-3);
      climb_coarse(v * u, v);
    }
    // Spheres that contain p without touching it sit around local maxima of the distance to the
    // surfaces: climb from p itself and from the two best centres of a coarse lattice (spacing
    // R/2 over +-1.5 R, R the best radius so far) whose spheres contain p.
    std::array<std::pair<double, Vec3>, 3> starts;
    starts.fill({-1.0, Vec3::Zero()});
    starts[2] = {std::max(nb.dist(Vec3::Zero()), 0.0), Vec3::Zero()};
    const double h = 0.5 * coarse_best;
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int e = -3; e <= 3; ++e) {
          const Vec3 c(a * h, b * h, e * h);
          const double v = nb.dist(c, std::max(c.norm(), starts[1].first));
          if (c.norm() > v || v <= starts[1].first) continue;
          if (v > starts[0].first) {
            starts[1] = starts[0];
            starts[0] = {v, c};
          } else if (v > starts[1].first) {
            starts[1] = {v, c};
          }
        }
    for (auto& [v0, c0] : starts)
      if (v0 >= 0) climb_coarse(c0, v0);
    // Fine climbs; starts that ended on the same centre are climbed once.
    for (int i = 1; i < nfound; ++i)  // (at most six: insertion sort, largest first)
      for (int j = i; j > 0 && found[j].radius > found[j - 1].radius; --j)
        std::swap(found[j], found[j - 1]);
    PoreSphere best;
    best.radius = -1;
    for (int i = 0; i < nfound && found[i].radius >= 0.99 * coarse_best; ++i) {
      bool repeat = false;
      for (int j = 0; j < i && !repeat; ++j)
        repeat = (found[i].centre - found[j].centre).norm() <= 1e-3 * found[j].radius;
      if (repeat) continue;
      Vec3 c = found[i].centre;
      const double v = climb(nb, c, found[i].radius, fine_stop, 4 * coarse_stop);
      if (v > best.radius) best = {c, v};
    }
    // Every primary that could cut a sphere of radius R containing p has its surface within 2R
    // of p; if those were all gathered the answer is final.
    if (2 * best.radius <= reach) {
      best.radius = std::min(best.radius, nb.dist(best.centre));  // exact radius at the centre
      best.centre += p;
      return best;
    }
    reach = std::min(2.1 * best.radius + grid.max_radius(), 2 * reach);
  }
  throw DataError("pore search did not converge (unbounded pore?)");
}

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> g(n);
  for (int k = 0; k < n; ++k) g[k] = lo * std::pow(hi / lo, k / (n - 1.0));
  return g;
}

double weighted_quantile(const std::vector<double>& d, PoreWeight weight, double d_min, double q) {
  const int k = static_cast<int>(weight);
  std::vector<std::pair<double, double>> w;
  double total = 0;
  for (double x : d)
    if (x >= d_min && x > 0) {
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

std::vector<double> weighted_cdf(const std::vector<double>& d, PoreWeight weight, double d_min,
                                 const std::vector<double>& grid) {
  const int k = static_cast<int>(weight);
  std::vector<double> sorted;
  for (double x : d)
    if (x >= d_min && x > 0) sorted.push_back(x);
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
    const auto q2 = weighted_cdf(res.diameters, PoreWeight::area, pp.d_min, g);
    if (!previous.empty()) {
      const auto q2_prev = weighted_cdf(previous, PoreWeight::area, pp.d_min, g);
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

Results psd_results(const PsdResult& r, const PsdParams& p) {
  Results res;
  auto quantiles = [&](PoreWeight weight, const std::string& suffix) {
    for (int k = 0; k < 5; ++k)
      res.add(psd_quantile_names[k] + suffix,
              weighted_quantile(r.diameters, weight, p.d_min, psd_quantiles[k]), "m");
  };
  quantiles(PoreWeight::area, "");
  res.add("d_max", *std::max_element(r.diameters.begin(), r.diameters.end()), "m");
  quantiles(PoreWeight::volume, "_volume");
  res.add("d50_number", weighted_quantile(r.diameters, PoreWeight::number, p.d_min, 0.5), "m");
  res.add("d_min", p.d_min, "m");
  res.add("samples", static_cast<double>(r.points));
  res.add("last_change", r.last_change);
  const auto grid = log_grid(0.5e-9, 500e-9, 200);
  res.add_array("diameter", grid, "m");
  res.add_array("Q2", weighted_cdf(r.diameters, PoreWeight::area, p.d_min, grid));
  res.add_array("Q3", weighted_cdf(r.diameters, PoreWeight::volume, p.d_min, grid));
  res.add_array("Q0", weighted_cdf(r.diameters, PoreWeight::number, p.d_min, grid));
  res.add_array("sampled_diameters", r.diameters, "m");
  return res;
}

}  // namespace filmdem
