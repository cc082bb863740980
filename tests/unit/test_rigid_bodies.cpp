// The rigid-aggregate variant: a free asymmetric body keeps its angular momentum and energy and
// follows Euler's equations (checked against an RK4 integration); bodies stay rigid; colliding
// bodies conserve linear momentum.
#include <cmath>

#include "check.hpp"
#include "dem_fixtures.hpp"
#include "filmdem/aggregation.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;
using namespace filmdem::dem;
using fixtures::make_film;
using fixtures::Sphere;

namespace {
// One aggregate of `n` polydisperse primaries centred at `at`, label `label`.
std::vector<Sphere> aggregate(int n, std::uint64_t seed, const Vec3& at, long label,
                              const Vec3& v = Vec3::Zero(), const Vec3& w = Vec3::Zero()) {
  AggregationParams p;
  p.diameter_min = 6e-9;
  p.diameter_max = 14e-9;
  const Aggregate a = build_aggregate(p, seed, 0, n);
  std::vector<Sphere> s;
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    const Vec3 r = a.position[i];
    s.push_back({at + r, 2 * a.radius[i], label, v + w.cross(r), w});
  }
  return s;
}

Scene rigid_scene(unsigned effects) {
  Scene s = fixtures::scene_with(effects);
  s.aggregate_model = AggregateModel::rigid;
  return s;
}

// Total angular momentum about the centre of mass, from the primaries alone.
Vec3 angular_momentum(const Engine& e) {
  const auto &x = e.positions(), &v = e.velocities(), &w = e.angular_velocities();
  Vec3 com = Vec3::Zero(), L = Vec3::Zero();
  double M = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    com += e.mass(i) * x[i];
    M += e.mass(i);
  }
  com /= M;
  for (std::size_t i = 0; i < x.size(); ++i)
    L += e.mass(i) * (x[i] - com).cross(v[i]) + e.inertia(i) * w[i];
  return L;
}

// Euler's equations of the free body in its principal frame, dpi/dt = pi x (I^-1 pi), by RK4.
Vec3 euler_rk4(Vec3 pi, const Vec3& I, double dt, long steps) {
  auto f = [&](const Vec3& p) { return Vec3(p.cross(p.cwiseQuotient(I))); };
  for (long k = 0; k < steps; ++k) {
    const Vec3 k1 = f(pi), k2 = f(pi + 0.5 * dt * k1), k3 = f(pi + 0.5 * dt * k2),
               k4 = f(pi + dt * k3);
    pi += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return pi;
}
}  // namespace

TEST(free_asymmetric_rigid_aggregate_conserves_momentum_energy_and_follows_euler) {
  // Spinning about an axis between the principal ones: the body tumbles (a non-trivial test).
  const Vec3 w0(3e8, -5e8, 7e8);
  Film f =
      make_film(aggregate(24, 11, Vec3(150e-9, 150e-9, 150e-9), 0, Vec3(1, 2, -1), w0), 300e-9);
  Engine e(f, rigid_scene(0));
  CHECK(e.bodies().size() == 1);
  const Vec3 I = e.bodies().inertia[0];
  CHECK(I.x() < I.y() && I.y() < I.z());  // asymmetric
  const Vec3 pi0 = e.bodies().state[0].momentum_body;
  const Vec3 L0 = angular_momentum(e);
  const double E0 = e.observe().kinetic_energy;
  std::vector<double> dist0;
  for (std::size_t i = 1; i < f.size(); ++i)
    dist0.push_back((e.positions()[i] - e.positions()[0]).norm());
  const long steps = 100000;
  double worst_energy = 0, worst_momentum = 0;
  for (long k = 1; k <= steps; ++k) {
    e.step();
    if (k % 5000 == 0) {
      worst_energy = std::max(worst_energy, std::fabs(e.observe().kinetic_energy - E0) / E0);
      worst_momentum = std::max(worst_momentum, (angular_momentum(e) - L0).norm() / L0.norm());
    }
  }
  std::printf("  free rigid body, 1e5 steps: |dE|/E %.2e, |dL|/L %.2e\n", worst_energy,
              worst_momentum);
  CHECK(worst_momentum < 1e-9);
  CHECK(worst_energy < 1e-6);
  // The body-frame momentum against an independent integration of Euler's equations.
  const Vec3 pi_rk4 = euler_rk4(pi0, I, 0.1 * e.time() / steps, 10 * steps);
  const Vec3 pi = e.bodies().state[0].momentum_body;
  std::printf("  body-frame momentum vs RK4: %.2e relative\n", (pi - pi_rk4).norm() / pi0.norm());
  CHECK((pi - pi_rk4).norm() < 1e-4 * pi0.norm());
  CHECK((pi - pi0).norm() > 0.1 * pi0.norm());  // it did tumble
  double worst_shape = 0;
  for (std::size_t i = 1; i < f.size(); ++i)
    worst_shape = std::max(
        worst_shape,
        std::fabs((e.positions()[i] - e.positions()[0]).norm() - dist0[i - 1]) / dist0[i - 1]);
  CHECK(worst_shape < 1e-12);
}

TEST(colliding_rigid_aggregates_conserve_linear_momentum_and_stay_rigid) {
  auto a = aggregate(16, 3, Vec3(100e-9, 150e-9, 150e-9), 0, Vec3(20, 0, 0));
  auto b = aggregate(16, 4, Vec3(190e-9, 152e-9, 150e-9), 1, Vec3(-20, 0, 0));
  a.insert(a.end(), b.begin(), b.end());
  Film f = make_film(a, 300e-9);
  Engine e(f, rigid_scene(effect::pair_effects));
  auto momentum = [&] {
    Vec3 p = Vec3::Zero();
    for (std::size_t i = 0; i < f.size(); ++i) p += e.mass(i) * e.velocities()[i];
    return p;
  };
  const Vec3 p0 = momentum();
  double scale = 0;
  for (std::size_t i = 0; i < f.size(); ++i) scale += e.mass(i) * e.velocities()[i].norm();
  double contact = 0;
  for (int k = 0; k < 20000; ++k) {
    e.step();
    contact = std::max(contact, e.observe().coordination);
  }
  CHECK(contact > 0);  // they met
  CHECK((momentum() - p0).norm() < 1e-10 * scale);
  // The bodies moved as wholes: the two centres of mass changed velocity.
  CHECK(e.bodies().state[0].velocity.x() < 19.9);
}
