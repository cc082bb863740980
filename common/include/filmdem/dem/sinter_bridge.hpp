#pragma once
// Elastic, breakable sinter bridge between two primaries of one aggregate (Potyondy & Cundall,
// Int. J. Rock Mech. Min. Sci. 41 (2004) 1329; compaction paper Eqs. 1-6). A beam of radius
// R_B = lambda min(R_i, R_j), rest length L0, with stiffnesses
//   normal E A / L0, shear G A / L0, twist G J / L0, bending E I / L0   (paper Eqs. 1-4),
//   A = pi R_B^2, I = pi R_B^4 / 4, J = 2 I, G = E / (2 (1 + nu)).
// The normal force is total, k_n (L0 - r) n; shear force, twist and bending moments are
// incremental (the authors' scheme): increments from relative velocities each step, stored
// vectors re-projected onto the new bond axis with their length kept. (The authors' code's own
// update is available for comparisons: BridgeUpdate.)
// Breakage (paper Eqs. 5-6), stresses at the rim:
//   sigma = N / A + |M_bend| R_B / I >= sigma_B  -> broken in normal mode,
//   tau = |F_shear| / A + |M_twist| R_B / J >= tau_B  -> broken in tangential mode,
// N = |F_n| (magnitude, the authors' code), max(0, tension) (tension) or the signed tension.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "filmdem/bridge_history.hpp"
#include "filmdem/dem/parameter_keys.hpp"

