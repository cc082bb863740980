// The physics terms one by one: model check values, tables, derivative of energy, sawtooth,
// rolling torque, bridge law and breakage.
#include <cmath>
#include <cstdint>

#include "cases.hpp"
#include "check.hpp"
#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/dem/hertz_repulsion.hpp"
#include "filmdem/dem/rolling_resistance.hpp"
#include "filmdem/dem/sinter_bridge.hpp"
#include "filmdem/dem/sliding_friction.hpp"
#include "filmdem/dem/wall_contact.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {
const ParticleSizes sizes;
const CapillaryParams cap;
const SolvationParams solv;
double F_cap(double d1, double d2, double r) {
  return AdhesionTable::direct(sizes, cap, solv, d1, d2, r, true, false);
}
double F_solv(double d1, double d2, double r) {
  return AdhesionTable::direct(sizes, cap, solv, d1, d2, r, false, true);
}
double F_nb(double d1, double d2, double r) {
  return AdhesionTable::direct(sizes, cap, solv, d1, d2, r, true, true);
}
double k_n(double d1, double d2) {
  const double R1 = 0.5 * sizes.contact_diameter(d1), R2 = 0.5 * sizes.contact_diameter(d2);
  return hertz_stiffness(F_nb(d1, d2, 0.5 * (d1 + d2)), R1 * R2 / (R1 + R2), sizes.contact_offset);
}
// Distance beyond nominal contact where the meniscus ruptures (F_cap drops to zero).
double rupture(double d) {
  double lo = 0, hi = 2e-9;
  for (int it = 0; it < 50; ++it) {
    const double m = 0.5 * (lo + hi);
    (F_cap(d, d, d + m) < 0 ? lo : hi) = m;
  }
  return lo;
}
}  // namespace

TEST(non_bonded_forces_match_the_model_check_values) {
  // Model notes sec. 2 (RH 0.5), in nN; the notes give three or four digits.
  CHECK_NEAR(F_cap(5e-9, 5e-9, 5e-9) * 1e9, -1.972, 2e-3);
  CHECK_NEAR(F_solv(5e-9, 5e-9, 5e-9) * 1e9, 0.241, 1e-3);
  CHECK_NEAR(F_nb(5e-9, 5e-9, 5e-9) * 1e9, -1.732, 2e-3);
  CHECK_NEAR(F_nb(10e-9, 10e-9, 10e-9) * 1e9, -2.556, 3e-3);
  CHECK_NEAR(F_nb(20e-9, 20e-9, 20e-9) * 1e9, -5.352, 3e-3);
  CHECK_NEAR(F_nb(5e-9, 10e-9, 7.5e-9) * 1e9, -2.344, 3e-3);
  CHECK_REL(k_n(5e-9, 5e-9), 2.627e10, 2e-3);
  CHECK_REL(k_n(10e-9, 10e-9), 2.762e10, 2e-3);
  CHECK_REL(k_n(20e-9, 20e-9), 4.105e10, 2e-3);
  CHECK_REL(k_n(5e-9, 10e-9), 3.088e10, 2e-3);
  CHECK_NEAR(rupture(5e-9) * 1e9, 0.80, 0.01);
  CHECK_NEAR(rupture(10e-9) * 1e9, 0.90, 0.01);
  CHECK_NEAR(rupture(20e-9) * 1e9, 1.09, 0.01);
  // Largest net attraction (pull-off force) of adhesion plus the fitted Hertz repulsion.
  for (auto [d, expect] : {std::pair{5e-9, -1.96}, std::pair{20e-9, -5.58}}) {
    const double R = 0.25 * sizes.contact_diameter(d);  // R* of two equal contact spheres
    double lowest = 0;
    for (double s = -0.3e-9; s < 1.5e-9; s += 0.002e-9) {
      const double overlap = sizes.contact_offset - s;
      const double f = F_nb(d, d, d + s) + (overlap > 0 ? hertz_force(k_n(d, d), R, overlap) : 0.0);
      lowest = std::min(lowest, f);
    }
    CHECK_NEAR(lowest * 1e9, expect, 0.01);
  }
}

