// Rigid aggregates (rigid_motion.hpp).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "rigid_motion.hpp"

namespace filmdem::dem {

RigidMotion::RigidMotion(EngineData& data) : d_(data) {
  const Box& box = d_.film.box;
  std::map<std::int64_t, std::uint32_t> index;
  std::vector<std::uint32_t> count;
  bodies_.body_of.resize(d_.n);
  for (std::size_t i = 0; i < d_.n; ++i) {
    auto [it, fresh] =
        index.emplace(d_.film.aggregate[i], static_cast<std::uint32_t>(count.size()));
    if (fresh) count.push_back(0);
    bodies_.body_of[i] = it->second;
    ++count[it->second];
  }
  const std::size_t nb = count.size();
  bodies_.member_start.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b)
    bodies_.member_start[b + 1] = bodies_.member_start[b] + count[b];
  bodies_.member.resize(d_.n);
  std::vector<std::uint32_t> fill(bodies_.member_start.begin(), bodies_.member_start.end() - 1);
  for (std::size_t i = 0; i < d_.n; ++i)
    bodies_.member[fill[bodies_.body_of[i]]++] = static_cast<std::uint32_t>(i);
  bodies_.state.assign(nb, {});
  bodies_.mass.assign(nb, 0);
  bodies_.inertia.assign(nb, Vec3::Zero());
  bodies_.offset.assign(d_.n, Vec3::Zero());
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t m0 = bodies_.member_start[b], m1 = bodies_.member_start[b + 1];
    // Members unwrapped next to the first one (aggregates are smaller than half the box).
    const Vec3 ref = d_.particles.position[bodies_.member[m0]];
    std::vector<Vec3> r(m1 - m0);
    double M = 0;
    Vec3 com = Vec3::Zero(), p = Vec3::Zero();
    for (std::uint32_t q = m0; q < m1; ++q) {
      const std::uint32_t i = bodies_.member[q];
      Vec3 d = d_.particles.position[i] - ref;
      for (int k = 0; k < 2; ++k)
        if (box.periodic[k]) d[k] -= box.edges[k] * std::round(d[k] / box.edges[k]);
      r[q - m0] = ref + d;
      M += d_.particles.mass[i];
      com += d_.particles.mass[i] * r[q - m0];
      p += d_.particles.mass[i] * d_.particles.velocity[i];
    }
    com /= M;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    Vec3 L = Vec3::Zero();
    for (std::uint32_t q = m0; q < m1; ++q) {
      const std::uint32_t i = bodies_.member[q];
      const Vec3 d = r[q - m0] - com;
      I += d_.particles.mass[i] *
               (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()) +
           d_.particles.inertia(i) * Eigen::Matrix3d::Identity();
      L += d_.particles.mass[i] * d.cross(d_.particles.velocity[i]) +
           d_.particles.inertia(i) * d_.particles.angular_velocity[i];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    RigidBodyState& s = bodies_.state[b];
    s.orientation = Eigen::Quaterniond(axes).normalized();
    s.centre = com;
    d_.wrap(s.centre);
    s.velocity = p / M;
    // Angular momentum about the centre of mass of the primaries' motion, in the body frame
    // (the primaries' motion relative to the body is dropped: the body is rigid from now on).
    s.momentum_body = axes.transpose() * L;
    bodies_.mass[b] = M;
    bodies_.inertia[b] = eig.eigenvalues().cwiseMax(1e-300);
    for (std::uint32_t q = m0; q < m1; ++q)
      bodies_.offset[q] = axes.transpose() * (r[q - m0] - com);
  }
  // The engine's rows are the film's here (the constructor runs before any list build).
  body_of_film_ = bodies_.body_of;
  member_place_of_film_.resize(d_.n);
  for (std::size_t q = 0; q < d_.n; ++q)
    member_place_of_film_[bodies_.member[q]] = static_cast<std::uint32_t>(q);
  body_force_.assign(nb, Vec3::Zero());
  body_torque_.assign(nb, Vec3::Zero());
  local_bodies_.resize(nb);
  std::iota(local_bodies_.begin(), local_bodies_.end(), 0u);
}

void RigidMotion::place_members(bool positions) {
#pragma omp parallel for schedule(static) if (local_bodies_.size() >= 256)
  for (std::size_t k = 0; k < local_bodies_.size(); ++k) {
    const std::size_t b = local_bodies_[k];
    const RigidBodyState& s = bodies_.state[b];
    const Eigen::Matrix3d Q = s.orientation.toRotationMatrix();
    const Vec3 w = Q * s.momentum_body.cwiseQuotient(bodies_.inertia[b]);
    for (std::uint32_t q = bodies_.member_start[b]; q < bodies_.member_start[b + 1]; ++q) {
      const std::uint32_t i = bodies_.member[q];
      if (i == absent) continue;
      const Vec3 r = Q * bodies_.offset[q];
      if (positions) {
        d_.particles.position[i] = s.centre + r;
        d_.wrap(d_.particles.position[i]);
      }
      d_.particles.velocity[i] = s.velocity + w.cross(r);
      d_.particles.angular_velocity[i] = w;
    }
  }
}

