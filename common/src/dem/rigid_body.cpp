// The rigid-aggregate variant of the engine: bodies from aggregate labels, their integration
// (velocity Verlet for the centre of mass, kicks of the angular momentum around the symplectic
// free-rotation splitting of rigid_body.hpp), and the primaries placed on their bodies.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <numeric>

#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"

namespace filmdem::dem {

void Engine::wrap(Vec3& x) const {
  const Box& box = film_.box;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k]) {
      const double L = box.edges[k], o = box.offset[k];
      if (x[k] < o || x[k] >= o + L) x[k] -= L * std::floor((x[k] - o) / L);
    }
}

void Engine::build_bodies() {
  const Box& box = film_.box;
  std::map<std::int64_t, std::uint32_t> index;
  std::vector<std::uint32_t> count;
  bodies_.body_of.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    auto [it, fresh] = index.emplace(film_.aggregate[i], static_cast<std::uint32_t>(count.size()));
    if (fresh) count.push_back(0);
    bodies_.body_of[i] = it->second;
    ++count[it->second];
  }
  const std::size_t nb = count.size();
  bodies_.member_start.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b)
    bodies_.member_start[b + 1] = bodies_.member_start[b] + count[b];
  bodies_.member.resize(n_);
  std::vector<std::uint32_t> fill(bodies_.member_start.begin(), bodies_.member_start.end() - 1);
  for (std::size_t i = 0; i < n_; ++i)
    bodies_.member[fill[bodies_.body_of[i]]++] = static_cast<std::uint32_t>(i);
  bodies_.state.assign(nb, {});
  bodies_.mass.assign(nb, 0);
  bodies_.inertia.assign(nb, Vec3::Zero());
  bodies_.offset.assign(n_, Vec3::Zero());
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t m0 = bodies_.member_start[b], m1 = bodies_.member_start[b + 1];
    // Members unwrapped next to the first one (aggregates are smaller than half the box).
    const Vec3 ref = particles_.position[bodies_.member[m0]];
    std::vector<Vec3> r(m1 - m0);
    double M = 0;
    Vec3 com = Vec3::Zero(), p = Vec3::Zero();
    for (std::uint32_t q = m0; q < m1; ++q) {
      const std::uint32_t i = bodies_.member[q];
      Vec3 d = particles_.position[i] - ref;
      for (int k = 0; k < 2; ++k)
        if (box.periodic[k]) d[k] -= box.edges[k] * std::round(d[k] / box.edges[k]);
      r[q - m0] = ref + d;
      M += particles_.mass[i];
      com += particles_.mass[i] * r[q - m0];
      p += particles_.mass[i] * particles_.velocity[i];
    }
    com /= M;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    Vec3 L = Vec3::Zero();
    for (std::uint32_t q = m0; q < m1; ++q) {
      const std::uint32_t i = bodies_.member[q];
      const Vec3 d = r[q - m0] - com;
      I +=
          particles_.mass[i] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()) +
          particles_.inertia[i] * Eigen::Matrix3d::Identity();
      L += particles_.mass[i] * d.cross(particles_.velocity[i]) +
           particles_.inertia[i] * particles_.angular_velocity[i];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    RigidBodyState& s = bodies_.state[b];
    s.orientation = Eigen::Quaterniond(axes).normalized();
    s.centre = com;
    wrap(s.centre);
    s.velocity = p / M;
    // Angular momentum about the centre of mass of the primaries' motion, in the body frame
    // (the primaries' motion relative to the body is dropped: the body is rigid from now on).
    s.momentum_body = axes.transpose() * L;
    bodies_.mass[b] = M;
    bodies_.inertia[b] = eig.eigenvalues().cwiseMax(1e-300);
    for (std::uint32_t q = m0; q < m1; ++q)
      bodies_.offset[q] = axes.transpose() * (r[q - m0] - com);
  }
  body_force_.assign(nb, Vec3::Zero());
  body_torque_.assign(nb, Vec3::Zero());
  local_bodies_.resize(nb);
  std::iota(local_bodies_.begin(), local_bodies_.end(), 0u);
}

void Engine::place_members(bool positions) {
#pragma omp parallel for schedule(static) if (local_bodies_.size() >= 256)
  for (std::size_t k = 0; k < local_bodies_.size(); ++k) {
    const std::size_t b = local_bodies_[k];
    const RigidBodyState& s = bodies_.state[b];
    const Eigen::Matrix3d Q = s.orientation.toRotationMatrix();
    const Vec3 w = Q * s.momentum_body.cwiseQuotient(bodies_.inertia[b]);
    for (std::uint32_t q = bodies_.member_start[b]; q < bodies_.member_start[b + 1]; ++q) {
      const std::uint32_t i = bodies_.member[q];
      const Vec3 r = Q * bodies_.offset[q];
      if (positions) {
        particles_.position[i] = s.centre + r;
        wrap(particles_.position[i]);
      }
      particles_.velocity[i] = s.velocity + w.cross(r);
      particles_.angular_velocity[i] = w;
    }
  }
}

void Engine::body_loads() {
  // Each rank sums its owned primaries (its local bodies; one process: all), and the partial
  // loads are summed over the ranks: every rank then integrates every body from the same total.
  std::fill(body_force_.begin(), body_force_.end(), Vec3::Zero());
  std::fill(body_torque_.begin(), body_torque_.end(), Vec3::Zero());
#pragma omp parallel for schedule(static) if (local_bodies_.size() >= 256)
  for (std::size_t k = 0; k < local_bodies_.size(); ++k) {
    const std::size_t b = local_bodies_[k];
    const Eigen::Matrix3d Q = bodies_.state[b].orientation.toRotationMatrix();
    Vec3 F = Vec3::Zero(), T = Vec3::Zero();
    for (std::uint32_t q = bodies_.member_start[b]; q < bodies_.member_start[b + 1]; ++q) {
      const std::uint32_t i = bodies_.member[q];
      if (!particles_.owned[i]) continue;
      F += particles_.force[i];
      T += (Q * bodies_.offset[q]).cross(particles_.force[i]) + particles_.torque[i];
    }
    body_force_[b] = F;
    body_torque_[b] = T;
  }
  const std::size_t nb = bodies_.size();
  std::vector<double> v(6 * nb);
  for (std::size_t b = 0; b < nb; ++b)
    for (int k = 0; k < 3; ++k) {
      v[6 * b + k] = body_force_[b][k];
      v[6 * b + 3 + k] = body_torque_[b][k];
    }
  domain_->sum(v);
  for (std::size_t b = 0; b < nb; ++b)
    for (int k = 0; k < 3; ++k) {
      body_force_[b][k] = v[6 * b + k];
      body_torque_[b][k] = v[6 * b + 3 + k];
    }
}

void Engine::rigid_kick() {
  const double dt = scene_.dt;
#pragma omp parallel for schedule(static) if (bodies_.size() >= 256)
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    RigidBodyState& s = bodies_.state[b];
    s.velocity += 0.5 * dt / bodies_.mass[b] * body_force_[b];
    s.momentum_body += 0.5 * dt * (s.orientation.conjugate() * body_torque_[b]);
  }
}

void Engine::rigid_step() {
  const double dt = scene_.dt;
  rigid_kick();
#pragma omp parallel for schedule(static) if (bodies_.size() >= 256)
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    RigidBodyState& s = bodies_.state[b];
    s.centre += dt * s.velocity;
    wrap(s.centre);
    free_rotation(dt, bodies_.inertia[b], s);
  }
  place_members(true);
}

}  // namespace filmdem::dem
