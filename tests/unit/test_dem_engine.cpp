// The engine against analytic dynamics: Hertz impact, bridge oscillations and breaking, a
// cantilever, periodic images, thread-count independence.
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "check.hpp"
#include "dem_fixtures.hpp"
#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;
using namespace filmdem::dem;
using fixtures::make_film;
using fixtures::scene_with;
using fixtures::Sphere;

namespace {
const double d = 10e-9;
double hertz_constant(const Scene& s, double dia) {
  const double fnb =
      AdhesionTable::direct(s.sizes, s.capillary, s.solvation, dia, dia, dia, true, true);
  return -fnb / std::pow(s.sizes.contact_offset, 1.5);
}
}  // namespace

TEST(two_sphere_hertz_impact_matches_the_analytic_solution) {
  const double v = 1.0;  // closing speed
  Scene s = scene_with(effect::hertz, 2e-15);
  const double dc = s.sizes.contact_diameter(d);
  Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0, Vec3(0.5 * v, 0, 0)},
                      {Vec3(100e-9 + dc + 0.002e-9, 100e-9, 100e-9), d, 1, Vec3(-0.5 * v, 0, 0)}});
  Engine e(f, s);
  const double m = e.mass(0), K = hertz_constant(s, d);
  double peak = 0, t_in = -1, t_out = -1;
  for (int step = 0; step < 200000 && t_out < 0; ++step) {
    e.step();
    const double overlap = dc - (e.positions()[1] - e.positions()[0]).norm();
    if (overlap > 0 && t_in < 0) t_in = e.time();
    if (overlap <= 0 && t_in >= 0) t_out = e.time();
    peak = std::max(peak, overlap);
  }
  // F = K delta^1.5, reduced mass m/2: delta_max = (5 m* v^2 / (4 K))^(2/5), t_c = 2.9432
  // delta_max/v.
  const double dmax = std::pow(5 * 0.5 * m * v * v / (4 * K), 0.4);
  CHECK_REL(peak, dmax, 2e-3);
  CHECK_REL(t_out - t_in, 2.9432 * dmax / v, 5e-3);
  // No damping: the spheres leave with the speed they came with.
  CHECK_REL((e.velocities()[0] - e.velocities()[1]).norm(), v, 1e-4);
}

TEST(normal_damping_dissipates_in_proportion_to_g_n) {
  auto loss = [](double g_n) {
    Scene s = scene_with(effect::hertz | effect::damping, 2e-15);
    s.params<NormalDamping>().coefficient = g_n;
    const double dc = s.sizes.contact_diameter(d);
    Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0, Vec3(0.5, 0, 0)},
                        {Vec3(100e-9 + dc + 0.002e-9, 100e-9, 100e-9), d, 1, Vec3(-0.5, 0, 0)}});
    Engine e(f, s);
    const double ke0 = e.observe().kinetic_energy;
    for (int step = 0; step < 60000; ++step) e.step();
    return 1 - e.observe().kinetic_energy / ke0;
  };
  const double a = loss(2e4), b = loss(4e4);
  CHECK(a > 0 && b > a);
  CHECK_NEAR(b / a, 2.0, 0.05);  // weak damping: loss linear in g_n
}

TEST(bridge_axial_oscillation_has_frequency_sqrt_k_over_m_eff) {
  Scene s = scene_with(effect::bridges, 1e-14);
  const double v = 0.5;
  Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0, Vec3(-v, 0, 0)},
                      {Vec3(100e-9 + d, 100e-9, 100e-9), d, 0, Vec3(v, 0, 0)}});
  Engine e(f, s);
  CHECK(e.bridge_state().size() == 1);
  const auto& b = e.bridge_state()[0];
  const double k =
      s.bridge.youngs_modulus * M_PI * b.bridge_radius * b.bridge_radius / b.rest_length;
  const double omega = std::sqrt(k / (0.5 * e.mass(0)));
  std::vector<double> crossings;
  double prev = 0;
  for (int step = 0; step < 200000 && crossings.size() < 7; ++step) {
    e.step();
    const double ext = (e.positions()[1] - e.positions()[0]).norm() - b.rest_length;
    if (step > 0 && (ext > 0) != (prev > 0))
      crossings.push_back(e.time() - 1e-14 * ext / (ext - prev));
    prev = ext;
  }
  CHECK(crossings.size() == 7);
  const double period = (crossings[6] - crossings[0]) / 3;
  CHECK_REL(period, 2 * M_PI / omega, 2e-3);
}

