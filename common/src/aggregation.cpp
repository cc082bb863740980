#include "filmdem/aggregation.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <boost/program_options.hpp>
#include <cmath>
#include <fstream>
#include <numeric>

#include "filmdem/error.hpp"
#include "filmdem/geometry.hpp"
#include "filmdem/progress.hpp"

namespace filmdem {

namespace po = boost::program_options;

namespace {
// Fraction of a log-normal(median, gsd) that falls in [lo, hi].
double lognormal_mass(double median, double gsd, double lo, double hi) {
  const double s = std::log(gsd) * std::sqrt(2.0);
  return 0.5 * (std::erf(std::log(hi / median) / s) - std::erf(std::log(lo / median) / s));
}
}  // namespace

void AggregationParams::validate() const {
  if (!(fractal_dimension > 1 && fractal_dimension < 3))
    throw UsageError("--df must lie in (1, 3), got " + std::to_string(fractal_dimension));
  if (!(fractal_prefactor > 0)) throw UsageError("--kf must be > 0");
  if (!(diameter_median > 0) || !(diameter_gsd >= 1))
    throw UsageError("--dp-median must be > 0 and --dp-gsd >= 1");
  if (!(diameter_min > 0) || !(diameter_min < diameter_max))
    throw UsageError("--dp-min must be > 0 and below --dp-max (bounds inverted?)");
  if (diameter_gsd > 1 &&
      lognormal_mass(diameter_median, diameter_gsd, diameter_min, diameter_max) < 1e-4)
    throw UsageError("--dp-min/--dp-max leave almost none of the diameter distribution");
  if (diameter_gsd == 1 && (diameter_median < diameter_min || diameter_median > diameter_max))
    throw UsageError("--dp-median lies outside [--dp-min, --dp-max]");
  if (fixed_size == 1 || fixed_size < 0) throw UsageError("--size must be >= 2");
  for (int n : size_list)
    if (n < 2) throw UsageError("--size-list: every aggregate needs N >= 2");
  if (fixed_size == 0 && size_list.empty()) {
    if (size_min < 2) throw UsageError("--n-min must be >= 2");
    if (size_min > size_max) throw UsageError("--n-min must not exceed --n-max (bounds inverted?)");
    if (!(size_median > 0) || !(size_gsd >= 1))
      throw UsageError("--n-median must be > 0 and --n-gsd >= 1");
    if (size_gsd > 1 &&
        lognormal_mass(size_median, size_gsd, size_min - 0.5, size_max + 0.5) < 1e-4)
      throw UsageError("--n-min/--n-max leave almost none of the size distribution");
  }
  if (!(touch_tolerance >= 0 && touch_tolerance < 0.01))
    throw UsageError("--touch-tolerance must lie in [0, 0.01)");
  if (max_attempts < 1) throw UsageError("--max-attempts must be >= 1");
}

void add_aggregation_options(po::options_description& d, AggregationParams& p) {
  d.add_options()("df", po::value(&p.fractal_dimension)->default_value(p.fractal_dimension),
                  "fractal dimension D_f, in (1, 3)")(
      "kf", po::value(&p.fractal_prefactor)->default_value(p.fractal_prefactor),
      "fractal prefactor k_f")("dp-median", po::value<double>()->default_value(9.0),
                               "primary diameter median (nm)")(
      "dp-gsd", po::value(&p.diameter_gsd)->default_value(p.diameter_gsd),
      "primary diameter geometric standard deviation")(
      "dp-min", po::value<double>()->default_value(5.0), "smallest primary diameter (nm)")(
      "dp-max", po::value<double>()->default_value(20.0), "largest primary diameter (nm)")(
      "n-median", po::value(&p.size_median)->default_value(p.size_median),
      "aggregate size median (primaries)")(
      "n-gsd", po::value(&p.size_gsd)->default_value(p.size_gsd),
      "aggregate size geometric standard deviation (assumed default)")(
      "n-min", po::value(&p.size_min)->default_value(p.size_min), "smallest aggregate")(
      "n-max", po::value(&p.size_max)->default_value(p.size_max), "largest aggregate")(
      "size", po::value(&p.fixed_size)->default_value(0), "fixed aggregate size (0: distribution)")(
      "size-list", po::value<std::string>(), "file of aggregate sizes, one per line, used in turn")(
      "touch-tolerance", po::value(&p.touch_tolerance)->default_value(p.touch_tolerance),
      "relative overlap tolerance between primaries")(
      "max-attempts", po::value(&p.max_attempts)->default_value(p.max_attempts),
      "rebuilds of one aggregate before giving up");
}

void finish_aggregation_options(const po::variables_map& vm, AggregationParams& p) {
  p.diameter_median = vm["dp-median"].as<double>() * 1e-9;
  p.diameter_min = vm["dp-min"].as<double>() * 1e-9;
  p.diameter_max = vm["dp-max"].as<double>() * 1e-9;
  if (vm.count("size-list")) {
    const std::string file = vm["size-list"].as<std::string>();
    std::ifstream in(file);
    if (!in) throw DataError(file + ": cannot open size list");
    std::string line;
    long lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
      try {
        std::size_t used;
        const int n = std::stoi(line, &used);
        p.size_list.push_back(n);
      } catch (const std::exception&) {
        throw DataError(file + ": line " + std::to_string(lineno) + ": not an integer size");
      }
    }
    if (p.size_list.empty()) throw DataError(file + ": no aggregate sizes");
  }
  p.validate();
}