void RigidMotion::body_loads() {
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
      if (i == absent || !d_.particles.owned[i]) continue;
      F += d_.particles.force[i];
      T += (Q * bodies_.offset[q]).cross(d_.particles.force[i]) + d_.particles.torque[i];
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

void RigidMotion::body_kick(double dt) {
#pragma omp parallel for schedule(static) if (bodies_.size() >= 256)
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    RigidBodyState& s = bodies_.state[b];
    s.velocity += 0.5 * dt / bodies_.mass[b] * body_force_[b];
    s.momentum_body += 0.5 * dt * (s.orientation.conjugate() * body_torque_[b]);
  }
}

double RigidMotion::kick_drift(double dt) {
  body_kick(dt);
#pragma omp parallel for schedule(static) if (bodies_.size() >= 256)
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    RigidBodyState& s = bodies_.state[b];
    s.centre += dt * s.velocity;
    d_.wrap(s.centre);
    free_rotation(dt, bodies_.inertia[b], s);
  }
  place_members(true);
  // The displacement since the last build, as the minimum image (a body's primaries are wrapped
  // into the box as they go).
  std::fill(d_.thread_moved.begin(), d_.thread_moved.end(), 0.0);
  d_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int t) {
    double m = d_.thread_moved[t];
    for (std::size_t i = lo; i < hi; ++i) m = std::max(m, d_.moved_since_build(i));
    d_.thread_moved[t] = m;
  });
  return *std::max_element(d_.thread_moved.begin(), d_.thread_moved.end());
}

void RigidMotion::kick(double dt) {
  body_loads();
  body_kick(dt);
  place_members(false);
}

void RigidMotion::held_changed() {
  // The body and member tables in the new rows.
  bodies_.body_of.resize(d_.n);
  std::fill(bodies_.member.begin(), bodies_.member.end(), absent);
  std::vector<std::uint8_t> local(bodies_.size(), 0);
  for (std::size_t k = 0; k < d_.n; ++k) {
    const std::size_t g = d_.film_index(k);
    bodies_.body_of[k] = body_of_film_[g];
    bodies_.member[member_place_of_film_[g]] = static_cast<std::uint32_t>(k);
    local[body_of_film_[g]] = 1;
  }
  local_bodies_.clear();
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    if (local[b]) local_bodies_.push_back(static_cast<std::uint32_t>(b));
}

bool RigidMotion::restore(const Film& film) {
  auto get = [&](const char* name, std::size_t rows, std::int64_t cols) -> const Film::Extra* {
    auto it = film.extras.find(name);
    if (it == film.extras.end()) return nullptr;
    const auto& x = it->second;
    if (x.dims.size() != 2 || x.dims[0] != static_cast<std::int64_t>(rows) || x.dims[1] != cols ||
        x.values.size() != static_cast<std::size_t>(x.dims[0] * x.dims[1]))
      return nullptr;
    return &x;
  };
  const auto* body = get(key::engine_body, bodies_.size(), 17);
  const auto* offset = get(key::engine_body_offset, d_.film_size, 3);
  if (!body || !offset) return false;
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const double* r = body->values.data() + 17 * b;
    RigidBodyState& bs = bodies_.state[b];
    bs.centre = Vec3(r[0], r[1], r[2]);
    bs.velocity = Vec3(r[3], r[4], r[5]);
    bs.orientation = Eigen::Quaterniond(r[6], r[7], r[8], r[9]);
    bs.momentum_body = Vec3(r[10], r[11], r[12]);
    bodies_.inertia[b] = Vec3(r[13], r[14], r[15]);
    bodies_.mass[b] = r[16];
  }
  for (std::size_t q = 0; q < d_.film_size; ++q)
    bodies_.offset[q] =
        Vec3(offset->values[3 * q], offset->values[3 * q + 1], offset->values[3 * q + 2]);
  return true;
}

void RigidMotion::write_state(Film& f) const {
  // Each primary turns with its body: the body's principal frame -> world.
  f.orientation.resize(d_.film_size);
  for (std::size_t i = 0; i < d_.film_size; ++i) {
    const auto& q = bodies_.state[body_of_film_[i]].orientation;
    f.orientation[i] = {q.w(), q.x(), q.y(), q.z()};
  }
}

void RigidMotion::write_checkpoint(Film& f) const {
  Film::Extra b;
  b.dims = {static_cast<std::int64_t>(bodies_.size()), 17};
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const RigidBodyState& s = bodies_.state[k];
    const auto& q = s.orientation;
    b.values.insert(
        b.values.end(),
        {s.centre.x(), s.centre.y(), s.centre.z(), s.velocity.x(), s.velocity.y(), s.velocity.z(),
         q.w(), q.x(), q.y(), q.z(), s.momentum_body.x(), s.momentum_body.y(), s.momentum_body.z(),
         bodies_.inertia[k].x(), bodies_.inertia[k].y(), bodies_.inertia[k].z(), bodies_.mass[k]});
  }
  f.extras[key::engine_body] = b;
  Film::Extra o;
  o.dims = {static_cast<std::int64_t>(bodies_.offset.size()), 3};
  o.unit = "m";
  o.values.reserve(3 * bodies_.offset.size());
  for (const Vec3& p : bodies_.offset) o.values.insert(o.values.end(), {p.x(), p.y(), p.z()});
  f.extras[key::engine_body_offset] = o;
}

}  // namespace filmdem::dem