TEST(bridge_pulled_apart_breaks_where_and_when_the_undamped_oscillator_reaches_sigma_area) {
  // Two bridged spheres flying apart along their axis, with only the bridge acting: the
  // extension follows x(t) = x_max sin(w t), x_max = v_rel / w, w = sqrt(k / m_eff), and the
  // bridge breaks in normal mode once k x / A reaches sigma_B, at t_b = asin(x_b / x_max) / w,
  // x_b = sigma_B A / k. From then on the pair carries no load: the relative speed keeps
  // sqrt(v_rel^2 - k x_break^2 / m_eff). Both bridge loops: our law (the lanes) and the authors'
  // incremental normal force (the conventions' loop).
  for (const bool incremental : {false, true}) {
    const double dt = 1e-14, sigma_b = 1e9;
    Scene s = scene_with(effect::bridges, dt);
    s.bridge.tensile_strength = s.bridge.shear_strength = sigma_b;
    s.bridge.incremental_loads = incremental;
    Film f0 =
        make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0}, {Vec3(100e-9 + d, 100e-9, 100e-9), d, 0}});
    Engine probe(f0, s);
    CHECK(probe.bridge_state().size() == 1);
    const auto& b0 = probe.bridge_state()[0];
    const double A = M_PI * b0.bridge_radius * b0.bridge_radius;
    const double k = s.bridge.youngs_modulus * A / b0.rest_length;
    const double m_eff = 0.5 * probe.mass(0), omega = std::sqrt(k / m_eff);
    const double x_b = sigma_b * A / k, x_max = 2 * x_b, v_rel = x_max * omega;
    Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0, Vec3(-0.5 * v_rel, 0, 0)},
                        {Vec3(100e-9 + d, 100e-9, 100e-9), d, 0, Vec3(0.5 * v_rel, 0, 0)}});
    Engine e(f, s);
    const double period = 2 * M_PI / omega;
    for (int step = 0; e.time() < 0.5 * period && step < 1000000; ++step) e.step();
    const SinterBridge& b = e.bridge_state()[0];
    CHECK(b.status == BridgeStatus::broken_normal);
    CHECK(e.observe().bridges_broken_normal == 1 && e.observe().bridges_intact == 0);
    const double t_b = std::asin(x_b / x_max) / omega;  // pi / 6 w
    CHECK(std::fabs(b.break_time - t_b) < 2 * dt);
    // The stress that broke it: sigma_B, overshot by at most one step's stretch.
    CHECK(b.break_sigma >= sigma_b);
    CHECK(b.break_sigma - sigma_b < 2 * k * v_rel * dt / A);
    const double x_break = b.break_sigma * A / k;
    const double v_after = (e.velocities()[1] - e.velocities()[0]).x();
    // (5e-3: the step before the break gives half a kick of the bridge's force that a continuous
    // release would give in full, about w dt / 2 cos(w t_b) = 1.7e-3 here.)
    CHECK_REL(v_after * v_after, v_rel * v_rel - k * x_break * x_break / m_eff, 5e-3);
    // Unloaded after the break: the centre of mass at rest, the spheres in uniform motion.
    CHECK(e.forces()[0].norm() == 0 && e.forces()[1].norm() == 0);
    CHECK((e.velocities()[0] + e.velocities()[1]).norm() < 1e-12 * v_rel);
    CHECK((b.break_position - Vec3(100e-9 + 0.5 * d, 100e-9, 100e-9)).norm() < 1e-15);
  }
}

TEST(bridge_twist_oscillation_for_both_rotation_measures) {
  for (auto mode : {BridgeRotation::potyondy_cundall, BridgeRotation::authors}) {
    Scene s = scene_with(effect::bridges, 1e-14);
    s.bridge.rotation = mode;
    const double w = 1e8;
    Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), d, 0, Vec3::Zero(), Vec3(w, 0, 0)},
                        {Vec3(100e-9 + d, 100e-9, 100e-9), d, 0, Vec3::Zero(), Vec3(-w, 0, 0)}});
    Engine e(f, s);
    const auto& b = e.bridge_state()[0];
    const double G = s.bridge.shear_modulus(), J = 0.5 * M_PI * std::pow(b.bridge_radius, 4);
    const double kt = G * J / b.rest_length;
    // Relative twist phi = theta_i - theta_j: I phi'' = -2 kt phi (pc) or -2 kt (R / L) phi
    // (authors).
    const double factor = mode == BridgeRotation::authors ? 0.5 * d / b.rest_length : 1.0;
    const double omega = std::sqrt(2 * kt * factor / e.inertia(0));
    std::vector<double> crossings;
    double prev = w;
    for (int step = 0; step < 400000 && crossings.size() < 5; ++step) {
      e.step();
      const double wx = e.angular_velocities()[0].x();
      if ((wx > 0) != (prev > 0)) crossings.push_back(e.time());
      prev = wx;
    }
    CHECK(crossings.size() == 5);
    CHECK_REL((crossings[4] - crossings[0]) / 2, 2 * M_PI / omega, 3e-3);
  }
}