TEST(net_force_vanishes_at_nominal_contact_for_several_pairs) {
  for (auto [d1, d2] : {std::pair{5e-9, 5e-9}, std::pair{7e-9, 13e-9}, std::pair{5e-9, 20e-9},
                        std::pair{20e-9, 20e-9}}) {
    const double R1 = 0.5 * sizes.contact_diameter(d1), R2 = 0.5 * sizes.contact_diameter(d2);
    const double reff = R1 * R2 / (R1 + R2), r = 0.5 * (d1 + d2);
    const double overlap = R1 + R2 - r;
    CHECK_NEAR(overlap, sizes.contact_offset, 1e-20);
    const double net = F_nb(d1, d2, r) + hertz_force(k_n(d1, d2), reff, overlap);
    CHECK_NEAR(net, 0.0, 1e-15);
  }
}

TEST(adhesion_table_interpolates_the_direct_model) {
  AdhesionTableParams tp;
  tp.class_width = 0.01e-9;  // classes this narrow: only the interpolation error remains
  const AdhesionTable t(sizes, cap, solv, tp, 10e-9, 10.005e-9, true, true);
  const int pair = t.pair_index(t.classify(10e-9), t.classify(10e-9));
  const double d = t.class_diameter(0);
  double worst = 0;
  for (double s = -0.2e-9; s < 1.4e-9; s += 0.0137e-9)
    worst = std::max(worst, std::fabs(t.force(pair, s) - F_nb(d, d, d + s)));
  CHECK(worst < 0.06e-9);  // 450 points over 2.5 nm; the force changes by up to ~15 nN/nm
  CHECK_NEAR(t.force(pair, 0.0), F_nb(d, d, d), 1e-15);  // s = 0 lies on a table point
  CHECK(std::fabs(t.force(pair, 1.49e-9)) < 1e-11);      // only the solvation tail is left
  CHECK(t.force(pair, 5e-9) == 0.0);                     // beyond the table: no force
  CHECK(std::isfinite(t.force(pair, -3e-9)));            // below: the first value, finite
}

TEST(hertz_force_is_minus_the_energy_derivative) {
  const double k = 2.7e10, R = 2.5e-9;
  for (double delta : {1e-12, 1e-11, 1e-10, 5e-10}) {
    const double h = delta * 1e-4;
    const double dE = (hertz_energy(k, R, delta + h) - hertz_energy(k, R, delta - h)) / (2 * h);
    CHECK_REL(hertz_force(k, R, delta), dE, 1e-6);
  }
}

// The engine evaluates Hertz as C delta^1.5 with C per pair of size classes: the same force as
// k_n sqrt(R* delta) delta with k_n from hertz_stiffness, and C scales with stiffness_scale.
TEST(hertz_constant_form_is_the_stiffness_form) {
  const double F0 = -2.1e-9, R = 2.3e-9, d0 = 0.15e-9;
  HertzParams p;
  const double k = hertz_stiffness(F0, R, d0), C = hertz_constant(p, F0, d0);
  CHECK_REL(C, k * std::sqrt(R), 1e-14);
  for (double delta : {1e-12, 1e-11, 1.5e-10, 5e-10})
    CHECK_REL(hertz_force_from_constant(C, delta), hertz_force(k, R, delta), 1e-14);
  // At delta_0 the repulsion balances the adhesion at nominal contact (the stiffness's definition).
  CHECK_REL(hertz_force_from_constant(C, d0), -F0, 1e-14);
  p.stiffness_scale = 3;
  CHECK_REL(hertz_constant(p, F0, d0), 3 * C, 1e-15);
}

TEST(stick_slip_sawtooth_has_period_half_a_nanometre_and_peak_tau_s_area) {
  const SlidingParams p;
  const double area = contact_area(5e-9, 5e-9, 9.8e-9);
  CHECK_NEAR(area, M_PI * (25e-18 - 4.9e-9 * 4.9e-9), 1e-30);
  const Eigen::Vector3d n(0, 0, 1), v(1.0, 0, 0);
  const double dt = 1e-13;  // slides 0.1 pm per step
  Eigen::Vector3d slip = Eigen::Vector3d::Zero();
  double peak = 0, last_reset = -1;
  std::vector<double> resets;
  for (int s = 1; s <= 30000; ++s) {
    const Eigen::Vector3d f = sliding_force(p, area, n, v, dt, slip);
    peak = std::max(peak, f.norm());
    CHECK(f.x() <= 0);  // opposes the sliding
    if (slip.norm() == 0) {
      resets.push_back(s * dt * v.x());
      last_reset = s;
    }
  }
  CHECK(last_reset > 0 && resets.size() >= 4);
  for (std::size_t k = 1; k < resets.size(); ++k)
    CHECK_NEAR(resets[k] - resets[k - 1], 0.5e-9, 2e-13);
  CHECK_REL(peak, p.shear_strength * area, 1e-9);
}

