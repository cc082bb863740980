// Hard cases that must stay numerically stable: stiff and mixed bridges over long runs, big
// overlaps, table edges, fast seam crossings, a stack squeezed to 10 MPa, and clean failure.
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "dem_fixtures.hpp"
#include "filmdem/aggregation.hpp"
#include "filmdem/error.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;
using namespace filmdem::dem;
using fixtures::make_film;
using fixtures::scene_with;
using fixtures::Sphere;

namespace {
// An aggregate of 13 equal primaries (gen-aggregates' algorithm) with random velocities.
Film aggregate_film(double diameter, std::uint64_t seed) {
  AggregationParams p;
  p.diameter_median = p.diameter_min = p.diameter_max = diameter;
  p.diameter_gsd = 1.0;
  const Aggregate a = build_aggregate(p, seed, 0, 13);
  std::vector<Sphere> s;
  CounterRng rng(seed, 7, 0);
  for (std::size_t i = 0; i < a.position.size(); ++i)
    s.push_back({a.position[i] + Vec3(150e-9, 150e-9, 150e-9), 2 * a.radius[i], 0,
                 Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.5,
                 Vec3(rng.normal(), rng.normal(), rng.normal()) * 5e7});
  return make_film(s, 300e-9);
}

double relative_energy_drift(Engine& e, long steps) {
  const double e0 = e.observe().kinetic_energy + e.bridge_energy();
  double worst = 0;
  for (long s = 0; s < steps; ++s) {
    e.step();
    if (s % 1000 == 999) {
      const double en = e.observe().kinetic_energy + e.bridge_energy();
      worst = std::max(worst, std::fabs(en - e0) / e0);
    }
  }
  return worst;
}
}  // namespace

TEST(undamped_bridged_aggregates_conserve_energy_over_1e5_steps) {
  // Smallest and largest primaries, the paper's E_B and a stiff-strength variant at 15 GPa.
  for (double dia : {5e-9, 20e-9})
    for (double E : {56e9, 15e9}) {
      // The pc rotation measure is the one conjugate to the bridge moments (energy-consistent); the
      // authors' (R_i w_i - R_j w_j)/L stores about half the work done and cannot conserve energy.
      Scene s = scene_with(effect::bridges);
      s.bridge.rotation = BridgeRotation::potyondy_cundall;
      s.bridge.youngs_modulus = E;
      s.bridge.tensile_strength = s.bridge.shear_strength = 15e9;
      Engine e(aggregate_film(dia, 3), s);
      CHECK(e.bridge_state().size() >= 12);
      const double drift = relative_energy_drift(e, 100000);
      std::printf("  d = %g nm, E_B = %g GPa: largest relative energy drift %.2e\n", dia * 1e9,
                  E * 1e-9, drift);
      CHECK(drift < 0.02);
      CHECK(e.observe().bridges_broken_normal + e.observe().bridges_broken_tangential == 0);
    }
}

TEST(mixed_5_and_20_nm_bridge_stays_stable) {
  Scene s = scene_with(effect::bridges);
  s.bridge.rotation = BridgeRotation::potyondy_cundall;
  Film f = make_film(
      {{Vec3(100e-9, 100e-9, 100e-9), 5e-9, 0, Vec3(0.3, 0.5, 0), Vec3(2e8, 0, -1e8)},
       {Vec3(100e-9 + 12.5e-9, 100e-9, 100e-9), 20e-9, 0, Vec3(0, -0.1, 0.2), Vec3(0, 1e7, 0)}});
  Engine e(f, s);
  CHECK(e.bridge_state().size() == 1);
  const double drift = relative_energy_drift(e, 100000);
  std::printf("  5/20 nm bridge: largest relative energy drift %.2e\n", drift);
  CHECK(drift < 0.02);
  const double r = (e.positions()[1] - e.positions()[0]).norm();
  CHECK(std::fabs(r - 12.5e-9) < 0.5e-9);
}

TEST(initial_overlaps_of_several_tenths_of_a_nanometre_resolve) {
  Scene s = scene_with(effect::all_effects & ~effect::walls & ~effect::bridges);
  const double dc = s.sizes.contact_diameter(10e-9);
  Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), 10e-9, 0},
                      {Vec3(100e-9 + dc - 0.5e-9, 100e-9, 100e-9), 10e-9, 1}});
  Engine e(f, s);
  for (int step = 0; step < 40000; ++step) e.step();
  const double r = (e.positions()[1] - e.positions()[0]).norm();
  CHECK(std::isfinite(r));
  CHECK(r > dc - 0.3e-9 && r < dc + 0.5e-9);  // pushed out towards the adhesive equilibrium
}