TEST(bridged_pair_in_rigid_rotation_keeps_its_angular_momentum_only_with_consistent_arms) {
  // Two bridged spheres turning rigidly about their midpoint. Our lever arms divide r, so the
  // contact points move together and the shear load is zero; the total torque of a shear pair is
  // (r - l_i - l_j) n x F_s, zero for them. The authors' arms (the DEM radii, summing to r + 0.15
  // nm) see a slip of 0.15 nm x w and change the angular momentum.
  auto run = [](bool dem_arms, double& shear) {
    Scene s = scene_with(effect::bridges, 1e-14);
    s.bridge.dem_lever_arms = dem_arms;
    const double w = 1e8, c = 100e-9;
    const Vec3 spin(0, 0, w);
    Film f = make_film({{Vec3(c - 0.5 * d, c, c), d, 0, spin.cross(Vec3(-0.5 * d, 0, 0)), spin},
                        {Vec3(c + 0.5 * d, c, c), d, 0, spin.cross(Vec3(0.5 * d, 0, 0)), spin}});
    Engine e(f, s);
    auto momentum = [&] {
      Vec3 L = Vec3::Zero();
      for (std::size_t i = 0; i < 2; ++i)
        L += e.mass(i) * e.positions()[i].cross(e.velocities()[i]) +
             e.inertia(i) * e.angular_velocities()[i];
      return L;
    };
    const Vec3 L0 = momentum();
    shear = 0;
    for (int step = 0; step < 20000; ++step) {
      e.step();
      shear = std::max(shear, e.bridge_state()[0].shear_force.norm());
    }
    return (momentum() - L0).norm() / L0.norm();
  };
  double shear_ours, shear_dem;
  const double drift_ours = run(false, shear_ours), drift_dem = run(true, shear_dem);
  CHECK(drift_ours < 1e-11);  // round-off (7e-14 here)
  CHECK(drift_dem > 1e-8);    // 1.1e-7 after 0.02 rad
  CHECK(shear_ours < 1e-3 * shear_dem);
}

TEST(bridged_chain_bends_like_a_cantilever) {
  // Eight bridged primaries in a row, the first clamped, a small load at the tip (pc rotation
  // measure: bending stiffness E I / L0 per bridge, shear G A / L0).
  Scene s = scene_with(effect::bridges | effect::drag);
  s.bridge.rotation = BridgeRotation::potyondy_cundall;
  s.drag_coefficient = 5e-12;
  const int N = 8;
  std::vector<Sphere> chain;
  for (int k = 0; k < N; ++k) chain.push_back({Vec3(50e-9 + k * d, 100e-9, 100e-9), d, 0});
  Engine e(make_film(chain), s);
  CHECK(e.bridge_state().size() == N - 1);
  e.freeze(0);
  const double F = 1e-11;
  e.set_external_force(N - 1, Vec3(0, 0, F));
  for (int step = 0; step < 400000; ++step) e.step();
  const double deflection = e.positions()[N - 1].z() - 100e-9;
  const auto& b = e.bridge_state()[0];
  const double Rb = b.bridge_radius, A = M_PI * Rb * Rb, I = 0.25 * M_PI * std::pow(Rb, 4);
  const double L = (N - 1) * d;
  // Euler-Bernoulli plus the shear (Timoshenko) term; the discrete joints add (1 - 1/(4 M^2)).
  const double M = N - 1;
  const double expected =
      F * L * L * L / (3 * s.bridge.youngs_modulus * I) * (1 - 1 / (4 * M * M)) +
      F * L / (s.bridge.shear_modulus() * A);
  CHECK_REL(deflection, expected, 0.02);
  CHECK(e.velocities()[N - 1].norm() < 1e-4);  // settled
}

