#pragma once
// Constant-torque rolling resistance (Laube et al. 2018; model notes sec. 2): while the contact
// spheres overlap, M_r,i = -tau_r A_c R* w_t / |w|, w = w_i - w_j, w_t its part normal to n;
// M_r,j = -M_r,i. A constant torque chatters about w = 0, so |w| is regularised as
// sqrt(|w|^2 + w_0^2): below w_0 the torque falls linearly to zero (documented choice).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "filmdem/dem/pair_term.hpp"

namespace filmdem::dem {

struct RollingParams {
  double rolling_strength = 0.25e9;  // tau_r, Pa (authors' code)
  double regularisation = 1e5;       // w_0, rad/s (assumed)
  void declare(ParameterKeys& keys) {
    keys.add("tau_r", rolling_strength, "tau_r (Pa)");
    keys.add("w0", regularisation, "regularisation (rad/s)");
  }
  void validate() const {
    if (!(rolling_strength >= 0) || !(regularisation > 0))
      throw std::invalid_argument("rolling: tau_r >= 0 and w_0 > 0 required");
  }
};

inline Eigen::Vector3d rolling_torque(const RollingParams& p, double area, double effective_radius,
                                      const Eigen::Vector3d& n, const Eigen::Vector3d& w) {
  const Eigen::Vector3d wt = w - w.dot(n) * n;
  const double scale = std::sqrt(w.squaredNorm() + p.regularisation * p.regularisation);
  return -(p.rolling_strength * area * effective_radius / scale) * wt;
}

struct RollingResistance {
  static constexpr EffectRow effects[] = {
      {"rolling", "constant-torque rolling resistance tau_r A_c R*"}};
  static constexpr PairReach reach = PairReach::contact;
  static constexpr bool uses_velocity = false, uses_spin = true, uses_area = true;
  using Params = RollingParams;
  FILMDEM_PAIR_INLINE static void evaluate(const Params& p, const PairSetup&, const PairGeometry& g,
                                           const PairKinematics& k, ContactHistory&,
                                           PairLoad& load) {
    const Eigen::Vector3d m = rolling_torque(p, g.area, g.reff, g.n, k.wrel);
    load.ti += m;
    load.tj -= m;
  }
};

}  // namespace filmdem::dem