void gyration(const std::vector<Vec3>& x, const std::vector<double>& r, double& rg, double& a) {
  double m = 0, log_r = 0;
  Vec3 cm = Vec3::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double mi = r[i] * r[i] * r[i];
    m += mi;
    cm += mi * x[i];
    log_r += std::log(r[i]);
  }
  cm /= m;
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    s += r[i] * r[i] * r[i] * ((x[i] - cm).squaredNorm() + 0.6 * r[i] * r[i]);
  rg = std::sqrt(s / m);
  a = std::exp(log_r / static_cast<double>(x.size()));
}

int aggregate_size(const AggregationParams& p, std::uint64_t seed, std::uint64_t index) {
  if (!p.size_list.empty()) return p.size_list[index % p.size_list.size()];
  if (p.fixed_size > 0) return p.fixed_size;
  CounterRng rng(seed, 1, index);
  for (;;) {
    const double v = p.size_median * std::exp(std::log(p.size_gsd) * rng.normal());
    const long n = std::lround(v);
    if (n >= p.size_min && n <= p.size_max) return static_cast<int>(n);
  }
}

std::vector<int> plan_sizes(const AggregationParams& p, std::uint64_t seed, long primaries,
                            long aggregates) {
  std::vector<int> sizes;
  long total = 0;
  for (std::uint64_t k = 0;; ++k) {
    if (aggregates > 0 ? static_cast<long>(sizes.size()) >= aggregates : total >= primaries) break;
    sizes.push_back(aggregate_size(p, seed, k));
    total += sizes.back();
  }
  return sizes;
}

namespace {

// A cluster under construction: positions in a common frame, with mass bookkeeping.
struct Cluster {
  std::vector<Vec3> x;
  std::vector<double> r;
  double mass = 0, rg = 0, log_r_sum = 0;
  Vec3 cm = Vec3::Zero();
  void refresh() {
    mass = 0;
    log_r_sum = 0;
    cm.setZero();
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double mi = r[i] * r[i] * r[i];
      mass += mi;
      cm += mi * x[i];
      log_r_sum += std::log(r[i]);
    }
    cm /= mass;
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      s += r[i] * r[i] * r[i] * ((x[i] - cm).squaredNorm() + 0.6 * r[i] * r[i]);
    rg = std::sqrt(s / mass);
  }
  double max_extent() const {
    double e = 0;
    for (std::size_t i = 0; i < x.size(); ++i) e = std::max(e, (x[i] - cm).norm() + r[i]);
    return e;
  }
};

// Squared distance between the merged clusters' centres of mass that gives the merged cluster the
// fractal law's R_g (parallel-axis theorem; Filippov et al. 2000 eq. 5, with masses ~ r^3).
double gamma_squared(const AggregationParams& p, const Cluster& A, const Cluster& B) {
  const double n = static_cast<double>(A.x.size() + B.x.size());
  const double a = std::exp((A.log_r_sum + B.log_r_sum) / n);
  const double rg = a * std::pow(n / p.fractal_prefactor, 1.0 / p.fractal_dimension);
  const double m = A.mass + B.mass;
  return (m * m * rg * rg - m * (A.mass * A.rg * A.rg + B.mass * B.rg * B.rg)) / (A.mass * B.mass);
}

