#pragma once
// F_cap + F_solv tabulated against the separation from nominal contact, s = r - (d_i + d_j)/2, per
// pair of radius classes, linearly interpolated (the authors used 450 points). Class width and
// table resolution are accuracy knobs (docs/accuracy.md).
#include <algorithm>
#include <vector>

#include "filmdem/dem/capillary_force.hpp"
#include "filmdem/dem/pair_term.hpp"
#include "filmdem/dem/solvation_force.hpp"
#include "filmdem/dem/tio2_particle.hpp"

namespace filmdem::dem {

struct AdhesionTableParams {
  double class_width = 0.5e-9;  // nominal-diameter class width, m (assumed default)
  int exact_classes = 32;       // films with at most this many distinct diameters: one class each
  int points = 450;             // table points (authors' code)
  double s_min = -1.0e-9;       // table start (overlap side); below it the first value holds
  double s_max = 1.5e-9;        // table end; beyond it no adhesion (every meniscus has ruptured)
  void declare(ParameterKeys& keys) {
    keys.add("class_width", class_width, "diameter class width (m)");
    keys.add("points", points, "table points");
    keys.add("exact_classes", exact_classes,
             "at most this many distinct diameters: one class each");
    keys.add("s_min", s_min, "table start, separation from nominal contact (m)");
    keys.add("s_max", s_max, "table end (m)");
  }
  void validate() const;
};

class AdhesionTable {
 public:
  // A film's size classes (the second constructor's): what a distributed run's rank 0 computes
  // from the whole film's diameters and sends to the others, which hold only some of them.
  struct Classes {
    double d_min = 0, d_max = 0;
    std::vector<double> distinct;  // exact classes: the distinct diameters, ascending
    std::vector<double> diameter;  // per class, the diameter its table is computed for
  };
  static Classes classes_of(const AdhesionTableParams& p, const std::vector<double>& diameters);
  // Tables for diameters in [d_min, d_max]; `capillary`/`solvation` choose the terms applied.
  // contact_force() always holds the full F_cap + F_solv at s = 0 (it sets the Hertz stiffness).
  // Classes of width class_width from d_min, each computed for its centre.
  AdhesionTable(const ParticleSizes& sizes, const CapillaryParams& cap, const SolvationParams& solv,
                const AdhesionTableParams& p, double d_min, double d_max, bool capillary,
                bool solvation);
  // Classes for a film's diameters, each computed for its members: one class per distinct diameter
  // when there are at most exact_classes of them (exact), else classes of width class_width, each
  // at the mean diameter of its members.
  AdhesionTable(const ParticleSizes& sizes, const CapillaryParams& cap, const SolvationParams& solv,
                const AdhesionTableParams& p, const std::vector<double>& diameters, bool capillary,
                bool solvation)
      : AdhesionTable(sizes, cap, solv, p, classes_of(p, diameters), capillary, solvation) {}
  AdhesionTable(const ParticleSizes& sizes, const CapillaryParams& cap, const SolvationParams& solv,
                const AdhesionTableParams& p, const Classes& classes, bool capillary,
                bool solvation);
  int classify(double d) const;
  int pair_index(int a, int b) const {
    if (a > b) std::swap(a, b);
    return a * classes_ - a * (a - 1) / 2 + (b - a);
  }
  double force(int pair, double s) const {
    double u = (s - s_min_) * inv_ds_;
    if (u >= points_ - 1) return 0.0;
    if (u < 0) u = 0;
    const int k = static_cast<int>(u);
    const double t = u - k;
    const double* row = &values_[static_cast<std::size_t>(pair) * points_];
    return row[k] + t * (row[k + 1] - row[k]);
  }
  double contact_force(int pair) const { return contact_[pair]; }
  // The table as the pair lanes read it (pair_lanes.hpp: force()'s arithmetic in vector lanes).
  struct Lookup {
    const double* values;
    double s_min, inv_ds;
    int points;
  };
  Lookup lookup() const { return {values_.data(), s_min_, inv_ds_, points_}; }
  double reach() const { return s_max_; }  // largest separation with a force
  int classes() const { return classes_; }
  // The diameter a class's table is computed for.
  double class_diameter(int c) const { return diameter_[c]; }
  bool exact() const { return !distinct_.empty(); }
  // Direct evaluation (no table) for the pair of diameters, for tests and table checks.
  static double direct(const ParticleSizes& sizes, const CapillaryParams& cap,
                       const SolvationParams& solv, double d1, double d2, double r, bool capillary,
                       bool solvation);

 private:
  // The class of diameter d among `classes` of `width` from d_min (the classes not exact).
  static int width_class(double d, double d_min, double width, int classes) {
    return std::clamp(static_cast<int>((d - d_min) / width), 0, classes - 1);
  }
  void tabulate(const ParticleSizes& sizes, const CapillaryParams& cap, const SolvationParams& solv,
                bool capillary, bool solvation);
  int classes_ = 1, points_ = 2;
  double d_min_ = 0, d_max_ = 0, width_ = 1, s_min_ = 0, s_max_ = 0, inv_ds_ = 1;
  std::vector<double> diameter_;  // per class
  std::vector<double> distinct_;  // exact classes: the film's distinct diameters, ascending
  std::vector<double> values_, contact_;
};

// The pair term: the table's F_cap + F_solv at the pair's separation, for pairs within the list's
// cut-off (the table holds the laws the scene names; its parameters are the scene's [capillary],
// [solvation] and [table] sections, read when the engine builds it).
struct TabulatedAdhesion {
  static constexpr EffectRow effects[] = {
      {"capillary", "Kelvin-meniscus capillary attraction of the adsorbed water (tabulated)"},
      {"solvation", "damped oscillatory solvation force between the particle cores (tabulated)"}};
  static constexpr PairReach reach = PairReach::range;
  static constexpr bool uses_velocity = false, uses_spin = false, uses_area = false;
  using Params = NoParameters;
  FILMDEM_PAIR_INLINE static void evaluate(const Params&, const PairSetup& setup,
                                           const PairGeometry& g, const PairKinematics&,
                                           ContactHistory&, PairLoad& load) {
    load.fn += setup.table->force(g.pair, g.gap);
  }
};

}  // namespace filmdem::dem