TEST(bridged_pair_across_the_periodic_seam_matches_the_pair_inside) {
  auto run = [](double x0) {
    Scene s = scene_with(effect::bridges | effect::hertz | effect::sliding | effect::rolling |
                         effect::damping);
    Film f = make_film({{Vec3(x0, 100e-9, 100e-9), d, 0, Vec3(-0.3, 0.2, 0.1), Vec3(1e8, 0, 2e8)},
                        {Vec3(x0 + d, 100e-9, 100e-9), d, 0, Vec3(0.3, -0.1, 0), Vec3(0, -1e8, 0)}},
                       200e-9, true);
    Engine e(f, s);
    for (int step = 0; step < 3000; ++step) e.step();
    Vec3 rel = e.positions()[1] - e.positions()[0];
    rel.x() -= 200e-9 * std::round(rel.x() / 200e-9);
    return std::make_pair(rel, e.velocities()[0]);
  };
  const auto inside = run(100e-9), seam = run(200e-9 - 0.5 * d);
  CHECK((inside.first - seam.first).norm() < 1e-9 * d);
  CHECK((inside.second - seam.second).norm() < 1e-9);
}

TEST(forces_do_not_depend_on_the_thread_count) {
  // 1,152 primaries in blocks of at least 256: the pair loop, the per-particle sums and the list
  // build split into one block per thread, so 1 and 2 threads take different paths and only the
  // fixed sum order makes them agree. Aggregates of three lattice columns give bridges too.
  std::vector<Sphere> sp;
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 12; ++b)
      for (int c = 0; c < 8; ++c)
        sp.push_back({Vec3(5e-9 + a * 10.4e-9, 5e-9 + b * 10.4e-9, 10e-9 + c * 10.45e-9),
                      d + 0.3e-9 * ((a + b + c) % 3), (a / 3) * 12 + b,
                      Vec3(0.1 * (a - 5.5), 0.05 * (b - 5.5), -0.02 * c)});
  struct State {
    std::vector<Vec3> x, f, t;
  };
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Engine e(make_film(sp, 12 * 10.4e-9, true),
             scene_with(effect::all_effects & ~effect::walls & ~effect::drag));
    e.set_min_primaries_per_block(256);
    for (int step = 0; step < 300; ++step) e.step();
    return State{e.positions(), e.forces(), e.torques()};
  };
  const State a = run(1), b = run(2);
  long differ = 0, touched = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    differ += !(a.x[i] == b.x[i]) + !(a.f[i] == b.f[i]) + !(a.t[i] == b.t[i]);
    touched += a.f[i].squaredNorm() > 0;
  }
  CHECK_EQ(differ, 0L);
  CHECK(touched > static_cast<long>(a.x.size()) / 2);  // forces act on most primaries
  omp_set_num_threads(2);
}

TEST(coincident_particles_are_a_clear_error_not_nan) {
  Film f = make_film(
      {{Vec3(100e-9, 100e-9, 100e-9), d, 0}, {Vec3(100e-9, 100e-9, 100e-9 + 1e-13), d, 0}});
  CHECK_THROWS(Engine(f, scene_with(effect::bridges | effect::hertz)), DataError);
  Film g = make_film(
      {{Vec3(100e-9, 100e-9, 100e-9), d, 0}, {Vec3(100e-9, 100e-9, 100e-9 + 1e-13), d, 1}});
  CHECK_THROWS(Engine(g, scene_with(effect::hertz)), DataError);
}

