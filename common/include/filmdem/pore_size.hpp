#pragma once
// Geometric pore size distribution (Bhattacharya & Gubbins, Langmuir 22 (2006) 7726; Gelb &
// Gubbins, Langmuir 15 (1999) 305): for a point p of the pore space, the diameter of the largest
// sphere that contains p and overlaps no primary.
#include <cstdint>
#include <vector>

#include "filmdem/porosity.hpp"
#include "filmdem/results.hpp"
#include "filmdem/sphere_grid.hpp"

namespace filmdem {

struct PoreSphere {
  Vec3 centre = Vec3::Zero();  // absolute position (x, y may lie outside the box: periodic)
  double radius = 0;
};

// The largest empty sphere containing p. The primaries, the substrate plane z = 0 and the plane of
// the film top (z = grid.z_max()) bound the pores. The search: (1) spheres through p, tangent to a
// primary or plane, over 192 directions then refined by pattern search on the unit sphere (for a
// direction u the largest such sphere has the closed-form radius min_i (|d_i|^2 - r_i^2) /
// (2 (r_i + u.d_i)), d_i = x_i - p); (2) from the best of those and from p itself, a pattern-search
// ascent of the distance to the nearest surface that keeps p inside. The result is always a
// verified empty sphere containing p (a lower bound); tests bound its error against brute force.
PoreSphere largest_pore_sphere(const SphereGrid& grid, const Vec3& p);

struct PsdParams {
  double tolerance = 1e-3;  // stop when Q2 changes by less than this between checks (paper: 0.1%)
  long batch = 2000;        // pore points between checks
  long min_points = 10000, max_points = 2000000;
  double d_min = 1e-9;  // diameters below this are dropped from Q2 (the 1/D weight; see docs)
};

struct PsdResult {
  std::vector<double> diameters;  // sampled pore diameters, m (volume-weighted sample)
  long points = 0, solid_rejected = 0;
  double last_change = 0;
  int checks = 0;
};

// Samples pore points uniformly in the region (point k from stream (seed, 40, k); points inside a
// primary are skipped) in batches until the area-weighted cumulative Q2 changes by less than the
// tolerance (largest difference over 200 log-spaced diameters, 0.5 nm to the largest pore).
PsdResult pore_size_distribution(const SphereGrid& grid, const Region& region,
                                 const PsdParams& params, std::uint64_t seed, bool quiet);

// The weight of a sampled diameter D in a reported distribution: points are sampled uniformly in
// the pore space, so the sample is volume-weighted (Q3, weight 1); 1/D gives the area-weighted Q2
// the paper's Fig. 4 names, 1/D^3 the number-weighted Q0. The value is the power of 1/D.
enum class PoreWeight : int { volume = 0, area = 1, number = 3 };

// Quantile q of the weighted distribution, diameters below d_min (and zero ones) dropped.
double weighted_quantile(const std::vector<double>& diameters, PoreWeight weight, double d_min,
                         double q);
// The cumulative distribution on the given grid of diameters.
std::vector<double> weighted_cdf(const std::vector<double>& diameters, PoreWeight weight,
                                 double d_min, const std::vector<double>& grid);
// n diameters from lo to hi, evenly spaced in log D.
std::vector<double> log_grid(double lo, double hi, int n);

// The quantiles the paper's Fig. 4b draws (whiskers 2.5 and 97.5%, box 25 and 75%, median).
inline constexpr double psd_quantiles[] = {0.025, 0.25, 0.5, 0.75, 0.975};
inline constexpr const char* psd_quantile_names[] = {"d2.5", "d25", "d50", "d75", "d97.5"};

// What psd reports of a sample: the quantiles of Q2 (d2.5 ... d97.5) and of the volume-weighted
// distribution (d2.5_volume ... d97.5_volume), d_max, d50_number, and Q2, Q3, Q0 on a log grid of
// 200 diameters from 0.5 nm to 500 nm.
Results psd_results(const PsdResult& r, const PsdParams& p);

}  // namespace filmdem
