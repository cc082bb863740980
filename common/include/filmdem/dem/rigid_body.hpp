#pragma once
// Rigid aggregates (the paper's "rigid" variant): each aggregate moves as one body with its centre
// of mass, orientation and full inertia tensor; the primaries only carry the contacts.
// Rotation uses the symplectic splitting of the free rigid body into exact rotations about the
// principal axes, x(h/2) y(h/2) z(h) y(h/2) x(h/2) (Dullweber, Leimkuhler & McLachlan, J. Chem.
// Phys. 107 (1997) 5840): it keeps the angular momentum exactly and the energy to O(h^2) bounded.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace filmdem::dem {

using Vec3 = Eigen::Vector3d;

// The state of every body: exactly what a checkpoint saves (the rest follows from the film).
struct RigidBodyState {
  Vec3 centre = Vec3::Zero();    // centre of mass, m (wrapped into the box)
  Vec3 velocity = Vec3::Zero();  // m/s
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Vec3 momentum_body = Vec3::Zero();  // angular momentum in the principal frame, kg m2/s
};

// Exact rotation of a free body about its principal axis k for time h: the body turns by
// theta = h pi_k / I_k about its own axis k, and the body-frame momentum turns by -theta.
inline void rotate_about_principal_axis(int k, double h, const Vec3& inertia, RigidBodyState& s) {
  const double theta = h * s.momentum_body[k] / inertia[k];
  const Eigen::AngleAxisd r(theta, Vec3::Unit(k));
  s.orientation = (s.orientation * Eigen::Quaterniond(r)).normalized();
  s.momentum_body = r.inverse() * s.momentum_body;
}

// One free-rotation step of length h (torque-free part of the splitting).
inline void free_rotation(double h, const Vec3& inertia, RigidBodyState& s) {
  rotate_about_principal_axis(0, 0.5 * h, inertia, s);
  rotate_about_principal_axis(1, 0.5 * h, inertia, s);
  rotate_about_principal_axis(2, h, inertia, s);
  rotate_about_principal_axis(1, 0.5 * h, inertia, s);
  rotate_about_principal_axis(0, 0.5 * h, inertia, s);
}

// World-frame angular velocity of a body.
inline Vec3 angular_velocity(const RigidBodyState& s, const Vec3& inertia) {
  return s.orientation * s.momentum_body.cwiseQuotient(inertia);
}

// The bodies of a film: members grouped by aggregate label, body-frame offsets and principal
// moments. Built once from the primaries' positions, masses and own moments of inertia.
struct RigidBodies {
  std::vector<RigidBodyState> state;
  std::vector<double> mass;
  std::vector<Vec3> inertia;                        // principal moments, kg m2
  std::vector<std::uint32_t> member_start, member;  // CSR: the primaries of body b
  std::vector<Vec3> offset;  // member's position in the body frame (indexed like `member`)
  std::vector<std::uint32_t> body_of;  // body of each primary
  std::size_t size() const { return state.size(); }
};

}  // namespace filmdem::dem
