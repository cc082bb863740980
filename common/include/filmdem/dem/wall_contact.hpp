#pragma once
// Hertz-Mindlin contact of a sphere with a flat wall, no adhesion (model notes sec. 4; the
// authors' example): Y* from 1/Y* = (1 - nu^2)/Y + (1 - nu^2)/Y, G* from
// 1/G* = 2 (2 - nu)(1 + nu)/Y (both sides alike); normal F = 4/3 Y* sqrt(R delta) delta plus the
// LIGGGHTS viscoelastic damping -gamma_n v_n, gamma_n = -2 sqrt(5/6) beta sqrt(S_n m) >= 0 with
// beta = ln e / sqrt(ln^2 e + pi^2) and v_n the velocity along n (negative while approaching),
// S_n = 2 Y* sqrt(R delta); tangential Mindlin spring 8 G* sqrt(R delta) on the accumulated slip,
// capped by Coulomb mu F_n; rolling spring k_r = 2.25 k_n mu_r^2 R^2 (LIGGGHTS epsd2) on the
// accumulated rolling angle, capped at mu_r R F_n.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace filmdem::dem {

struct WallParams {
  double youngs_modulus = 56e9;    // Y, Pa (paper sec. 2.2.3)
  double poisson_ratio = 0.5;      // nu (authors' example)
  double restitution = 0.1;        // e (authors' example)
  double friction = 0.2;           // mu (authors' example)
  double rolling_friction = 0.95;  // mu_r (authors' example)
  void validate() const {
    if (!(youngs_modulus > 0)) throw std::invalid_argument("walls: Y must be > 0");
    if (!(poisson_ratio > -1 && poisson_ratio <= 0.5))
      throw std::invalid_argument("walls: nu in (-1, 0.5]");
    if (!(restitution > 0 && restitution <= 1)) throw std::invalid_argument("walls: e in (0, 1]");
    if (friction < 0 || rolling_friction < 0) throw std::invalid_argument("walls: mu, mu_r >= 0");
  }
  double effective_modulus() const {
    return youngs_modulus / (2 * (1 - poisson_ratio * poisson_ratio));
  }
  double effective_shear() const {
    return youngs_modulus / (2 * (2 - poisson_ratio) * (1 + poisson_ratio));
  }
  double beta() const {
    const double le = std::log(restitution);
    return le / std::sqrt(le * le + M_PI * M_PI);
  }
};

struct WallHistory {
  Eigen::Vector3d slip = Eigen::Vector3d::Zero();
  Eigen::Vector3d rolling = Eigen::Vector3d::Zero();
};

// Force and torque on a sphere (radius R, mass m) touching a wall with outward normal n (from the
// wall into the space) at overlap delta; v: velocity of the contact point relative to the wall;
// w: the sphere's angular velocity relative to the wall. Returns the normal force magnitude.
inline double wall_contact(const WallParams& p, double R, double m, double delta,
                           const Eigen::Vector3d& n, const Eigen::Vector3d& v,
                           const Eigen::Vector3d& w, double dt, WallHistory& h,
                           Eigen::Vector3d& force, Eigen::Vector3d& torque) {
  const double sqrt_rd = std::sqrt(R * delta);
  const double Y = p.effective_modulus();
  const double vn = v.dot(n);
  const double kn = 2 * Y * sqrt_rd;  // S_n
  const double gamma_n = -2 * std::sqrt(5.0 / 6.0) * p.beta() * std::sqrt(kn * m);
  double fn = 4.0 / 3.0 * Y * sqrt_rd * delta - gamma_n * vn;
  fn = std::max(fn, 0.0);  // no adhesion to the wall
  const Eigen::Vector3d vt = v - vn * n;
  h.slip += vt * dt;
  h.slip -= h.slip.dot(n) * n;
  const double kt = 8 * p.effective_shear() * sqrt_rd;
  Eigen::Vector3d ft = -kt * h.slip;
  if (ft.norm() > p.friction * fn) {
    ft *= p.friction * fn / ft.norm();
    h.slip = -ft / kt;
  }
  force = fn * n + ft;
  torque = (-R * n).cross(ft);
  // Rolling: spring on the rolling angle, capped.
  const Eigen::Vector3d wr = w - w.dot(n) * n;
  h.rolling += wr * dt;
  h.rolling -= h.rolling.dot(n) * n;
  const double kr = 2.25 * kn * p.rolling_friction * p.rolling_friction * R * R;
  Eigen::Vector3d mr = -kr * h.rolling;
  const double cap = p.rolling_friction * R * fn;
  if (mr.norm() > cap) {
    mr *= cap / mr.norm();
    h.rolling = -mr / kr;
  }
  torque += mr;
  return fn;
}

}  // namespace filmdem::dem
