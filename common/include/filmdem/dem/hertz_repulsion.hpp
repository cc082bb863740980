#pragma once
// Hertz repulsion between contact spheres, its stiffness set per pair so that the net non-bonded
// force vanishes at nominal contact (Laube et al. 2018; model notes sec. 2):
//   delta = (d'_i + d'_j)/2 - r > 0,  F = k_n sqrt(R* delta) delta,
//   k_n = -F_nb(d_m) / (sqrt(R*) delta_0^1.5),  delta_0 = d' - d = 0.15 nm,
// where F_nb(d_m) = F_cap + F_solv at the nominal contact distance. The stiffness comes from the
// adhesion model even when a scene switches the adhesive forces off (as the authors' example does).
#include <cmath>
#include <stdexcept>

#include "filmdem/dem/pair_term.hpp"

namespace filmdem::dem {

struct HertzParams {
  double stiffness_scale = 1.0;  // multiplies k_n (1: the model; other values for studies)
  void declare(ParameterKeys& keys) {
    keys.add("stiffness_scale", stiffness_scale, "multiplies k_n");
  }
  void validate() const {
    if (!(stiffness_scale > 0)) throw std::invalid_argument("hertz: stiffness_scale must be > 0");
  }
};

// Stiffness from the adhesion force at nominal contact (N, negative = attractive).
inline double hertz_stiffness(double adhesion_at_contact, double effective_radius, double delta0) {
  return -adhesion_at_contact / (std::sqrt(effective_radius) * delta0 * std::sqrt(delta0));
}

// The pair's constant C = k_n sqrt(R*) with the stiffness scale applied: the engine keeps one per
// pair of size classes and evaluates F = C delta^1.5 (hertz_force_from_constant).
inline double hertz_constant(const HertzParams& p, double adhesion_at_contact, double delta0) {
  return -p.stiffness_scale * adhesion_at_contact / (delta0 * std::sqrt(delta0));
}
inline double hertz_force_from_constant(double constant, double overlap) {
  return constant * overlap * std::sqrt(overlap);
}

// Repulsive force magnitude (N) and energy (J) for overlap delta > 0.
inline double hertz_force(double k_n, double effective_radius, double overlap) {
  return k_n * std::sqrt(effective_radius * overlap) * overlap;
}
inline double hertz_energy(double k_n, double effective_radius, double overlap) {
  return 0.4 * k_n * std::sqrt(effective_radius) * overlap * overlap * std::sqrt(overlap);
}

// The pair term: F = C delta^1.5 with the engine's C per pair of size classes.
struct HertzRepulsion {
  static constexpr EffectRow effects[] = {
      {"hertz",
       "Hertz repulsion of overlapping contact spheres, stiffness fitted to zero net force at "
       "contact"}};
  static constexpr PairReach reach = PairReach::contact;
  static constexpr bool uses_velocity = false, uses_spin = false, uses_area = false;
  using Params = HertzParams;
  FILMDEM_PAIR_INLINE static void evaluate(const Params&, const PairSetup& setup,
                                           const PairGeometry& g, const PairKinematics&,
                                           ContactHistory&, PairLoad& load) {
    load.fn += hertz_force_from_constant(setup.hertz_constant[g.pair], g.overlap);
  }
};

}  // namespace filmdem::dem
