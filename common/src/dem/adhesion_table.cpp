#include "filmdem/dem/adhesion_table.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace filmdem::dem {

void AdhesionTableParams::validate() const {
  if (!(class_width > 0)) throw std::invalid_argument("table: class_width must be > 0");
  if (points < 2) throw std::invalid_argument("table: points must be >= 2");
  if (exact_classes < 0 || exact_classes > 256)
    throw std::invalid_argument("table: exact_classes must lie in [0, 256]");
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
    : points_(p.points), d_min_(d_min), d_max_(d_max), width_(p.class_width) {
  classes_ = std::max(1, static_cast<int>(std::ceil((d_max - d_min) / width_ + 1e-9)));
  if (d_max - d_min < 1e-15) classes_ = 1;
  diameter_.resize(classes_);
  for (int c = 0; c < classes_; ++c)  // the centre, kept within [d_min, d_max]
    diameter_[c] = std::clamp(d_min_ + (c + 0.5) * width_, d_min_, std::max(d_min_, d_max_));
  s_min_ = p.s_min;
  s_max_ = p.s_max;
  tabulate(sz, cap, solv, capillary, solvation);
}

AdhesionTable::Classes AdhesionTable::classes_of(const AdhesionTableParams& p,
                                                 const std::vector<double>& diameters) {
  if (diameters.empty()) throw std::invalid_argument("adhesion table: no diameters");
  std::vector<double> d = diameters;
  std::sort(d.begin(), d.end());
  Classes c;
  c.d_min = d.front();
  c.d_max = d.back();
  // Diameters within 1e-9 of each other (relative) count as one: text files round.
  std::vector<double> distinct;
  for (double x : d)
    if (distinct.empty() || x - distinct.back() > 1e-9 * x) distinct.push_back(x);
  if (static_cast<int>(distinct.size()) <= p.exact_classes) {
    c.distinct = distinct;
    c.diameter = distinct;
    return c;
  }
  const double width = p.class_width;
  const int classes = std::max(1, static_cast<int>(std::ceil((c.d_max - c.d_min) / width + 1e-9)));
  std::vector<double> sum(classes, 0.0);
  std::vector<long> count(classes, 0);
  for (double x : d) {
    const int k = width_class(x, c.d_min, width, classes);
    sum[k] += x;
    ++count[k];
  }
  c.diameter.resize(classes);
  for (int k = 0; k < classes; ++k)
    c.diameter[k] = count[k] > 0 ? sum[k] / static_cast<double>(count[k])
                                 : std::min(c.d_min + (k + 0.5) * width, c.d_max);
  return c;
}

AdhesionTable::AdhesionTable(const ParticleSizes& sz, const CapillaryParams& cap,
                             const SolvationParams& solv, const AdhesionTableParams& p,
                             const Classes& c, bool capillary, bool solvation)
    : points_(p.points),
      d_min_(c.d_min),
      d_max_(c.d_max),
      width_(p.class_width),
      diameter_(c.diameter),
      distinct_(c.distinct) {
  if (c.diameter.empty()) throw std::invalid_argument("adhesion table: no classes");
  classes_ = static_cast<int>(c.diameter.size());
  s_min_ = p.s_min;
  s_max_ = p.s_max;
  tabulate(sz, cap, solv, capillary, solvation);
}

void AdhesionTable::tabulate(const ParticleSizes& sz, const CapillaryParams& cap,
                             const SolvationParams& solv, bool capillary, bool solvation) {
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
  if (!distinct_.empty()) {  // the nearest distinct diameter
    const auto it = std::lower_bound(distinct_.begin(), distinct_.end(), d);
    if (it == distinct_.begin()) return 0;
    if (it == distinct_.end()) return classes_ - 1;
    const auto c = static_cast<int>(it - distinct_.begin());
    return (d - distinct_[c - 1] <= distinct_[c] - d) ? c - 1 : c;
  }
  return width_class(d, d_min_, width_, classes_);
}

}  // namespace filmdem::dem
