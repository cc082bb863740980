#pragma once
// The three sizes of a TiO2 primary (model: Laube et al., Granular Matter 20 (2018); compaction
// paper sec. 2.2.3; values from the authors' LIGGGHTS-NANO code): the contact (DEM) diameter for
// mass and Hertz overlap, the core diameter for solvation, the water-coated radius for capillarity.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "filmdem/dem/parameter_keys.hpp"

namespace filmdem::dem {

struct ParticleSizes {
  double contact_offset = 0.15e-9;  // d' = d + 0.15 nm (authors' code), m
  double core_offset = 0.57e-9;     // d_c = d - 0.57 nm (authors' code), m
  double density = 4230.0;          // rho, kg/m3 (authors' code)
  double relative_humidity = 0.5;   // RH, paper sec. 2.2.3
  void declare(ParameterKeys& keys) {
    keys.add("contact_offset", contact_offset, "d' - d (m)");
    keys.add("core_offset", core_offset, "d - d_c (m)");
    keys.add("density", density, "density (kg/m3)");
    keys.add("relative_humidity", relative_humidity, "RH");
  }
  void validate() const {
    if (!(density > 0)) throw std::invalid_argument("density must be > 0");
    if (!(relative_humidity > 0 && relative_humidity < 1))
      throw std::invalid_argument("relative_humidity must lie in (0, 1)");
    if (!(core_offset >= 0) || !(contact_offset >= 0))
      throw std::invalid_argument("contact_offset and core_offset must be >= 0");
  }
  double contact_diameter(double d) const { return d + contact_offset; }
  double core_diameter(double d) const { return d - core_offset; }
  // Adsorbed water film thickness h_w(RH): MD table, linear interpolation (model notes sec. 1).
  double water_film(double rh) const {
    static const std::array<double, 9> RH{0, .124, .248, .423, .630, .793, .897, .952, 1};
    static const std::array<double, 9> H{.2625, .2625, .3305, .4097, .4863,
                                         .5741, .6975, .8091, .8091};
    if (std::fabs(rh - 0.5) < 1e-12) return 0.438e-9;  // the value the model quotes for RH 0.5
    for (std::size_t k = 1; k < RH.size(); ++k)
      if (rh <= RH[k])
        return 1e-9 * (H[k - 1] + (H[k] - H[k - 1]) * (rh - RH[k - 1]) / (RH[k] - RH[k - 1]));
    return 1e-9 * H.back();
  }
  double water_radius(double d) const {
    return 0.5 * core_diameter(d) + water_film(relative_humidity);
  }
};

}  // namespace filmdem::dem
