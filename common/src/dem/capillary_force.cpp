#include "filmdem/dem/capillary_force.hpp"

#include <cmath>

namespace filmdem::dem {

double capillary_force(const CapillaryParams& p, double r1, double r2, double r, double gamma,
                       double rh) {
  const double R = 2 * r1 * r2 / (r1 + r2), D = r - (r1 + r2);
  const double lambda = gamma * p.molar_volume / (8.314462618 * p.temperature);
  const double kappa = -std::log(rh) / lambda;  // required curvature 1/r_m - 1/l_m
  // f(b) = 1/r_m - 1/l_m - kappa; invalid where r_m <= 0 or l_m <= 0.
  auto f = [&](double b, bool& valid) {
    const double rm = (2 * R * (1 - std::cos(b)) + D) / (2 * std::cos(b));
    const double lm = R * std::sin(b) - rm * (1 - std::sin(b));
    valid = rm > 0 && lm > 0;
    return valid ? 1 / rm - 1 / lm - kappa : 0.0;
  };
  // Scan down from b = pi/2 (where f < 0) for the first sign change: the larger, stable root.
  const int steps = 600;
  const double top = 0.5 * M_PI - 1e-6, bottom = 1e-6;
  bool valid_hi;
  double b_hi = top, f_hi = f(b_hi, valid_hi);
  for (int k = 1; k <= steps; ++k) {
    const double b_lo = top - (top - bottom) * k / steps;
    bool valid_lo;
    const double f_lo = f(b_lo, valid_lo);
    if (valid_lo && valid_hi && (f_lo > 0) != (f_hi > 0)) {
      double lo = b_lo, hi = b_hi, flo = f_lo;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        bool v;
        const double fm = f(mid, v);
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
    b_hi = b_lo;
    f_hi = f_lo;
    valid_hi = valid_lo;
  }
  return 0.0;  // no meniscus: ruptured
}

}  // namespace filmdem::dem
