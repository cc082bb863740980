#include "filmdem/dem/capillary_force.hpp"

#include <cmath>

namespace filmdem::dem {

namespace {

// The scan's grid of half filling angles, from just below pi/2 down to just above 0, with each
// angle's cosine and sine: the same for every call, so computed once (a table of 465 class pairs
// x 450 points called capillary_force some 200,000 times, each scanning up to 601 angles: the
// scan's sines and cosines were half of the adhesion table's setup).
constexpr int scan_steps = 600;
constexpr double scan_top = 0.5 * M_PI - 1e-6, scan_bottom = 1e-6;
struct ScanGrid {
  double b[scan_steps + 1], cos_b[scan_steps + 1], sin_b[scan_steps + 1];
};
const ScanGrid& scan_grid() {
  static const ScanGrid grid = [] {
    ScanGrid g;
    for (int k = 0; k <= scan_steps; ++k) {
      g.b[k] = scan_top - (scan_top - scan_bottom) * k / scan_steps;  // exactly scan_top at k = 0
      g.cos_b[k] = std::cos(g.b[k]);
      g.sin_b[k] = std::sin(g.b[k]);
    }
    return g;
  }();
  return grid;
}

}  // namespace

double capillary_force(const CapillaryParams& p, double r1, double r2, double r, double gamma,
                       double rh) {
  const double R = 2 * r1 * r2 / (r1 + r2), D = r - (r1 + r2);
  const double lambda = gamma * p.molar_volume / (8.314462618 * p.temperature);
  const double kappa = -std::log(rh) / lambda;  // required curvature 1/r_m - 1/l_m
  // f(b) = 1/r_m - 1/l_m - kappa from cos b and sin b; invalid where r_m <= 0 or l_m <= 0.
  auto f = [&](double cos_b, double sin_b, bool& valid) {
    const double rm = (2 * R * (1 - cos_b) + D) / (2 * cos_b);
    const double lm = R * sin_b - rm * (1 - sin_b);
    valid = rm > 0 && lm > 0;
    return valid ? 1 / rm - 1 / lm - kappa : 0.0;
  };
  // Scan down from b = pi/2 (where f < 0) for the first sign change: the larger, stable root.
  const ScanGrid& grid = scan_grid();
  bool valid_hi;
  double f_hi = f(grid.cos_b[0], grid.sin_b[0], valid_hi);
  for (int k = 1; k <= scan_steps; ++k) {
    bool valid_lo;
    const double f_lo = f(grid.cos_b[k], grid.sin_b[k], valid_lo);
    if (valid_lo && valid_hi && (f_lo > 0) != (f_hi > 0)) {
      double lo = grid.b[k], hi = grid.b[k - 1], flo = f_lo;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;  // adjacent: the remaining halvings change nothing
        bool v;
        const double fm = f(std::cos(mid), std::sin(mid), v);
        if ((fm > 0) == (flo > 0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      const double b = 0.5 * (lo + hi);
      const double rm = (2 * R * (1 - std::cos(b)) + D) / (2 * std::cos(b));
      const double lm = R * std::sin(b) - rm * (1 - std::sin(b));
      return -M_PI * gamma * R * std::sin(b) *
             (2 * std::sin(b) + R * std::sin(b) * (1 / rm - 1 / lm));
    }
    f_hi = f_lo;
    valid_hi = valid_lo;
  }
  return 0.0;  // no meniscus: ruptured
}

}  // namespace filmdem::dem
