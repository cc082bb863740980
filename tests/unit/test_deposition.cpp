// deposit: analytic landing heights, periodic seam, film-wide contact and overlap checks.
#include <cmath>

#include "check.hpp"
#include "filmdem/deposition.hpp"
#include "filmdem/error.hpp"
#include "filmdem/geometry.hpp"

using namespace filmdem;

TEST(sphere_on_sphere_lands_at_analytic_height) {
  BallisticFilm bf(200e-9, 200e-9, 10e-9);
  const double r1 = 5e-9, r2 = 8e-9, rho = 6e-9;
  const double z1 = bf.drop({Vec3::Zero()}, {r1}, 100e-9, 100e-9, 0);
  CHECK_NEAR(z1, r1, 1e-20);  // on the substrate
  const double z2 = bf.drop({Vec3::Zero()}, {r2}, 100e-9 + rho, 100e-9, 1);
  CHECK_NEAR(z2, r1 + std::sqrt((r1 + r2) * (r1 + r2) - rho * rho), 1e-18);
  // Laterally out of reach: falls to the substrate.
  const double z3 = bf.drop({Vec3::Zero()}, {r2}, 100e-9, 100e-9 + r1 + r2 + 1e-12 + 8e-9, 2);
  CHECK(z3 >= r2 - 1e-20);
}

TEST(drop_near_the_periodic_seam_touches_the_image) {
  const double L = 100e-9, r = 5e-9, rho = 4e-9;
  BallisticFilm bf(L, L, 10e-9);
  bf.drop({Vec3::Zero()}, {r}, 1e-9, 50e-9, 0);  // just right of the seam x = 0
  // Dropped just left of x = L: minimum-image distance rho.
  const double z = bf.drop({Vec3::Zero()}, {r}, L - (rho - 1e-9), 50e-9, 1);
  CHECK_NEAR(z, r + std::sqrt(4 * r * r - rho * rho), 1e-18);
  // Same in y.
  BallisticFilm by(L, L, 10e-9);
  by.drop({Vec3::Zero()}, {r}, 50e-9, L - 1e-9, 0);
  const double zy = by.drop({Vec3::Zero()}, {r}, 50e-9, rho - 1e-9, 1);
  CHECK_NEAR(zy, r + std::sqrt(4 * r * r - rho * rho), 1e-18);
}

TEST(film_has_no_overlaps_and_every_aggregate_rests_on_something) {
  AggregationParams ap;
  GeneratedSource src(ap, 4);
  DepositionParams dp;
  dp.box_x = dp.box_y = 300e-9;
  dp.target_aggregates = 120;
  dp.target_primaries = 0;
  DepositionSummary sum;
  Film f = deposit(std::ref(src), src.max_radius(), dp, 4, true, sum);
  CHECK(sum.aggregates == 120);
  CHECK(static_cast<long>(f.size()) == sum.primaries);
  const std::size_t n = f.size();
  std::vector<int> supported(120, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (f.position[i].z() - f.radius[i] <= 1e-15) supported[f.aggregate[i]] = 1;
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = minimum_image(f.position[i], f.position[j], f.box).norm();
      const double s = f.radius[i] + f.radius[j];
      CHECK(d >= (1 - 1e-6) * s);
      // Contact with an aggregate deposited earlier supports the later one.
      if (f.aggregate[i] != f.aggregate[j] && d <= (1 + 1e-9) * s)
        supported[std::max(f.aggregate[i], f.aggregate[j])] = 1;
    }
  }
  for (int k = 0; k < 120; ++k) CHECK(supported[k] == 1);
  CHECK(sum.porosity > 0.8 && sum.porosity < 1);
}

TEST(box_smaller_than_an_aggregate_is_rejected) {
  AggregationParams ap;
  GeneratedSource src(ap, 4);
  DepositionParams dp;
  dp.box_x = dp.box_y = 50e-9;
  DepositionSummary sum;
  CHECK_THROWS(deposit(std::ref(src), src.max_radius(), dp, 4, true, sum), UsageError);
  dp.box_x = -1;
  CHECK_THROWS(dp.validate(), UsageError);
}
