// porosity and psd against lattices, the Boolean model and a brute-force pore search.
#include <omp.h>

#include <cmath>

#include "check.hpp"
#include "filmdem/error.hpp"
#include "filmdem/pore_size.hpp"
#include "filmdem/porosity.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;

namespace {
// Touching spheres of diameter d on a lattice: cubic cells of edge a, `basis` in cell units,
// nc x nc cells laterally (periodic), nz cells high.
Film lattice(const std::vector<Vec3>& basis, double a, double d, int nc, int nz) {
  Film f;
  f.box.edges = Vec3(nc * a, nc * a, nz * a);
  f.box.periodic = {true, true, false};
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < nc; ++j)
      for (int k = 0; k < nz; ++k)
        for (const Vec3& b : basis) {
          f.position.push_back((Vec3(i, j, k) + b) * a + Vec3(0, 0, d));
          f.radius.push_back(0.5 * d);
          f.aggregate.push_back(static_cast<std::int64_t>(f.aggregate.size()));
          f.id.push_back(static_cast<std::int64_t>(f.id.size()));
        }
  return f;
}

const double d = 10e-9;
const std::vector<Vec3> sc{{0, 0, 0}};
const std::vector<Vec3> bcc{{0, 0, 0}, {0.5, 0.5, 0.5}};
const std::vector<Vec3> fcc{{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
}  // namespace

TEST(lattice_porosities_match_the_packing_fractions) {
  struct Case {
    const std::vector<Vec3>* basis;
    double a, expected;
  } cases[] = {{&sc, d, 1 - M_PI / 6},
               {&bcc, 2 * d / std::sqrt(3.0), 1 - M_PI * std::sqrt(3.0) / 8},
               {&fcc, std::sqrt(2.0) * d, 1 - M_PI / (3 * std::sqrt(2.0))}};
  for (const auto& c : cases) {
    const Film f = lattice(*c.basis, c.a, d, 6, 10);
    const SphereGrid g(f);
    // A whole number of cells in the middle of the stack: the porosity of the infinite lattice.
    const Region r{d + 3 * c.a, d + 7 * c.a};
    const auto est = monte_carlo_porosity(g, r, 400000, 0, 0, 3);
    CHECK_NEAR(est.porosity, c.expected, 4 * est.standard_error);
    CHECK(est.standard_error < 1e-3);
  }
}

TEST(lattice_largest_pores_are_the_analytic_holes) {
  // Simple cubic: the cube centre, diameter (sqrt 3 - 1) d.
  {
    const Film f = lattice(sc, d, d, 6, 8);
    const SphereGrid g(f);
    const Vec3 centre = Vec3(3.5, 3.5, 4.5) * d + Vec3(0, 0, d);
    CHECK_REL(2 * largest_pore_sphere(g, centre).radius, (std::sqrt(3.0) - 1) * d, 1e-6);
    // Any point of that hole gets the hole (it is the largest empty sphere there).
    const Vec3 off = centre + Vec3(0.1, -0.05, 0.08) * d;
    CHECK_REL(2 * largest_pore_sphere(g, off).radius, (std::sqrt(3.0) - 1) * d, 1e-4);
  }
  // Face-centred cubic: the octahedral hole at the cell centre, diameter (sqrt 2 - 1) d.
  {
    const double a = std::sqrt(2.0) * d;
    const Film f = lattice(fcc, a, d, 5, 8);
    const SphereGrid g(f);
    const Vec3 centre = Vec3(2.5, 2.5, 4.5) * a + Vec3(0, 0, d);
    CHECK_REL(2 * largest_pore_sphere(g, centre).radius, (std::sqrt(2.0) - 1) * d, 1e-6);
    // Over random pore points of the lattice interior no pore is larger than the octahedral hole.
    PsdParams pp;
    pp.min_points = pp.max_points = 3000;
    const auto r = pore_size_distribution(g, {d + 3 * a, d + 5 * a}, pp, 1, true);
    double dmax = 0;
    for (double x : r.diameters) dmax = std::max(dmax, x);
    CHECK(dmax <= (std::sqrt(2.0) - 1) * d * (1 + 1e-6));
    CHECK(dmax >= (std::sqrt(2.0) - 1) * d * 0.99);
  }
}

TEST(boolean_model_porosity_is_exp_minus_density_times_volume) {
  // Overlapping spheres at random: the chance a point escapes all is exp(-n 4/3 pi R^3).
  const double L = 200e-9, H = 200e-9, R = 6e-9;
  const int count = 2000;
  Film f;
  f.box.edges = Vec3(L, L, H + 2 * R);
  f.box.periodic = {true, true, false};
  CounterRng rng(77, 0, 0);
  for (int i = 0; i < count; ++i) {
    f.position.emplace_back(rng.uniform() * L, rng.uniform() * L, rng.uniform() * (H + 2 * R));
    f.radius.push_back(R);
    f.aggregate.push_back(i);
    f.id.push_back(i);
  }
  const double n = count / (L * L * (H + 2 * R));
  const SphereGrid g(f);
  // Away from the z ends, where every point sees the full density.
  const auto est = monte_carlo_porosity(g, {2 * R, H}, 1000000, 0, 0, 5);
  CHECK_NEAR(est.porosity, std::exp(-n * 4.0 / 3.0 * M_PI * R * R * R), 4 * est.standard_error);
}

TEST(porosity_does_not_depend_on_the_thread_count) {
  const Film f = lattice(bcc, 2 * d / std::sqrt(3.0), d, 4, 6);
  const SphereGrid g(f);
  omp_set_num_threads(1);
  const auto a = monte_carlo_porosity(g, {2 * d, 5 * d}, 0, 1e-3, 1 << 24, 9);
  omp_set_num_threads(2);
  const auto b = monte_carlo_porosity(g, {2 * d, 5 * d}, 0, 1e-3, 1 << 24, 9);
  CHECK(a.porosity == b.porosity && a.samples == b.samples);
}

namespace {
// Test-only brute force: the largest empty sphere containing p, by (1) spheres through p along
// 20,000 directions and (2) a grid of centres of spacing h inside the pore, both against every
// primary and the two planes.
double brute_force_diameter(const Film& f, const Box& box, double zlo, double zhi, const Vec3& p) {
  auto dist = [&](const Vec3& c) {
    double m = std::min(c.z() - zlo, zhi - c.z());
    for (std::size_t i = 0; i < f.size(); ++i) {
      Vec3 dd = c - f.position[i];
      for (int k = 0; k < 2; ++k) dd[k] -= box.edges[k] * std::round(dd[k] / box.edges[k]);
      m = std::min(m, dd.norm() - f.radius[i]);
    }
    return m;
  };
  double best = 0;
  Vec3 anchored_c = p;
  const int nd = 20000;
  for (int k = 0; k < nd; ++k) {
    const double z = 1 - (2 * k + 1.0) / nd, s = std::sqrt(1 - z * z),
                 phi = k * M_PI * (3 - std::sqrt(5.0));
    const Vec3 u(s * std::cos(phi), s * std::sin(phi), z);
    // Bisection on t for the largest sphere B(p + t u, t) that is empty.
    double lo = 0, hi = 60e-9;
    for (int it = 0; it < 40; ++it) {
      const double t = 0.5 * (lo + hi);
      (dist(p + t * u) >= t ? lo : hi) = t;
    }
    if (lo > best) {
      best = lo;
      anchored_c = p + lo * u;
    }
  }
  // Then centres on a grid of 0.25 nm, and a 0.01 nm grid around the best one.
  const double h = 0.25e-9, span = 2 * best + 2e-9;
  Vec3 best_c = p;
  for (double x = -span; x <= span; x += h)
    for (double y = -span; y <= span; y += h)
      for (double z = -span; z <= span; z += h) {
        const Vec3 c = p + Vec3(x, y, z);
        const double r = dist(c);
        if (r > best && (c - p).norm() <= r) {
          best = r;
          best_c = c;
        }
      }
  for (const Vec3& around : {best_c, anchored_c})
    for (double x = -2 * h; x <= 2 * h; x += 0.02e-9)
      for (double y = -2 * h; y <= 2 * h; y += 0.02e-9)
        for (double z = -2 * h; z <= 2 * h; z += 0.02e-9) {
          const Vec3 c = around + Vec3(x, y, z);
          const double r = dist(c);
          if (r > best && (c - p).norm() <= r) {
            best = r;
            best_c = c;
          }
        }
  return 2 * best;
}
}  // namespace

TEST(psd_agrees_with_a_brute_force_search_on_a_random_packing) {
  // Non-overlapping random spheres of mixed radii (random sequential addition).
  const double L = 50e-9;
  Film f;
  f.box.edges = Vec3(L, L, L);
  f.box.periodic = {true, true, false};
  CounterRng rng(13, 0, 0);
  for (int tries = 0; tries < 20000 && f.size() < 60; ++tries) {
    const double r = rng.uniform(2.5e-9, 6e-9);
    const Vec3 c(rng.uniform() * L, rng.uniform() * L, r + rng.uniform() * (L - 2 * r));
    bool ok = true;
    for (std::size_t i = 0; i < f.size() && ok; ++i) {
      Vec3 dd = c - f.position[i];
      for (int k = 0; k < 2; ++k) dd[k] -= L * std::round(dd[k] / L);
      ok = dd.norm() >= r + f.radius[i];
    }
    if (!ok) continue;
    f.position.push_back(c);
    f.radius.push_back(r);
    f.aggregate.push_back(static_cast<std::int64_t>(f.size()));
    f.id.push_back(static_cast<std::int64_t>(f.size()));
  }
  const SphereGrid g(f);
  int checked = 0, close = 0;
  for (std::uint64_t k = 0; checked < 12; ++k) {
    CounterRng pr(21, 0, k);
    const Vec3 p(pr.uniform() * L, pr.uniform() * L,
                 g.z_min() + pr.uniform() * (g.z_max() - g.z_min()));
    if (g.inside(p)) continue;
    ++checked;
    const PoreSphere s = largest_pore_sphere(g, p);
    // The answer is a real empty sphere containing p.
    CHECK((s.centre - p).norm() <= s.radius * (1 + 1e-9));
    for (std::size_t i = 0; i < f.size(); ++i) {
      Vec3 dd = s.centre - f.position[i];
      for (int q = 0; q < 2; ++q) dd[q] -= L * std::round(dd[q] / L);
      CHECK(dd.norm() >= f.radius[i] + s.radius - 1e-15);
    }
    const double bf = brute_force_diameter(f, f.box, g.z_min(), g.z_max(), p);
    // Never worse than the exhaustive search; above it only by the search's grid resolution.
    CHECK(2 * s.radius >= bf * (1 - 1e-3));
    std::printf("  psd %.4f nm brute force %.4f nm\n", 2e9 * s.radius, 1e9 * bf);
    CHECK(2 * s.radius <= bf + 2 * 0.25e-9 * std::sqrt(3.0));
    if (std::fabs(2 * s.radius - bf) <= 0.005 * bf) ++close;
  }
  CHECK(close >= 10);
}

TEST(bulk_region_excludes_the_thin_surface_layers) {
  // A dense slab (simple cubic, 20 layers) under a sparse top layer: the bulk is the dense part.
  Film f = lattice(sc, d, d, 6, 20);
  for (int i = 0; i < 6; ++i) {  // a sparse cap two layers high
    f.position.emplace_back(i * d, 0.5 * d, 21.5 * d);
    f.radius.push_back(0.5 * d);
    f.aggregate.push_back(9999 + i);
    f.id.push_back(9999 + i);
  }
  const auto prof = solid_fraction_profile(f, 2e-9);
  const Region r = bulk_region(prof, 0.1, 10e-9);
  CHECK(r.zmin < 2 * d);  // the lattice starts at z = 0.5 d
  CHECK(r.zmax > 19 * d);
  CHECK(r.zmax < 21 * d);
}

namespace {
// A synthetic profile: solid fraction 0 below z = 0, rising linearly to `plateau` at `a`, flat with
// a +-3% ripple of period 9 nm (the layering of primaries) to `b`, falling linearly to 0 at `c`.
SolidProfile synthetic_profile(double bin, double plateau, double a, double b, double c) {
  SolidProfile p;
  p.bin_width = bin;
  for (double z = 0.5 * bin; z < c + 20e-9; z += bin) {
    double v = z < a ? plateau * z / a : z < b ? plateau : z < c ? plateau * (c - z) / (c - b) : 0;
    if (z >= a && z < b) v *= 1 + 0.03 * std::sin(2 * M_PI * z / 9e-9);
    p.z.push_back(z);
    p.solid_fraction.push_back(v);
  }
  return p;
}
}  // namespace

TEST(bulk_rule_finds_a_known_flat_part_whatever_the_bin_width) {
  // Flat from 40 to 400 nm, a ramp below it (the substrate layer) and a slow one above it to
  // 600 nm (a rough top). Within 10% of the plateau: from 36 nm (0.9 of the way up the first ramp)
  // to 420 nm (0.1 of the way down the second); the rule moves both ends in by half the smoothing
  // length (10 nm): [46, 410] nm, to a bin or two.
  for (double bin : {0.5e-9, 1e-9, 2e-9, 5e-9}) {
    const Region r = bulk_region(synthetic_profile(bin, 0.2, 40e-9, 400e-9, 600e-9), 0.1, 20e-9);
    CHECK_NEAR(r.zmin, 46e-9, 2 * bin + 0.5e-9);
    CHECK_NEAR(r.zmax, 410e-9, 2 * bin + 0.5e-9);
  }
  // The ends do not depend on the bin width beyond a bin or two.
  const Region fine =
      bulk_region(synthetic_profile(0.5e-9, 0.2, 40e-9, 400e-9, 600e-9), 0.1, 20e-9);
  const Region coarse =
      bulk_region(synthetic_profile(5e-9, 0.2, 40e-9, 400e-9, 600e-9), 0.1, 20e-9);
  CHECK(std::fabs(fine.zmin - coarse.zmin) <= 10e-9);
  CHECK(std::fabs(fine.zmax - coarse.zmax) <= 10e-9);
}

TEST(bulk_rule_refuses_a_film_without_a_flat_part) {
  // Ramps up and straight down again: no bulk, a clear refusal naming the thickness found.
  bool refused = false;
  try {
    bulk_region(synthetic_profile(1e-9, 0.2, 50e-9, 60e-9, 110e-9), 0.1, 20e-9);
  } catch (const filmdem::DataError& e) {
    refused = std::string(e.what()).find("no bulk region") != std::string::npos;
  }
  CHECK(refused);
}