namespace filmdem::dem {

enum class BreakMode { magnitude, tension, signed_tension };
enum class BridgeRotation { authors, potyondy_cundall };

struct SinterBridgeParams {
  double youngs_modulus = 56e9;    // E_B, Pa (paper Table 1)
  double poisson_ratio = 0.28;     // nu_B (paper Table 1)
  double tensile_strength = 15e9;  // sigma_B, Pa (paper's best match; 4.2e9 bulk literature)
  double shear_strength = 15e9;    // tau_B, Pa
  double radius_factor = 0.48;     // lambda (paper Table 1)
  double create_factor = 1.1;      // bridges where r < f (R_i + R_j), nominal radii (paper 2.2.2)
  bool breakable = true;
  BreakMode break_mode = BreakMode::magnitude;
  BridgeRotation rotation = BridgeRotation::authors;
  // The authors' code's conventions (authors_conventions.hpp; all off: our bridge law).
  bool twist_gap_defect = false;     // bridge_twist_gap
  bool dem_lever_arms = false;       // bridge_dem_arms
  bool dem_radii_rotation = false;   // bridge_dem_radii_rotation
  bool incremental_loads = false;    // bridge_incremental
  bool force_on_break_step = false;  // bridge_force_on_break_step
  bool any_convention() const {
    return twist_gap_defect || dem_lever_arms || dem_radii_rotation || incremental_loads ||
           force_on_break_step;
  }
  void declare(ParameterKeys& keys) {
    keys.add("E", youngs_modulus, "E_B (Pa)");
    keys.add("nu", poisson_ratio, "nu_B");
    keys.add("sigma", tensile_strength, "sigma_B (Pa)");
    keys.add("tau", shear_strength, "tau_B (Pa)");
    keys.add("lambda", radius_factor, "R_B / min(R_i, R_j)");
    keys.add("f_create", create_factor, "creation distance factor");
    keys.add("breakable", breakable, "bridges can break");
  }
  void validate() const {
    if (!(youngs_modulus > 0)) throw std::invalid_argument("bridges: E_B must be > 0");
    if (!(poisson_ratio > -1 && poisson_ratio < 0.5))
      throw std::invalid_argument("bridges: nu_B must lie in (-1, 0.5)");
    if (!(tensile_strength > 0) || !(shear_strength > 0))
      throw std::invalid_argument("bridges: strengths must be > 0");
    if (!(radius_factor > 0 && radius_factor <= 1))
      throw std::invalid_argument("bridges: radius factor must lie in (0, 1]");
    if (!(create_factor >= 1)) throw std::invalid_argument("bridges: f_create must be >= 1");
  }
  double shear_modulus() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
};

struct BridgeStiffness {
  double normal, shear, twist, bend;  // N/m, N/m, N m/rad, N m/rad
};

inline BridgeStiffness bridge_stiffness(const SinterBridgeParams& p, double radius, double L0) {
  const double A = M_PI * radius * radius, I = 0.25 * M_PI * radius * radius * radius * radius;
  const double G = p.shear_modulus();
  return {p.youngs_modulus * A / L0, G * A / L0, G * 2 * I / L0, p.youngs_modulus * I / L0};
}

// Rim stresses of a bridge with the given stored loads (Eqs. 5-6). `tension` > 0 when stretched.
inline void bridge_stresses(const SinterBridgeParams& p, const SinterBridge& b, double tension,
                            double& sigma, double& tau) {
  const double R = b.bridge_radius, A = M_PI * R * R, I = 0.25 * M_PI * R * R * R * R, J = 2 * I;
  const double fn = b.normal_force.norm();
  const double N = p.break_mode == BreakMode::magnitude ? fn
                   : p.break_mode == BreakMode::tension ? std::max(0.0, tension)
                                                        : tension;
  sigma = N / A + b.bend_moment.norm() * R / I;
  tau = b.shear_force.norm() / A + b.twist_moment.norm() * R / J;
}

// Whether the bridge's rim stresses may reach a strength: bridge_stresses' two sums with each
// load's length replaced by its L1 norm (never smaller) and one division for the three section
// factors (1/A = R / (pi R^3), R/I = 4 / (pi R^3), R/J = 2 / (pi R^3)), plus a margin far above
// the rounding of either computation. False only where bridge_stresses' exact values lie below
// both strengths: the break test computes those only for the bridges this lets through (most
// bridges carry a small part of their strength: the four lengths' square roots and four
// divisions were a quarter of the bridge loop).
inline bool bridge_may_break(const SinterBridgeParams& p, const SinterBridge& b, double tension) {
  auto l1 = [](const Eigen::Vector3d& v) {
    return std::fabs(v.x()) + std::fabs(v.y()) + std::fabs(v.z());
  };
  const double R = b.bridge_radius, inv = 1.0 / (M_PI * R * R * R);
  const double N = p.break_mode == BreakMode::magnitude ? l1(b.normal_force)
                   : p.break_mode == BreakMode::tension ? std::max(0.0, tension)
                                                        : tension;
  const double n_part = N * (R * inv), bend_part = l1(b.bend_moment) * (4 * inv);
  const double shear_part = l1(b.shear_force) * (R * inv),
               twist_part = l1(b.twist_moment) * (2 * inv);
  constexpr double margin = 1e-9;
  const double sigma = n_part + bend_part + margin * (std::fabs(n_part) + bend_part);
  const double tau = (shear_part + twist_part) * (1 + margin);
  return sigma >= p.tensile_strength || tau >= p.shear_strength;
}

// Re-projects a stored vector onto the plane normal to n, keeping its length.
inline void keep_tangential(Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  const double len = v.norm();
  if (len == 0) return;
  v -= v.dot(n) * n;
  const double now = v.norm();
  if (now > 0) v *= len / now;
}

// How a step updates the stored loads. Ours: total normal force, tangential loads re-projected
// with their length kept, the twist rate the axial part of w_rel. The authors' code
// (authors_conventions.hpp): `incremental` (normal force += -k_n v_n dt, plain projections) and
// `axial_scale`, the factor on the axial part of w_rel taken out as twist: 1, or under the twist
// defect the centre distance in metres used as a number.
struct BridgeUpdate {
  bool incremental = false;
  double axial_scale = 1.0;
};

// The first part of a step of our update (not `incremental`): the total normal force at the new
// length and the stored tangential loads re-projected onto the new axis n. It reads no velocity,
// so the bridge loop takes it for a batch of bridges before their second parts
// (engine_bridges.cpp).
inline void sinter_bridge_reproject(const BridgeStiffness& k, SinterBridge& b,
                                    const Eigen::Vector3d& n, double r) {
  b.normal_force = k.normal * (b.rest_length - r) * n;
  keep_tangential(b.shear_force, n);
  keep_tangential(b.bend_moment, n);
}

// The second part of a step: the increments of shear force, twist and bending moments from the
// relative velocities.
inline void sinter_bridge_increment(const BridgeStiffness& k, SinterBridge& b,
                                    const Eigen::Vector3d& n, const Eigen::Vector3d& v_t,
                                    const Eigen::Vector3d& w_rel, double dt,
                                    const BridgeUpdate& u = {}) {
  b.shear_force -= k.shear * dt * v_t;
  const double twist = b.twist_moment.dot(n);
  const double wn = u.axial_scale * w_rel.dot(n);
  b.twist_moment = (twist - k.twist * dt * wn) * n;
  b.bend_moment -= k.bend * dt * (w_rel - wn * n);
}

// One step of the bridge law. n: unit vector from j to i; r: centre distance; v_n, v_t: normal and
// tangential relative velocity at the bridge; w_rel: relative angular velocity by the chosen
// measure. Updates the stored loads of `b` (normal and shear force on i, moments on i).
inline void sinter_bridge_step(const BridgeStiffness& k, SinterBridge& b, const Eigen::Vector3d& n,
                               double r, double v_n, const Eigen::Vector3d& v_t,
                               const Eigen::Vector3d& w_rel, double dt,
                               const BridgeUpdate& u = {}) {
  if (u.incremental) {
    b.normal_force = (b.normal_force.dot(n) - k.normal * dt * v_n) * n;
    b.shear_force -= b.shear_force.dot(n) * n;
    b.bend_moment -= b.bend_moment.dot(n) * n;
  } else {
    sinter_bridge_reproject(k, b, n, r);
  }
  sinter_bridge_increment(k, b, n, v_t, w_rel, dt, u);
}

}  // namespace filmdem::dem
