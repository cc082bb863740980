#include "filmdem/dem/adhesion_table.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace filmdem::dem {

void AdhesionTableParams::validate() const {
  if (!(class_width > 0)) throw std::invalid_argument("table: class_width must be > 0");
  if (points < 2) throw std::invalid_argument("table: points must be >= 2");
  if (!(s_max > s_min) || !(s_max > 0))
    throw std::invalid_argument("table: need s_min < 0 < s_max");
}

double AdhesionTable::direct(const ParticleSizes& sz, const CapillaryParams& cap,
                             const SolvationParams& solv, double d1, double d2, double r,
                             bool capillary, bool solvation) {
  double f = 0;
  const double c1 = sz.core_diameter(d1), c2 = sz.core_diameter(d2);
  if (capillary)
    f += capillary_force(cap, sz.water_radius(d1), sz.water_radius(d2), r,
                         cap.surface_tension(std::min(c1, c2)), sz.relative_humidity);
  if (solvation) f += solvation_force(solv, c1, c2, r);
  return f;
}

AdhesionTable::AdhesionTable(const ParticleSizes& sz, const CapillaryParams& cap,
                             const SolvationParams& solv, const AdhesionTableParams& p,
                             double d_min, double d_max, bool capillary, bool solvation)
    : points_(p.points),
      d_min_(d_min),
      d_max_(d_max),
      width_(p.class_width),
      s_min_(p.s_min),
      s_max_(p.s_max) {
  classes_ = std::max(1, static_cast<int>(std::ceil((d_max - d_min) / width_ + 1e-9)));
  if (d_max - d_min < 1e-15) classes_ = 1;
  // Put s = 0 (nominal contact) exactly on a table point, so that the net force there is exact.
  const double ds = (s_max_ - s_min_) / (points_ - 1);
  s_min_ = -std::round(-s_min_ / ds) * ds;
  s_max_ = s_min_ + (points_ - 1) * ds;
  inv_ds_ = 1 / ds;
  const int pairs = classes_ * (classes_ + 1) / 2;
  values_.assign(static_cast<std::size_t>(pairs) * points_, 0.0);
  contact_.assign(pairs, 0.0);
#pragma omp parallel for schedule(dynamic)
  for (int a = 0; a < classes_; ++a)
    for (int b = a; b < classes_; ++b) {
      const double da = class_diameter(a), db = class_diameter(b), dm = 0.5 * (da + db);
      const int k = pair_index(a, b);
      contact_[k] = direct(sz, cap, solv, da, db, dm, true, true);
      if (!capillary && !solvation) continue;
      for (int q = 0; q < points_; ++q) {
        const double s = s_min_ + q / inv_ds_;
        values_[static_cast<std::size_t>(k) * points_ + q] =
            q == points_ - 1 ? 0.0 : direct(sz, cap, solv, da, db, dm + s, capillary, solvation);
      }
    }
}

int AdhesionTable::classify(double d) const {
  return std::clamp(static_cast<int>((d - d_min_) / width_), 0, classes_ - 1);
}

}  // namespace filmdem::dem