TEST(rolling_torque_has_magnitude_tau_r_area_effective_radius) {
  const RollingParams p;
  const double area = 3e-18, reff = 2.5e-9;
  const Eigen::Vector3d n(0, 0, 1), w(3e9, 4e9, 0);  // |w| >> w_0: the regularisation is negligible
  const Eigen::Vector3d m = rolling_torque(p, area, reff, n, w);
  CHECK_REL(m.norm(), p.rolling_strength * area * reff, 1e-8);
  CHECK(m.dot(w) < 0);
  // A spin about the normal gives no rolling torque.
  CHECK(rolling_torque(p, area, reff, n, Eigen::Vector3d(0, 0, 5e9)).norm() < 1e-30);
}

TEST(bridge_breaks_in_normal_mode_at_sigma_area_when_pulled) {
  SinterBridgeParams p;
  p.tensile_strength = p.shear_strength = 4.2e9;
  SinterBridge b;
  b.rest_length = 10e-9;
  b.bridge_radius = 0.48 * 5e-9;
  const auto k = bridge_stiffness(p, b.bridge_radius, b.rest_length);
  const double A = M_PI * b.bridge_radius * b.bridge_radius;
  const Eigen::Vector3d n(1, 0, 0), zero = Eigen::Vector3d::Zero();
  double r = b.rest_length, broke_at = 0;
  for (int s = 0; s < 100000 && broke_at == 0; ++s) {
    r += 1e-14;
    sinter_bridge_step(k, b, n, r, 0.0, zero, zero, 1e-13);
    double sigma, tau;
    bridge_stresses(p, b, k.normal * (r - b.rest_length), sigma, tau);
    if (sigma >= p.tensile_strength) broke_at = b.normal_force.norm();
    CHECK(tau == 0 || tau < p.shear_strength);
  }
  CHECK_REL(broke_at, p.tensile_strength * A, 1e-3);
  CHECK_REL(k.normal, p.youngs_modulus * A / b.rest_length, 1e-12);
}

TEST(bridge_breaks_in_tangential_mode_at_tau_area_when_sheared) {
  SinterBridgeParams p;
  p.tensile_strength = p.shear_strength = 4.2e9;
  SinterBridge b;
  b.rest_length = 10e-9;
  b.bridge_radius = 2.4e-9;
  const auto k = bridge_stiffness(p, b.bridge_radius, b.rest_length);
  const double A = M_PI * b.bridge_radius * b.bridge_radius;
  const Eigen::Vector3d n(1, 0, 0), vt(0, 0.1, 0), zero = Eigen::Vector3d::Zero();
  double broke_at = 0;
  for (int s = 0; s < 1000000 && broke_at == 0; ++s) {
    sinter_bridge_step(k, b, n, b.rest_length, 0.0, vt, zero, 1e-13);
    double sigma, tau;
    bridge_stresses(p, b, 0, sigma, tau);
    CHECK(sigma < p.tensile_strength);
    if (tau >= p.shear_strength) broke_at = b.shear_force.norm();
  }
  CHECK_REL(broke_at, p.shear_strength * A, 1e-3);
  CHECK_REL(k.shear, p.shear_modulus() * A / b.rest_length, 1e-12);
}

TEST(break_modes_treat_compression_differently) {
  SinterBridgeParams p;
  SinterBridge b;
  b.bridge_radius = 2e-9;
  b.normal_force = Eigen::Vector3d(5e-8, 0, 0);  // compressive (pushes i away)
  double s1, s2, s3, tau;
  p.break_mode = BreakMode::magnitude;
  bridge_stresses(p, b, -5e-8, s1, tau);
  p.break_mode = BreakMode::tension;
  bridge_stresses(p, b, -5e-8, s2, tau);
  p.break_mode = BreakMode::signed_tension;
  bridge_stresses(p, b, -5e-8, s3, tau);
  CHECK(s1 > 0 && s2 == 0 && s3 < 0);
  CHECK_NEAR(s1, -s3, 1e-3);
}

