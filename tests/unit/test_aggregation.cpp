// gen-aggregates: the fractal law over an ensemble, contact geometry, determinism, bad parameters.
#include <omp.h>

#include <cmath>

#include "check.hpp"
#include "filmdem/aggregation.hpp"
#include "filmdem/error.hpp"

using namespace filmdem;

namespace {
// R_g and a computed here from the coordinates, independently of the library: masses ~ r^3 and
// each primary a solid sphere (3/5 r^2), a the geometric-mean radius.
void test_gyration(const Aggregate& g, double& rg, double& a) {
  double m = 0, lr = 0;
  Vec3 cm = Vec3::Zero();
  for (std::size_t i = 0; i < g.position.size(); ++i) {
    const double mi = std::pow(g.radius[i], 3);
    m += mi;
    cm += mi * g.position[i];
    lr += std::log(g.radius[i]);
  }
  cm /= m;
  double s = 0;
  for (std::size_t i = 0; i < g.position.size(); ++i)
    s += std::pow(g.radius[i], 3) *
         ((g.position[i] - cm).squaredNorm() + 0.6 * std::pow(g.radius[i], 2));
  rg = std::sqrt(s / m);
  a = std::exp(lr / static_cast<double>(g.position.size()));
}

struct Fit {
  double df, kf;
};
Fit fit(const std::vector<Aggregate>& lib) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(lib.size());
  for (const auto& g : lib) {
    double rg, a;
    test_gyration(g, rg, a);
    const double x = std::log(rg / a), y = std::log(static_cast<double>(g.position.size()));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double df = (sxy - sx * sy / n) / (sxx - sx * sx / n);
  return {df, std::exp((sy - df * sx) / n)};
}

bool connected_under(const Aggregate& g, double f_create) {
  const std::size_t n = g.position.size();
  std::vector<int> seen(n, 0), stack{0};
  seen[0] = 1;
  std::size_t count = 1;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (std::size_t j = 0; j < n; ++j)
      if (!seen[j] &&
          (g.position[i] - g.position[j]).norm() < f_create * (g.radius[i] + g.radius[j])) {
        seen[j] = 1;
        ++count;
        stack.push_back(static_cast<int>(j));
      }
  }
  return count == n;
}
}  // namespace

TEST(fractal_law_recovered_for_several_targets) {
  // Each aggregate is built on the law, so the ensemble fit must return the targets to within
  // rounding; 1e-6 leaves room only for floating-point error.
  const double targets[][2] = {{1.8, 1.3}, {2.2, 1.1}, {1.6, 1.5}, {2.5, 0.9}};
  for (const auto& t : targets) {
    AggregationParams p;
    p.fractal_dimension = t[0];
    p.fractal_prefactor = t[1];
    const auto lib = build_library(p, 11, plan_sizes(p, 11, 0, 120), true);
    const Fit f = fit(lib);
    CHECK_NEAR(f.df, t[0], 1e-6);
    CHECK_NEAR(f.kf, t[1], 1e-6);
    // Every aggregate individually on the law (not only the ensemble).
    for (const auto& g : lib) {
      double rg, a;
      test_gyration(g, rg, a);
      CHECK_REL(static_cast<double>(g.position.size()), t[1] * std::pow(rg / a, t[0]), 1e-8);
    }
  }
}

TEST(primaries_touch_without_overlap_and_stay_connected) {
  AggregationParams p;
  const auto lib = build_library(p, 5, plan_sizes(p, 5, 0, 150), true);
  for (const auto& g : lib) {
    CHECK(g.position.size() >= 13 && g.position.size() <= 128);
    int touching = 0;
    for (std::size_t i = 0; i < g.position.size(); ++i)
      for (std::size_t j = i + 1; j < g.position.size(); ++j) {
        const double d = (g.position[i] - g.position[j]).norm(), s = g.radius[i] + g.radius[j];
        CHECK(d >= (1 - 1e-6) * s);
        if (d <= (1 + 1e-9) * s) ++touching;
      }
    CHECK(touching >= static_cast<int>(g.position.size()) - 1);  // a tree of contacts at least
    CHECK(connected_under(g, 1.0 + 1e-9));
    for (double r : g.radius) CHECK(r >= 2.5e-9 && r <= 10e-9);
  }
}

TEST(primary_diameters_follow_the_truncated_lognormal) {
  AggregationParams p;
  const auto lib = build_library(p, 9, plan_sizes(p, 9, 40000, 0), true);
  std::vector<double> d;
  for (const auto& g : lib)
    for (double r : g.radius) d.push_back(2 * r);
  std::sort(d.begin(), d.end());
  // Median of the truncated distribution: untruncated median 9 nm, truncation at 5 and 20 nm
  // removes 4.1% below and 0.3% above (erf of ln(d/9)/(sqrt 2 ln 1.45)), so the median shifts to
  // the 52.0% quantile of the parent: 9 exp(0.050 ln 1.45) nm = 9.17 nm.
  CHECK_NEAR(d[d.size() / 2], 9.17e-9, 0.08e-9);
}

TEST(library_is_independent_of_thread_count) {
  AggregationParams p;
  const auto sizes = plan_sizes(p, 3, 0, 64);
  omp_set_num_threads(1);
  const auto a = build_library(p, 3, sizes, true);
  omp_set_num_threads(2);
  const auto b = build_library(p, 3, sizes, true);
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(a[k].position.size() == b[k].position.size());
    for (std::size_t i = 0; i < a[k].position.size(); ++i)
      CHECK(a[k].position[i] == b[k].position[i]);
  }
}

TEST(bad_parameters_are_rejected) {
  AggregationParams p;
  p.fractal_dimension = 3.2;
  CHECK_THROWS(p.validate(), UsageError);
  p = {};
  p.fractal_dimension = 1.0;
  CHECK_THROWS(p.validate(), UsageError);
  p = {};
  p.fixed_size = 1;
  CHECK_THROWS(p.validate(), UsageError);
  p = {};
  p.diameter_min = 30e-9;
  CHECK_THROWS(p.validate(), UsageError);
  p = {};
  p.size_min = 100;
  p.size_max = 20;
  CHECK_THROWS(p.validate(), UsageError);
  p = {};
  p.fractal_prefactor = -1;
  CHECK_THROWS(p.validate(), UsageError);
}