bool overlaps(const Vec3& x, double r, const Cluster& C, double tol, std::size_t skip) {
  for (std::size_t k = 0; k < C.x.size(); ++k) {
    if (k == skip) continue;
    const double lim = (1 - tol) * (r + C.r[k]);
    if ((x - C.x[k]).squaredNorm() < lim * lim) return true;
  }
  return false;
}

template <class T>
void shuffle(std::vector<T>& v, CounterRng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
}

// Adds one primary to cluster C so that it touches one primary, overlaps none and puts the
// cluster on the fractal law (particle-cluster step).
bool add_primary(const AggregationParams& p, Cluster& C, double r, CounterRng& rng) {
  Cluster single;
  single.x = {Vec3::Zero()};
  single.r = {r};
  single.refresh();
  const double g2 = gamma_squared(p, C, single);
  if (!(g2 > 0)) return false;
  const double gamma = std::sqrt(g2);
  std::vector<std::size_t> candidates;
  for (std::size_t j = 0; j < C.x.size(); ++j)
    if (std::fabs((C.x[j] - C.cm).norm() - gamma) <= r + C.r[j]) candidates.push_back(j);
  shuffle(candidates, rng);
  for (std::size_t j : candidates) {
    for (int t = 0; t < 24; ++t) {
      Vec3 x;
      if (!sphere_intersection_point(C.cm, gamma, C.x[j], r + C.r[j], rng.uniform(0, 2 * M_PI), x))
        break;
      if (overlaps(x, r, C, p.touch_tolerance, j)) continue;
      C.x.push_back(x);
      C.r.push_back(r);
      C.refresh();
      return true;
    }
  }
  return false;
}

// Merges B into A (cluster-cluster step): B's centre of mass at distance Gamma from A's, random
// orientation, touching at one primary pair, no overlap elsewhere.
bool merge(const AggregationParams& p, Cluster& A, const Cluster& B, CounterRng& rng) {
  const double g2 = gamma_squared(p, A, B);
  if (!(g2 > 0)) return false;
  const double gamma = std::sqrt(g2);
  if (gamma > A.max_extent() + B.max_extent()) return false;
  struct Pair {
    std::size_t i, j;
    double lo, hi;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < A.x.size(); ++i) {
    const double di = (A.x[i] - A.cm).norm();
    for (std::size_t j = 0; j < B.x.size(); ++j) {
      const double ej = (B.x[j] - B.cm).norm(), s = A.r[i] + B.r[j];
      // D = |x_i - cm_B| must reach both constraints: |Gamma - d_i| <= D <= Gamma + d_i and
      // |s - e_j| <= D <= s + e_j.
      const double lo = std::max(std::fabs(gamma - di), std::fabs(s - ej));
      const double hi = std::min(gamma + di, s + ej);
      if (lo <= hi) pairs.push_back({i, j, lo, hi});
    }
  }
  shuffle(pairs, rng);
  if (pairs.size() > 256) pairs.resize(256);
  for (const Pair& pr : pairs) {
    const double s = A.r[pr.i] + B.r[pr.j];
    const Vec3 yj = B.x[pr.j] - B.cm;
    const double ej = yj.norm();
    for (int t = 0; t < 4; ++t) {
      const double D = rng.uniform(pr.lo, pr.hi);
      Vec3 cmB, xj;
      if (!sphere_intersection_point(A.cm, gamma, A.x[pr.i], D, rng.uniform(0, 2 * M_PI), cmB))
        continue;
      Eigen::Quaterniond q = random_rotation(rng);
      if (ej > 1e-6 * s) {
        if (!sphere_intersection_point(A.x[pr.i], s, cmB, ej, rng.uniform(0, 2 * M_PI), xj))
          continue;
        const Eigen::Quaterniond spin(Eigen::AngleAxisd(rng.uniform(0, 2 * M_PI), yj / ej));
        q = Eigen::Quaterniond::FromTwoVectors(yj, xj - cmB) * spin;
      }
      const Eigen::Matrix3d R = q.toRotationMatrix();
      bool clash = false;
      std::vector<Vec3> placed(B.x.size());
      for (std::size_t k = 0; k < B.x.size() && !clash; ++k) {
        placed[k] = cmB + R * (B.x[k] - B.cm);
        clash = overlaps(placed[k], B.r[k], A, p.touch_tolerance, k == pr.j ? pr.i : SIZE_MAX);
      }
      if (clash) continue;
      // The touching pair must really touch (guards the geometry above).
      const double dist = (placed[pr.j] - A.x[pr.i]).norm();
      if (std::fabs(dist - s) > 1e-9 * s) continue;
      A.x.insert(A.x.end(), placed.begin(), placed.end());
      A.r.insert(A.r.end(), B.r.begin(), B.r.end());
      A.refresh();
      return true;
    }
  }
  return false;
}