TEST(bridge_break_bound_never_misses_a_break_and_passes_light_bridges) {
  // bridge_may_break against the exact stresses: random loads from 1% to 300% of either strength,
  // in every break mode and loads aligned with an axis (where L1 and length agree, the bound is
  // tightest). A break the exact stresses call for and the bound rejects would be a changed result.
  SinterBridgeParams p;
  check::Xorshift uniform(12345);  // reproducible, no library dependence
  auto vec = [&](double length, bool axis) {
    Eigen::Vector3d v = axis ? Eigen::Vector3d(0, 0, 1)
                             : Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    return Eigen::Vector3d(length * v.normalized());
  };
  long exact_breaks = 0, light = 0, light_passed = 0;
  for (BreakMode mode : {BreakMode::magnitude, BreakMode::tension, BreakMode::signed_tension})
    for (int t = 0; t < 20000; ++t) {
      p.break_mode = mode;
      SinterBridge b;
      b.bridge_radius = (1 + 4 * uniform()) * 1e-9;
      const double R = b.bridge_radius, A = M_PI * R * R, I = 0.25 * M_PI * R * R * R * R;
      const double level = 0.01 + 3 * uniform() * uniform();  // of the strengths, mostly low
      const bool axis = t % 4 == 0;
      b.normal_force = vec(level * uniform() * p.tensile_strength * A, axis);
      b.bend_moment = vec(level * uniform() * p.tensile_strength * I / R, axis);
      b.shear_force = vec(level * uniform() * p.shear_strength * A, axis);
      b.twist_moment = vec(level * uniform() * p.shear_strength * 2 * I / R, axis);
      const double tension = (uniform() - 0.3) * 2 * b.normal_force.norm();
      double sigma, tau;
      bridge_stresses(p, b, tension, sigma, tau);
      const bool breaks = sigma >= p.tensile_strength || tau >= p.shear_strength;
      const bool may = bridge_may_break(p, b, tension);
      exact_breaks += breaks;
      CHECK(!breaks || may);
      if (level < 0.25) {
        ++light;
        light_passed += may;
      }
    }
  // Both outcomes occur, and the bound lets almost no light bridge through (L1 <= sqrt(3) x
  // length: below 1/(2 sqrt 3) of the strengths, none).
  CHECK(exact_breaks > 1000);
  CHECK(light > 10000 && light_passed == 0);
  // At the strength exactly (an axis-aligned load, L1 = length): the bound says "may".
  SinterBridge edge;
  edge.bridge_radius = 2e-9;
  edge.normal_force = Eigen::Vector3d(p.tensile_strength * M_PI * 4e-18, 0, 0);
  p.break_mode = BreakMode::magnitude;
  double sigma, tau;
  bridge_stresses(p, edge, 0, sigma, tau);
  CHECK(bridge_may_break(p, edge, 0));
}

TEST(wall_contact_follows_hertz_and_coulomb) {
  WallParams p;
  WallHistory h;
  Eigen::Vector3d f, t;
  const double R = 5e-9, delta = 0.1e-9, m = 1e-21;
  const double fn = wall_contact(p, R, m, delta, {0, 0, 1}, Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero(), 1e-13, h, f, t);
  CHECK_REL(fn, 4.0 / 3.0 * p.effective_modulus() * std::sqrt(R * delta) * delta, 1e-12);
  CHECK_REL(p.effective_modulus(), 56e9 / 1.5, 1e-12);
  // Sliding fast along the wall: the friction saturates at mu F_n.
  for (int s = 0; s < 2000; ++s)
    wall_contact(p, R, m, delta, {0, 0, 1}, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(),
                 1e-13, h, f, t);
  CHECK_REL(-f.x(), p.friction * f.z(), 1e-9);
}