TEST(forces_stay_finite_at_the_table_edges) {
  Scene s = scene_with(effect::capillary | effect::solvation | effect::hertz);
  auto force_on_0 = [&](double sep) {
    Film f = make_film(
        {{Vec3(100e-9, 100e-9, 100e-9), 10e-9, 0}, {Vec3(110e-9 + sep, 100e-9, 100e-9), 10e-9, 1}});
    return Engine(f, s).forces()[0];
  };
  // At the table's far end the adhesion has decayed to nothing (its nN scale times < 1e-3).
  for (double sep : {s.table.s_max - 1e-15, s.table.s_max + 1e-15}) {
    const Vec3 f = force_on_0(sep);
    CHECK(f.allFinite());
    CHECK(f.norm() < 1e-12);
  }
  // Below the table's near end Hertz repulsion takes over: pointing away from the partner (-x),
  // of the scale 4/3 E* sqrt(R*) delta^1.5 for 10 nm TiO2 spheres at 1-1.5 nm (tens of nN),
  // growing with the overlap.
  const Vec3 near = force_on_0(s.table.s_min - 0.2e-9), deep = force_on_0(-1.5e-9);
  CHECK(near.allFinite() && deep.allFinite());
  CHECK(near.x() < -1e-9 && near.x() > -1e-6);
  CHECK(deep.x() < near.x() && deep.x() > -1e-6);
  CHECK(std::fabs(near.y()) < 1e-20 && std::fabs(deep.z()) < 1e-20);  // central
  // Just inside and just outside the table end the force differs by the tiny solvation tail only.
  auto fx = [&](double sep) {
    Film f = make_film(
        {{Vec3(100e-9, 100e-9, 100e-9), 10e-9, 0}, {Vec3(110e-9 + sep, 100e-9, 100e-9), 10e-9, 1}});
    return Engine(f, s).forces()[0].x();
  };
  CHECK(std::fabs(fx(s.table.s_max - 1e-13) - fx(s.table.s_max + 1e-13)) < 1e-11);
}

TEST(fast_bridged_pair_crosses_the_seam_many_times_intact) {
  // 200 m/s through a 60 nm periodic cell (33 crossings) against the same pair in a 10 um cell that
  // it never leaves: the bridge and contact must not notice the seam.
  auto run = [](double L, double& distance, Vec3& momentum, long& intact) {
    Scene s = scene_with(effect::bridges | effect::hertz | effect::sliding | effect::rolling);
    Film f = make_film({{Vec3(30e-9, 30e-9, 30e-9), 10e-9, 0, Vec3(200, 30, 0), Vec3(0, 0, 1e9)},
                        {Vec3(40e-9, 30e-9, 30e-9), 10e-9, 0, Vec3(200, 30, 0)}},
                       L, true);
    Engine e(f, s);
    for (int step = 0; step < 20000; ++step) e.step();
    Vec3 dlt = e.positions()[1] - e.positions()[0];
    dlt.x() -= L * std::round(dlt.x() / L);
    dlt.y() -= L * std::round(dlt.y() / L);
    distance = dlt.norm();
    momentum = e.velocities()[0] * e.mass(0) + e.velocities()[1] * e.mass(1);
    intact = e.observe().bridges_intact;
    for (const Vec3& x : e.positions()) CHECK(x.x() > -L && x.x() < 2 * L);  // wrapped
  };
  double da, db;
  Vec3 pa, pb;
  long ia, ib;
  run(60e-9, da, pa, ia);
  run(10e-6, db, pb, ib);
  CHECK(ia == 1 && ib == 1);
  CHECK(std::fabs(da - db) < 1e-6 * 10e-9);
  CHECK((pa - pb).norm() <= 1e-6 * pb.norm());
}

TEST(stack_squeezed_between_walls_to_10_MPa_stays_sane) {
  // A 3 x 3 x 4 simple-cubic stack of bridged 10 nm primaries in a 30 nm periodic cell.
  Scene s = scene_with(effect::all_effects & ~effect::drag);
  s.wall_upper_velocity = -5.0;
  std::vector<Sphere> sp;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 4; ++c)
        sp.push_back({Vec3(5e-9 + a * 10e-9, 5e-9 + b * 10e-9, 6e-9 + c * 10e-9), 10e-9, 0});
  Film f = make_film(sp, 30e-9, true);
  Engine e(f, s);
  Observables o = e.observe();
  long steps = 0;
  while (o.pressure_upper < 10e6 && steps < 400000) {
    e.step();
    if (++steps % 100 == 0) o = e.observe();
  }
  CHECK(o.pressure_upper >= 10e6);
  for (const Vec3& x : e.positions()) CHECK(x.allFinite());
  // Hold the wall and let the stack settle: the two walls then carry the same load.
  e.set_wall_velocity(0);
  e.set_drag(1e-11);
  for (int step = 0; step < 40000; ++step) e.step();
  o = e.observe();
  CHECK(o.pressure_upper > 1e6);
  CHECK_REL(o.pressure_lower, o.pressure_upper, 0.05);
}

TEST(an_unstable_run_stops_with_a_clear_error) {
  Scene s = scene_with(effect::bridges | effect::hertz, 2e-11);  // far beyond the stability limit
  Film f = make_film({{Vec3(100e-9, 100e-9, 100e-9), 10e-9, 0, Vec3(-20, 0, 0)},
                      {Vec3(110e-9, 100e-9, 100e-9), 10e-9, 0, Vec3(20, 0, 0)}});
  Engine e(f, s);
  CHECK(e.stability_limit() < 2e-11);
  CHECK_THROWS(e.run(5000), DataError);
}