double sample_diameter(const AggregationParams& p, CounterRng& rng) {
  for (;;) {
    const double d = p.diameter_median * std::exp(std::log(p.diameter_gsd) * rng.normal());
    if (d >= p.diameter_min && d <= p.diameter_max) return d;
  }
}

bool try_build(const AggregationParams& p, const std::vector<double>& radii, CounterRng& rng,
               Cluster& out) {
  const int n = static_cast<int>(radii.size());
  // Particle-cluster growth of 2^k sub-clusters of >= 4 primaries, then hierarchical
  // cluster-cluster merging (FracVAL's scheme). Which sub-cluster a primary joins is free: when
  // the law cannot take the next primary of the pool (Gamma^2 <= 0 or no place to touch), a later
  // one is tried, so that all primaries are used and none is redrawn.
  std::vector<double> pool = radii;
  shuffle(pool, rng);
  int levels = 0;
  while ((n >> (levels + 1)) >= 4) ++levels;
  const int nsub = 1 << levels;
  std::vector<Cluster> clusters;
  for (int c = 0; c < nsub; ++c) {
    const int size = n / nsub + (c < n % nsub ? 1 : 0);
    Cluster C;
    C.x = {Vec3::Zero(), Vec3::Zero()};
    C.r = {pool.back()};
    pool.pop_back();
    C.x[1] = random_unit_vector(rng) * (C.r[0] + pool.back());
    C.r.push_back(pool.back());
    pool.pop_back();
    C.refresh();
    for (int k = 2; k < size; ++k) {
      bool placed = false;
      for (std::size_t q = pool.size(); q-- > 0 && !placed;)
        if (add_primary(p, C, pool[q], rng)) {
          pool.erase(pool.begin() + static_cast<long>(q));
          placed = true;
        }
      if (!placed) return false;
    }
    clusters.push_back(std::move(C));
  }
  while (clusters.size() > 1) {
    shuffle(clusters, rng);
    std::vector<Cluster> next_level;
    std::vector<bool> used(clusters.size(), false);
    for (std::size_t a = 0; a < clusters.size(); ++a) {
      if (used[a]) continue;
      used[a] = true;
      for (std::size_t b = a + 1; b < clusters.size(); ++b)
        if (!used[b] && merge(p, clusters[a], clusters[b], rng)) {
          used[b] = true;
          break;
        }
      // A cluster that found no partner waits for the next level.
      next_level.push_back(std::move(clusters[a]));
    }
    if (next_level.size() == clusters.size()) return false;  // no merge at all: give up
    clusters = std::move(next_level);
  }
  out = std::move(clusters[0]);
  return true;
}

}  // namespace

Aggregate build_aggregate(const AggregationParams& p, std::uint64_t seed, std::uint64_t index,
                          int n) {
  // The radii are drawn once, from their own stream: retrying the geometry must not bias the size
  // distribution towards primaries that are easy to place.
  CounterRng radius_rng(seed, 2, index);
  std::vector<double> radii(static_cast<std::size_t>(n));
  for (double& r : radii) r = 0.5 * sample_diameter(p, radius_rng);
  for (int attempt = 0; attempt < p.max_attempts; ++attempt) {
    CounterRng rng(seed, 100u + static_cast<std::uint32_t>(attempt), index);
    Cluster C;
    C.x = {Vec3::Zero()};
    C.r = {radii[0]};
    C.refresh();
    if (n >= 2 && n < 4) {
      // Too small for the hierarchy: a dimer, then particle-cluster steps.
      C.x.push_back(random_unit_vector(rng) * (radii[0] + radii[1]));
      C.r.push_back(radii[1]);
      C.refresh();
      bool ok = true;
      for (int k = 2; k < n && ok; ++k) ok = add_primary(p, C, radii[k], rng);
      if (!ok) continue;
    } else if (n >= 4 && !try_build(p, radii, rng, C)) {
      continue;
    }
    Aggregate agg;
    agg.radius = C.r;
    for (const Vec3& x : C.x) agg.position.push_back(x - C.cm);
    gyration(agg.position, agg.radius, agg.radius_of_gyration, agg.mean_radius);
    return agg;
  }
  throw DataError("aggregate " + std::to_string(index) + " (N = " + std::to_string(n) +
                  "): no arrangement satisfying D_f = " + std::to_string(p.fractal_dimension) +
                  ", k_f = " + std::to_string(p.fractal_prefactor) + " found in " +
                  std::to_string(p.max_attempts) + " attempts (are D_f and k_f compatible?)");
}