TEST(wall_tangential_stiffness_is_mindlins_for_two_equal_bodies) {
  // Mindlin: 1/G* = (2 - nu_1)/G_1 + (2 - nu_2)/G_2, G = Y/(2 (1 + nu)), both sides alike.
  WallParams p;
  p.tangential_damping = false;
  const double G = p.youngs_modulus / (2 * (1 + p.poisson_ratio));
  const double mindlin = 1 / (2 * (2 - p.poisson_ratio) / G);
  CHECK_REL(p.effective_shear(), mindlin, 1e-12);
  CHECK_REL(p.effective_shear(), 56e9 / 9, 1e-12);  // Y/(4 (2 - nu)(1 + nu)) at nu 0.5
  // A small tangential displacement, well below the Coulomb limit: F_t = -8 G* sqrt(R delta) xi.
  WallHistory h;
  Eigen::Vector3d f, t;
  const double R = 5e-9, delta = 0.1e-9, m = 1e-21, dt = 1e-13, v = 1e-3;
  for (int s = 0; s < 10; ++s)
    wall_contact(p, R, m, delta, {0, 0, 1}, Eigen::Vector3d(v, 0, 0), Eigen::Vector3d::Zero(), dt,
                 h, f, t);
  const double xi = 10 * v * dt;
  CHECK_REL(-f.x(), 8 * mindlin * std::sqrt(R * delta) * xi, 1e-9);
  CHECK(-f.x() < p.friction * f.z());
  // With LIGGGHTS' tangential damping the force gains -gamma_t v_t while the contact sticks.
  WallParams damped;
  WallHistory hd;
  Eigen::Vector3d fd;
  for (int s = 0; s < 10; ++s)
    wall_contact(damped, R, m, delta, {0, 0, 1}, Eigen::Vector3d(v, 0, 0), Eigen::Vector3d::Zero(),
                 dt, hd, fd, t);
  const double gamma_t =
      -2 * std::sqrt(5.0 / 6.0) * damped.beta() * std::sqrt(8 * mindlin * std::sqrt(R * delta) * m);
  CHECK_REL(fd.x() - f.x(), -gamma_t * v, 1e-9);
}

TEST(wall_rolling_torque_under_constant_rotation_follows_epsd2) {
  // LIGGGHTS epsd2: M grows by k_r w dt per step, k_r = k_t R^2, k_t = 8 G* sqrt(R delta), until
  // it reaches mu_r R F_n, where it stays; the torque on the sphere is -M.
  WallParams p;
  WallHistory h;
  Eigen::Vector3d f, t;
  const double R = 5e-9, delta = 0.1e-9, m = 1e-21, dt = 1e-13, w = 2e8;
  const Eigen::Vector3d n(0, 0, 1), spin(w, 0, 0);
  const double kr = 8 * p.effective_shear() * std::sqrt(R * delta) * R * R;
  const double fn = 4.0 / 3.0 * p.effective_modulus() * std::sqrt(R * delta) * delta;
  const double cap = p.rolling_friction * R * fn;
  // The contact point moves with -R n x w: let the sphere roll without slipping.
  const Eigen::Vector3d v = spin.cross(-R * n) * -1.0;
  int steps_to_cap = -1;
  for (int s = 1; s <= 4000; ++s) {
    wall_contact(p, R, m, delta, n, v, spin, dt, h, f, t);
    const double expect = std::min(kr * w * dt * s, cap);
    CHECK_REL(h.rolling_torque.x(), expect, 1e-9);
    CHECK_REL(t.x(), -h.rolling_torque.x(), 1e-12);  // no slip: the rolling torque alone
    if (steps_to_cap < 0 && h.rolling_torque.x() >= cap * (1 - 1e-12)) steps_to_cap = s;
  }
  CHECK(steps_to_cap > 10);  // it grows before it saturates
  CHECK_NEAR(steps_to_cap, std::ceil(cap / (kr * w * dt)), 1.0);
  // A spin about the normal is not rolling.
  WallHistory h2;
  wall_contact(p, R, m, delta, n, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, w), dt, h2, f, t);
  CHECK(h2.rolling_torque.norm() == 0);
}

TEST(adhesion_table_classes_are_represented_by_their_members) {
  AdhesionTableParams tp;
  tp.exact_classes = 0;  // force classes by width
  const AdhesionTable t(sizes, cap, solv, tp, std::vector<double>{9.6e-9, 9.8e-9, 10.3e-9}, true,
                        true);
  CHECK(!t.exact() && t.classes() == 2);
  CHECK_REL(t.class_diameter(t.classify(9.6e-9)), 9.7e-9, 1e-12);  // mean of 9.6 and 9.8
  CHECK(t.classify(9.6e-9) == t.classify(9.8e-9));
  CHECK_REL(t.class_diameter(t.classify(10.3e-9)), 10.3e-9, 1e-12);
  // A few distinct diameters (the authors' example: whole nanometres): one class each, exact.
  std::vector<double> dia;
  for (double d : {5, 6, 7, 8, 9, 10, 11, 12, 13, 15, 17, 18, 20})
    for (int k = 0; k < 3; ++k) dia.push_back(d * 1e-9 * (1 + 1e-13 * k));  // text rounding
  const AdhesionTable e(sizes, cap, solv, AdhesionTableParams{}, dia, true, true);
  CHECK(e.exact() && e.classes() == 13);
  for (double d : {5e-9, 12e-9, 20e-9}) CHECK_REL(e.class_diameter(e.classify(d)), d, 1e-12);
  const int p20 = e.pair_index(e.classify(20e-9), e.classify(20e-9));
  CHECK_REL(e.contact_force(p20), F_nb(20e-9, 20e-9, 20e-9), 1e-12);
  const int p5_12 = e.pair_index(e.classify(5e-9), e.classify(12e-9));
  CHECK_REL(e.contact_force(p5_12), F_nb(5e-9, 12e-9, 8.5e-9), 1e-12);
}

