#pragma once
// Damped oscillatory solvation force between the cores of two TiO2 primaries (Laube et al. 2018;
// model notes sec. 2): with core-surface distance D_c = r - (d_c1 + d_c2)/2,
//   F_solv = F0 cos(2 pi D_c / s) exp(-D_c / s),  F0 = (-11.0 - 2.4 R_c[nm]) nN,
//   R_c = d_c1 d_c2 / (d_c1 + d_c2), s = 0.21 nm; zero for D_c < s/4.
#include <cmath>
#include <stdexcept>

#include "filmdem/dem/parameter_keys.hpp"

namespace filmdem::dem {

struct SolvationParams {
  double period = 0.21e-9;           // s, m
  double amplitude_base = -11.0e-9;  // N
  double amplitude_slope = -2.4;     // N per m of R_c (i.e. -2.4 nN per nm)
  void declare(ParameterKeys& keys) { keys.add("period", period, "s (m)"); }
  void validate() const {
    if (!(period > 0)) throw std::invalid_argument("solvation: period must be > 0");
  }
};

inline double solvation_force(const SolvationParams& p, double core1, double core2, double r) {
  const double Dc = r - 0.5 * (core1 + core2);
  if (Dc < 0.25 * p.period) return 0.0;
  const double Rc = core1 * core2 / (core1 + core2);
  const double F0 = p.amplitude_base + p.amplitude_slope * Rc;
  return F0 * std::cos(2 * M_PI * Dc / p.period) * std::exp(-Dc / p.period);
}

}  // namespace filmdem::dem