TEST(sphere_bounces_off_a_wall_as_the_hertz_mindlin_law_predicts) {
  // The rebound speed from an independent RK4 integration of m x'' = F_n(x, x') with the same law
  // (the LIGGGHTS damping gives the set e = 0.1 only for a linear spring; for Hertz it is higher).
  Scene s = scene_with(effect::walls, 1e-14);
  const double R = 0.5 * s.sizes.contact_diameter(d), v0 = 1.0;
  Film f = make_film({{Vec3(50e-9, 50e-9, R + 0.01e-9), d, 0, Vec3(0, 0, -v0)}});
  f.box.periodic = {true, true, false};
  f.box.edges = Vec3(100e-9, 100e-9, 100e-9);
  s.wall_lower = 1e-30;  // explicit walls (both zero would mean "around the film")
  s.wall_upper = 100e-9;
  Engine e(f, s);
  for (int step = 0; step < 20000; ++step) e.step();
  const double vz = e.velocities()[0].z();
  const double m = e.mass(0), Y = s.wall.effective_modulus(), beta = s.wall.beta();
  auto accel = [&](double delta, double rate) {  // rate = d(delta)/dt = -v_n
    if (delta <= 0) return 0.0;
    const double sn = 2 * Y * std::sqrt(R * delta);
    const double fn = 4.0 / 3.0 * Y * std::sqrt(R * delta) * delta -
                      2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(sn * m) * rate;
    return -std::max(fn, 0.0) / m;  // d2(delta)/dt2
  };
  double delta = 0, rate = v0;
  const double h = 1e-16;
  while (delta >= 0) {
    const double k1x = rate, k1v = accel(delta, rate);
    const double k2x = rate + 0.5 * h * k1v,
                 k2v = accel(delta + 0.5 * h * k1x, rate + 0.5 * h * k1v);
    const double k3x = rate + 0.5 * h * k2v,
                 k3v = accel(delta + 0.5 * h * k2x, rate + 0.5 * h * k2v);
    const double k4x = rate + h * k3v, k4v = accel(delta + h * k3x, rate + h * k3v);
    delta += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    rate += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  CHECK(vz > 0 && vz < v0);
  CHECK_REL(vz, -rate, 0.01);
  CHECK(e.observe().pressure_lower == 0);  // it has left the wall
}

TEST(a_sphere_that_leaves_a_wall_forgets_its_wall_history) {
  // An oblique, spinning sphere slips and rolls on the lower wall while it touches it: its wall
  // history (slip, rolling torque) is in the checkpoint; once it has left, no trace of it is.
  // Unclamped, the normal force stays non-zero up to the last step of contact, and so does the
  // history (clamped, the damping takes the force and with it the history to zero first).
  Scene s = scene_with(effect::walls, 1e-14);
  s.wall.clamp_normal_force = false;
  const double R = 0.5 * s.sizes.contact_diameter(d);
  Film f = make_film({{Vec3(50e-9, 50e-9, R + 0.01e-9), d, 0, Vec3(0.3, -0.2, -1.0)}});
  f.angular_velocity = {Vec3(2e8, 1e8, -3e8)};
  f.box.periodic = {true, true, false};
  f.box.edges = Vec3(100e-9, 100e-9, 100e-9);
  s.wall_lower = 1e-30;
  s.wall_upper = 100e-9;
  Engine e(f, s);
  auto wall_rows = [&] {
    const Film c = e.checkpoint_state();
    return c.extras.at(key::engine_wall_history).dims[0];
  };
  long touching_steps = 0, rows_while_touching = 0;
  for (int step = 0; step < 20000; ++step) {
    e.step();
    if (e.observe().pressure_lower > 0 && step % 50 == 0) {
      ++touching_steps;
      rows_while_touching += wall_rows();
    }
  }
  CHECK(touching_steps > 0);
  CHECK_EQ(rows_while_touching, touching_steps);  // one row (the lower wall) at each
  CHECK(e.observe().pressure_lower == 0);
  CHECK_EQ(wall_rows(), std::int64_t{0});
}

TEST(state_of_an_open_box_always_holds_its_particles) {
  // Along open axes state() sizes the box to the particles; offset + edge must not round below
  // the highest particle (it did, and the next stage rejected the film).
  long failures = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    CounterRng rng(seed, 3, 0);
    std::vector<Sphere> s;
    for (int k = 0; k < 3; ++k)
      s.push_back({Vec3(-50e-9 + 50e-9 * k + 10e-9 * rng.uniform(),
                        -50e-9 + 50e-9 * k + 10e-9 * rng.uniform(),
                        -50e-9 + 50e-9 * k + 10e-9 * rng.uniform()),
                   10e-9, k});
    // A 1 nm box inside the cluster: state() must widen it on both sides from the particles.
    Film f = make_film(s, 1e-9, false);
    Engine e(f, scene_with(effect::hertz));
    e.step();
    const std::string path = "/tmp/filmdem_test_open_box_" + std::to_string(getpid()) + ".h5";
    write_film(path, e.state());
    try {
      read_film(path, ReadOptions{});
    } catch (const DataError&) {
      ++failures;
    }
    std::remove(path.c_str());
  }
  CHECK(failures == 0);
}
