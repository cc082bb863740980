#pragma once
// Stick-slip sliding friction (Laube et al. 2018; model notes sec. 2). While the contact spheres
// overlap: contact circle a^2 = R'_i^2 - ((R'_i^2 - R'_j^2 + r^2) / (2 r))^2, A_c = pi a^2,
// limit F_max = tau_s A_c, spring k_t = F_max / slip_length. The slip xi accumulates v_t dt in the
// tangent plane; F_t = -k_t xi, and when |F_t| exceeds F_max the limit force acts this step and xi
// resets to zero, which gives a sawtooth of period slip_length in steady sliding.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>

#include "filmdem/dem/pair_term.hpp"

namespace filmdem::dem {

struct SlidingParams {
  double shear_strength = 0.65e9;  // tau_s, Pa (authors' code)
  double slip_length = 0.5e-9;     // xi at which F_max is reached, m (authors' code)
  // Lever arms R' - shift delta: 0 ours (R'), 0.5 the contact point of the authors' code
  // (authors.conventions contact_point_arms).
  double lever_arm_shift = 0.0;
  void declare(ParameterKeys& keys) {
    keys.add("tau_s", shear_strength, "tau_s (Pa)");
    keys.add("slip_length", slip_length, "slip at F_max (m)");
  }
  void validate() const {
    if (!(shear_strength >= 0) || !(slip_length > 0))
      throw std::invalid_argument("sliding: tau_s >= 0 and slip length > 0 required");
  }
};

// Area of the circle where the two contact spheres intersect (0 when they do not).
inline double contact_area(double Ri, double Rj, double r) {
  const double x = (Ri * Ri - Rj * Rj + r * r) / (2 * r);
  const double a2 = Ri * Ri - x * x;
  return a2 > 0 ? M_PI * a2 : 0.0;
}

// History: the slip vector. Updates it with this step's tangential velocity and returns F_t on i.
inline Eigen::Vector3d sliding_force(const SlidingParams& p, double area, const Eigen::Vector3d& n,
                                     const Eigen::Vector3d& v_t, double dt, Eigen::Vector3d& slip) {
  slip += v_t * dt;
  slip -= slip.dot(n) * n;  // keep it in the current tangent plane
  const double f_max = p.shear_strength * area, k_t = f_max / p.slip_length;
  Eigen::Vector3d f = -k_t * slip;
  const double fn = f.norm();
  if (fn > f_max) {
    f *= f_max / fn;
    slip.setZero();
  }
  return f;
}

// The pair term: F_t on i and the torques it exerts, (-a_i n) x F_t on i and (a_j n) x (-F_t) on j
// (the contact lies at -a_i n from i's centre and at +a_j n from j's).
struct SlidingFriction {
  static constexpr EffectRow effects[] = {
      {"sliding", "stick-slip sliding friction, limit tau_s A_c, spring reaching it over 0.5 nm"}};
  static constexpr PairReach reach = PairReach::contact;
  static constexpr bool uses_velocity = true, uses_spin = false, uses_area = true;
  static constexpr HistoryValue history[] = {{"slip_x", "m"}, {"slip_y", "m"}, {"slip_z", "m"}};
  using Params = SlidingParams;
  FILMDEM_PAIR_INLINE static void evaluate(const Params& p, const PairSetup& setup,
                                           const PairGeometry& g, const PairKinematics& k,
                                           ContactHistory& h, PairLoad& load) {
    Eigen::Vector3d slip(h.values[0], h.values[1], h.values[2]);
    const Eigen::Vector3d ft = sliding_force(p, g.area, g.n, k.vrel - k.vn * g.n, setup.dt, slip);
    h.values[0] = slip.x();
    h.values[1] = slip.y();
    h.values[2] = slip.z();
    load.force += ft;
    const Eigen::Vector3d lever_i = -k.arm_i * g.n, lever_j = -k.arm_j * g.n;
    load.ti += lever_i.cross(ft);
    load.tj += lever_j.cross(ft);
  }
};

}  // namespace filmdem::dem