std::vector<Aggregate> build_library(const AggregationParams& p, std::uint64_t seed,
                                     const std::vector<int>& sizes, bool quiet) {
  std::vector<Aggregate> lib(sizes.size());
  ProgressBar bar("gen-aggregates", sizes.size(), quiet);
  std::atomic<long> done{0};
  std::string error;
#pragma omp parallel for schedule(dynamic, 16)
  for (long k = 0; k < static_cast<long>(sizes.size()); ++k) {
    try {
      lib[k] = build_aggregate(p, seed, static_cast<std::uint64_t>(k), sizes[k]);
    } catch (const std::exception& e) {
#pragma omp critical
      if (error.empty()) error = e.what();
    }
    const long d = ++done;
    if (omp_get_thread_num() == 0) bar.update(static_cast<std::uint64_t>(d));
  }
  if (!error.empty()) throw DataError(error);
  return lib;
}

Film library_to_film(const std::vector<Aggregate>& lib) {
  Film f;
  Film::Extra size{{static_cast<std::int64_t>(lib.size())}, {}, "1"};
  Film::Extra rg{{static_cast<std::int64_t>(lib.size())}, {}, "m"};
  Film::Extra a{{static_cast<std::int64_t>(lib.size())}, {}, "m"};
  for (std::size_t k = 0; k < lib.size(); ++k) {
    for (std::size_t i = 0; i < lib[k].position.size(); ++i) {
      f.position.push_back(lib[k].position[i]);
      f.radius.push_back(lib[k].radius[i]);
      f.aggregate.push_back(static_cast<std::int64_t>(k));
      f.id.push_back(static_cast<std::int64_t>(f.id.size()) + 1);
    }
    size.values.push_back(static_cast<double>(lib[k].position.size()));
    rg.values.push_back(lib[k].radius_of_gyration);
    a.values.push_back(lib[k].mean_radius);
  }
  f.extras["aggregate_size"] = size;
  f.extras["aggregate_radius_of_gyration"] = rg;
  f.extras["aggregate_mean_radius"] = a;
  return f;
}

std::vector<Aggregate> film_to_library(const Film& f, const std::string& where) {
  std::map<std::int64_t, std::size_t> slot;
  std::vector<Aggregate> lib;
  for (std::size_t i = 0; i < f.size(); ++i) {
    auto it = slot.find(f.aggregate[i]);
    if (it == slot.end()) {
      it = slot.emplace(f.aggregate[i], lib.size()).first;
      lib.emplace_back();
    }
    lib[it->second].position.push_back(f.position[i]);
    lib[it->second].radius.push_back(f.radius[i]);
  }
  if (lib.empty()) throw DataError(where + ": no aggregates in the library");
  for (auto& agg : lib) {
    // Re-centre on the centre of mass: libraries from other sources need not be centred.
    double m = 0;
    Vec3 cm = Vec3::Zero();
    for (std::size_t i = 0; i < agg.position.size(); ++i) {
      const double mi = std::pow(agg.radius[i], 3);
      m += mi;
      cm += mi * agg.position[i];
    }
    cm /= m;
    for (auto& x : agg.position) x -= cm;
    gyration(agg.position, agg.radius, agg.radius_of_gyration, agg.mean_radius);
  }
  return lib;
}

FractalFit fit_fractal_law(const std::vector<Aggregate>& lib) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  double n = 0;
  for (const auto& agg : lib) {
    if (agg.position.size() < 2) continue;
    const double x = std::log(agg.radius_of_gyration / agg.mean_radius);
    const double y = std::log(static_cast<double>(agg.position.size()));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    n += 1;
  }
  FractalFit fit{0, 0, 0};
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
  if (n < 2 || vx <= 0) return fit;
  fit.fractal_dimension = cxy / vx;
  fit.fractal_prefactor = std::exp((sy - fit.fractal_dimension * sx) / n);
  fit.r_squared = vy > 0 ? cxy * cxy / (vx * vy) : 1.0;
  return fit;
}

}  // namespace filmdem
