#pragma once
// Capillary force of a Kelvin-equilibrium circular meniscus between two water-coated spheres,
// contact angle 0, no hysteresis (Laube et al. 2018; model notes sec. 2). With water radii r1, r2,
// R = 2 r1 r2 / (r1 + r2), surface separation D = r - (r1 + r2) and half filling angle b:
//   r_m = (2 R (1 - cos b) + D) / (2 cos b),  l_m = R sin b - r_m (1 - sin b),
//   Kelvin: 1/r_m - 1/l_m = -ln(RH) / lambda_K,  lambda_K = gamma V_m / (R_g T),
//   F_cap = -pi gamma R sin b [2 sin b + R sin b (1/r_m - 1/l_m)]  (negative: attractive).
// No solution (or l_m < 0): the meniscus has ruptured and F_cap = 0. Of two solutions the stable
// one, the larger b, is taken. Solving is too slow per step: the pair loop uses AdhesionTable.
#include <stdexcept>

#include "filmdem/dem/parameter_keys.hpp"

namespace filmdem::dem {

struct CapillaryParams {
  double molar_volume = 1.8048e-5;  // V_m of water, m3/mol (model notes)
  double temperature = 300.0;       // T, K (model notes)
  double gamma_override = 0.0;      // > 0: surface tension for every pair, N/m (user-supplied)
  void declare(ParameterKeys& keys) {
    keys.add("gamma", gamma_override, "surface tension (N/m); 0: by size class (RH 0.5)");
  }
  void validate(double relative_humidity) const {
    if (!(molar_volume > 0) || !(temperature > 0))
      throw std::invalid_argument("capillary: molar_volume and temperature must be > 0");
    if (gamma_override < 0) throw std::invalid_argument("capillary: gamma must be >= 0");
    if (std::abs(relative_humidity - 0.5) > 1e-12 && gamma_override <= 0)
      throw std::invalid_argument(
          "capillary: surface tensions are known for RH 0.5 only; give capillary.gamma for other "
          "RH");
  }
  // Surface tension (N/m) by the smaller core diameter (authors' code, MD values scaled to water).
  double surface_tension(double smaller_core_diameter) const {
    if (gamma_override > 0) return gamma_override;
    const double dc = smaller_core_diameter * 1e9;
    return dc < 5 ? 0.133 : dc < 7 ? 0.110 : dc < 9 ? 0.108 : 0.091;
  }
};

// F_cap (N, negative = attractive) for water radii r1, r2 at centre distance r.
double capillary_force(const CapillaryParams& p, double r1, double r2, double r, double gamma,
                       double relative_humidity);

}  // namespace filmdem::dem