TEST(bridge_twist_defect_of_the_authors_code_removes_the_twist_stiffness) {
  // A bridge twisted about its own axis: our law stores -k_twist w dt per step; the authors'
  // non-touching branch scales the axial rate by the centre distance in metres (~2e-8).
  SinterBridgeParams p;
  SinterBridge ours, theirs;
  ours.rest_length = theirs.rest_length = 19.173e-9;
  ours.bridge_radius = theirs.bridge_radius = 0.48 * 9.5e-9;
  const auto k = bridge_stiffness(p, ours.bridge_radius, ours.rest_length);
  const Eigen::Vector3d n(1, 0, 0), zero = Eigen::Vector3d::Zero(), w(1e6, 0, 0);
  BridgeUpdate defect;
  defect.axial_scale = ours.rest_length;
  for (int s = 0; s < 100; ++s) {
    sinter_bridge_step(k, ours, n, ours.rest_length, 0.0, zero, w, 1e-13);
    sinter_bridge_step(k, theirs, n, theirs.rest_length, 0.0, zero, w, 1e-13, defect);
  }
  CHECK_REL(ours.twist_moment.x(), -k.twist * w.x() * 100 * 1e-13, 1e-12);
  CHECK(std::fabs(theirs.twist_moment.x()) < 1e-7 * std::fabs(ours.twist_moment.x()));
  // The twist rate then lands in the bending increment, and each step's projection removes it.
  CHECK(theirs.bend_moment.norm() <= k.bend * w.norm() * 1e-13 * (1 + 1e-9));
}

TEST(incremental_bridge_update_integrates_to_the_total_normal_force) {
  // The authors' incremental normal force, -k_n v_n dt per step, sums to k_n (L0 - r) when the
  // bridge is stretched along a fixed axis.
  SinterBridgeParams p;
  SinterBridge b;
  b.rest_length = 10e-9;
  b.bridge_radius = 2.4e-9;
  const auto k = bridge_stiffness(p, b.bridge_radius, b.rest_length);
  const Eigen::Vector3d n(0, 1, 0), zero = Eigen::Vector3d::Zero();
  BridgeUpdate inc;
  inc.incremental = true;
  const double vn = 0.3, dt = 1e-13;
  double r = b.rest_length;
  for (int s = 0; s < 1000; ++s) {
    r += vn * dt;
    sinter_bridge_step(k, b, n, r, vn, zero, zero, dt, inc);
  }
  CHECK_REL(b.normal_force.y(), k.normal * (b.rest_length - r), 1e-9);
}

TEST(hertz_stiffness_matches_the_authors_published_table) {
  // k_n (N/m2) of the authors' example, include.potential_params_noadhesion (LIGGGHTS-NANO
  // examples/nanoparticleAggregate, `fix p1 ... kn peratomtypepair`): types 1-13 are the nominal
  // diameters below. Row of type 1 (5 nm with each) and the diagonal. Their generator solves the
  // same model with its own root finder; ours agrees to 0.07% on all of them.
  const double d[13] = {5, 6, 7, 8, 9, 10, 11, 12, 13, 15, 17, 18, 20};
  const double with5[13] = {26269847660.5, 27542456333.9, 28599787879.9, 29490898487.3,
                            30233823792.7, 30883865702.4, 31427936418.8, 31938079489.1,
                            32368514561.9, 33099991733.3, 33706180576.5, 33971132805.9,
                            34427847204.5};
  const double same[13] = {26269847660.5, 24397851801.9, 26616731334.5, 28241756692.3,
                           30197365759.9, 27620050530.1, 29181101372.8, 30676752647.9,
                           32117481254.1, 34851508076.6, 37433886549.7, 38670720782.5,
                           41047639335.4};
  for (int k = 0; k < 13; ++k) {
    CHECK_REL(k_n(5e-9, d[k] * 1e-9), with5[k], 1e-3);
    CHECK_REL(k_n(d[k] * 1e-9, d[k] * 1e-9), same[k], 1e-3);
  }
}
