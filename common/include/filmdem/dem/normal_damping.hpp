#pragma once
// Viscous damping by the adsorbed water in the contact (Laube et al. 2018; model notes sec. 2):
// while the contact spheres overlap, F = -g_n (2 R*)^2 v_n, v_n = (v_i - v_j).n (positive: apart).
#include <stdexcept>

#include "filmdem/dem/pair_term.hpp"

namespace filmdem::dem {

struct NormalDampingParams {
  double coefficient = 5e6;  // g_n, N s/m3 (authors' code)
  void declare(ParameterKeys& keys) { keys.add("g_n", coefficient, "g_n (N s/m3)"); }
  void validate() const {
    if (coefficient < 0) throw std::invalid_argument("damping: g_n must be >= 0");
  }
};

inline double normal_damping_force(const NormalDampingParams& p, double effective_radius,
                                   double normal_velocity) {
  const double d = 2 * effective_radius;
  return -p.coefficient * d * d * normal_velocity;
}

struct NormalDamping {
  static constexpr EffectRow effects[] = {
      {"damping", "viscous normal damping by the water in the contact, -g_n (2R*)^2 v_n"}};
  static constexpr PairReach reach = PairReach::contact;
  static constexpr bool uses_velocity = true, uses_spin = false, uses_area = false;
  using Params = NormalDampingParams;
  FILMDEM_PAIR_INLINE static void evaluate(const Params& p, const PairSetup&, const PairGeometry& g,
                                           const PairKinematics& k, ContactHistory&,
                                           PairLoad& load) {
    load.fn += normal_damping_force(p, g.reff, k.vn);
  }
};

}  // namespace filmdem::dem
