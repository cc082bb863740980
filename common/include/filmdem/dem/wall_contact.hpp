#pragma once
// Hertz-Mindlin contact of a sphere with a flat wall, no adhesion: LIGGGHTS' `hertz` normal model
// with `tangential history` and `rolling_friction epsd2` (the paper's walls, sec. 2.2.3; the
// authors' example). Both sides of the contact have Y and nu:
//   1/Y* = 2 (1 - nu^2)/Y,  1/G* = 2 (2 - nu)(1 + nu)/Y + 2 (2 - nu)(1 + nu)/Y  (Mindlin),
//   S_n = 2 Y* sqrt(R delta),  k_t = S_t = 8 G* sqrt(R delta),
//   F_n = 4/3 Y* sqrt(R delta) delta - gamma_n v_n,  gamma_n = -2 sqrt(5/6) beta sqrt(S_n m),
//   beta = ln e / sqrt(ln^2 e + pi^2), v_n the velocity along n (negative while approaching);
// tangential: the slip accumulates v_t dt in the tangent plane, F_t = -k_t xi, capped by Coulomb
// mu |F_n| (the slip then set to the capped force's), else the damping -gamma_t v_t is added,
// gamma_t = -2 sqrt(5/6) beta sqrt(S_t m) (LIGGGHTS tangential_damping, on by default);
// rolling (epsd2): an incremental torque M += k_r w_t dt, k_r = k_t R^2, capped at mu_r R |F_n|,
// -M acting on the sphere (LIGGGHTS-PUBLIC src/rolling_model_epsd2.h).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "filmdem/dem/parameter_keys.hpp"

namespace filmdem::dem {

struct WallParams {
  double youngs_modulus = 56e9;    // Y, Pa (paper sec. 2.2.3)
  double poisson_ratio = 0.5;      // nu (authors' example)
  double restitution = 0.1;        // e (authors' example)
  double friction = 0.2;           // mu (authors' example)
  double rolling_friction = 0.95;  // mu_r (authors' example)
  bool tangential_damping = true;  // gamma_t while sticking (LIGGGHTS default)
  // Reference conventions (authors.conventions): lever arm R - shift delta (LIGGGHTS' contact
  // point: shift 0.5; ours 0), and whether a negative (damping-dominated) F_n is cut to zero.
  double lever_arm_shift = 0.0;
  bool clamp_normal_force = true;
  void declare(ParameterKeys& keys) {
    keys.add("Y", youngs_modulus, "Y (Pa)");
    keys.add("nu", poisson_ratio, "nu");
    keys.add("restitution", restitution, "e");
    keys.add("friction", friction, "mu");
    keys.add("tangential_damping", tangential_damping,
             "tangential damping while sticking (LIGGGHTS default)");
    keys.add("rolling_friction", rolling_friction, "mu_r");
  }
  void validate() const {
    if (!(youngs_modulus > 0)) throw std::invalid_argument("walls: Y must be > 0");
    if (!(poisson_ratio > -1 && poisson_ratio <= 0.5))
      throw std::invalid_argument("walls: nu in (-1, 0.5]");
    if (!(restitution > 0 && restitution <= 1)) throw std::invalid_argument("walls: e in (0, 1]");
    if (!(friction >= 0) || !(rolling_friction >= 0))
      throw std::invalid_argument("walls: mu, mu_r >= 0");
  }
  double effective_modulus() const {
    return youngs_modulus / (2 * (1 - poisson_ratio * poisson_ratio));
  }
  double effective_shear() const {
    return youngs_modulus / (4 * (2 - poisson_ratio) * (1 + poisson_ratio));
  }
  double beta() const {
    const double le = std::log(restitution);
    return le / std::sqrt(le * le + M_PI * M_PI);
  }
};

// Per wall contact: exactly what a checkpoint stores for it.
struct WallHistory {
  Eigen::Vector3d slip = Eigen::Vector3d::Zero();            // xi, m
  Eigen::Vector3d rolling_torque = Eigen::Vector3d::Zero();  // stored epsd2 torque M, N m
};

// Whether every bit of the values is zero (+0.0, what a cleared history or force holds; -0.0 is
// not), without branching on each.
inline bool all_bits_zero(const double* values, std::size_t n) {
  std::uint64_t any = 0;
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t w;
    std::memcpy(&w, values + k, sizeof w);
    any |= w;
  }
  return any == 0;
}
inline bool all_bits_zero(const double& value) {
  return all_bits_zero(&value, 1);
}
inline bool all_bits_zero(const WallHistory& h) {
  return all_bits_zero(h.slip.data(), 3) && all_bits_zero(h.rolling_torque.data(), 3);
}

// Force and torque on a sphere (radius R, mass m, velocity v, angular velocity w, both relative
// to the wall) touching a wall with unit normal n (from the wall into the space) at overlap
// delta. Returns the normal force.
inline double wall_contact(const WallParams& p, double R, double m, double delta,
                           const Eigen::Vector3d& n, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& w, double dt, WallHistory& h,
                           Eigen::Vector3d& force, Eigen::Vector3d& torque) {
  const double sqrt_rd = std::sqrt(R * delta);
  const double Y = p.effective_modulus();
  const double arm = R - p.lever_arm_shift * delta;
  const Eigen::Vector3d vc = v + w.cross(-arm * n);  // the contact point's velocity
  const double vn = vc.dot(n);
  const double sn = 2 * Y * sqrt_rd, kt = 8 * p.effective_shear() * sqrt_rd;
  const double c = -2 * std::sqrt(5.0 / 6.0) * p.beta();
  double fn = 4.0 / 3.0 * Y * sqrt_rd * delta - c * std::sqrt(sn * m) * vn;
  if (p.clamp_normal_force) fn = std::max(fn, 0.0);  // no adhesion to the wall
  const double limit = std::fabs(fn);
  const Eigen::Vector3d vt = vc - vn * n;
  h.slip += vt * dt;
  h.slip -= h.slip.dot(n) * n;
  Eigen::Vector3d ft = -kt * h.slip;
  const double spring = ft.norm();
  if (spring > p.friction * limit) {
    ft *= spring > 0 ? p.friction * limit / spring : 0.0;
    h.slip = -ft / kt;
  } else if (p.tangential_damping) {
    ft -= c * std::sqrt(kt * m) * vt;
  }
  force = fn * n + ft;
  torque = (-arm * n).cross(ft);
  // LIGGGHTS measures the rolling rate at its contact point as arm w / (R - delta).
  const Eigen::Vector3d wroll = (p.lever_arm_shift > 0 ? arm / (R - delta) : 1.0) * w;
  h.rolling_torque += (kt * R * R * dt) * (wroll - wroll.dot(n) * n);
  const double cap = p.rolling_friction * R * limit, mag = h.rolling_torque.norm();
  if (mag > cap) h.rolling_torque *= cap / mag;
  torque -= h.rolling_torque;
  return fn;
}

}  // namespace filmdem::dem
