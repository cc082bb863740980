// The protocol stages and exact continuation: a split run equals an unsplit one bit for bit; a
// small deposited film equilibrates, compacts to a target within one observation interval and
// releases; the wall pressure equals the particle-wall forces (Newton's third law).
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "check.hpp"
#include "dem_fixtures.hpp"
#include "filmdem/dem/protocol.hpp"
#include "filmdem/dem/stage.hpp"
#include "filmdem/deposition.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {
// A deposited film of small aggregates (13-20 primaries of 8-12 nm) in a 100 nm periodic box.
Film small_film(long primaries, std::uint64_t seed = 3) {
  AggregationParams ap;
  ap.size_min = 13;
  ap.size_max = 20;
  ap.size_median = 16;
  ap.diameter_min = 8e-9;
  ap.diameter_max = 12e-9;
  GeneratedSource src(ap, seed);
  DepositionParams dp;
  dp.box_x = dp.box_y = 100e-9;
  dp.target_primaries = primaries;
  DepositionSummary sum;
  return deposit(std::ref(src), src.max_radius(), dp, seed, true, sum);
}

std::string temp_path(const char* name) {
  return "/tmp/filmdem_test_" + std::to_string(getpid()) + "_" + name + ".h5";
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

// Runs one protocol stage on `e` with observations every `every` steps.
StageState stage(Engine& e, StageKind kind, const ProtocolParams& p, Film& film, long every,
                 double target = 0) {
  StageState st = begin_stage(e, kind, p, target);
  StageOptions so;
  so.quiet = true;
  so.observe_every = every;
  so.first_step = st.start_step;
  so.steps = stage_max_steps(e, Scene{}, st, p);
  run_stage(e, so, film, {}, [&](const Observables& o) { return stage_done(e, st, p, film, o); });
  return st;
}
}  // namespace

void split_run_equals_unsplit_run(AggregateModel model);
void protocol_runs(AggregateModel model);

TEST(a_run_split_by_a_checkpoint_file_equals_the_unsplit_run_bitwise) {
  for (const auto model : {AggregateModel::elastic, AggregateModel::rigid})
    split_run_equals_unsplit_run(model);
}

TEST(small_film_equilibrates_compacts_to_target_and_releases_for_each_variant) {
  for (const auto model : {AggregateModel::elastic, AggregateModel::rigid, AggregateModel::none})
    protocol_runs(model);
}

void split_run_equals_unsplit_run(AggregateModel model) {
  Scene s;
  s.effects = effect::all_effects & ~effect::drag;
  s.aggregate_model = model;
  s.wall_upper_velocity = -10.0;  // the wall reaches the film: wall history is part of the state
  const Film f = small_film(300);
  omp_set_num_threads(1);
  Engine whole(f, s);
  double wall_force = 0;
  for (int k = 0; k < 3000; ++k) {
    whole.step();
    if (k % 50 == 0) wall_force = std::max(wall_force, whole.observe().force_upper);
  }
  // Split at a step that is not a neighbour-list rebuild, continue on two threads.
  Engine first(f, s);
  for (int k = 0; k < 1733; ++k) first.step();
  const std::string path = temp_path("ck");
  write_film(path, first.checkpoint_state());
  omp_set_num_threads(2);
  Engine second(read_film(path, ReadOptions{}), s);
  std::remove(path.c_str());
  CHECK(second.restored());
  for (int k = 1733; k < 3000; ++k) second.step();
  CHECK(wall_force > 0);
  CHECK(same_bits(whole.positions(), second.positions()));
  CHECK(same_bits(whole.velocities(), second.velocities()));
  CHECK(same_bits(whole.angular_velocities(), second.angular_velocities()));
  CHECK(whole.upper_wall() == second.upper_wall());
  const auto &ba = whole.bridge_state(), &bb = second.bridge_state();
  CHECK(ba.size() == bb.size() && (!ba.empty() || model != AggregateModel::elastic));
  bool bridges_same = ba.size() == bb.size();
  for (std::size_t b = 0; bridges_same && b < ba.size(); ++b)
    bridges_same = ba[b].shear_force == bb[b].shear_force &&
                   ba[b].bend_moment == bb[b].bend_moment && ba[b].status == bb[b].status;
  CHECK(bridges_same);
  // Without the engine state (a plain film) the continuation is only close, not identical:
  // the test above would notice a checkpoint that lost it.
  omp_set_num_threads(1);
  Engine plain(first.state(), s);
  CHECK(!plain.restored());
  for (int k = 1733; k < 3000; ++k) plain.step();
  CHECK(!same_bits(whole.positions(), plain.positions()));
  omp_set_num_threads(2);
}

void protocol_runs(AggregateModel model) {
  const Film f0 = small_film(400);
  {
    Scene s;
    s.aggregate_model = model;
    ProtocolParams p;
    p.ke_window = 2e-9;
    p.wall_speed = 10;
    p.release_height = 10e-9;
    p.steady_time = 2e-9;
    p.porosity_tolerance = 2e-3;
    Film film = f0;
    const long every = 200;
    // Equilibrate: the kinetic energy the adhesion releases is drained by the drag.
    Engine eq(film, stage_scene(s, StageKind::equilibrate));
    StageState st = stage(eq, StageKind::equilibrate, p, film, every);
    CHECK(st.converged);
    const auto& ke = film.observables.at("kinetic_energy").value;
    double peak = 0;
    for (double k : ke) peak = std::max(peak, k);
    CHECK(peak > 0);
    CHECK(ke.back() < 0.1 * peak);
    // Compact to 1 MPa: the stage ends at the first observation at or above the target.
    Film eq_film = eq.checkpoint_state();
    eq_film.observables = film.observables;
    Engine cp(eq_film, stage_scene(s, StageKind::compact));
    CHECK(cp.restored());
    const double target = 1e6;
    st = stage(cp, StageKind::compact, p, eq_film, every, target);
    CHECK(st.converged);
    const auto& pu = eq_film.observables.at("pressure_upper");
    const std::size_t n = pu.value.size();
    CHECK(pu.value[n - 1] >= target);
    CHECK(pu.value[n - 2] < target);
    CHECK(pu.step[n - 1] - pu.step[n - 2] == every);
    const double phi_compacted = eq_film.observables.at("porosity_film").value.back();
    const double phi_start = film.observables.at("porosity_film").value.back();
    CHECK(phi_compacted < phi_start);
    // Release: the film springs back a little, and its porosity settles.
    Film c_film = cp.checkpoint_state();
    c_film.observables = eq_film.observables;
    Engine rl(c_film, stage_scene(s, StageKind::release));
    const double turning = rl.upper_wall();
    st = stage(rl, StageKind::release, p, c_film, every);
    CHECK(st.converged);
    CHECK_NEAR(rl.upper_wall(), turning + p.release_height, 1e-15);
    const auto& phi = c_film.observables.at("porosity_film");
    std::printf("  %s: porosity %.4f -> compacted %.4f -> released %.4f\n",
                model == AggregateModel::rigid  ? "rigid"
                : model == AggregateModel::none ? "single"
                                                : "elastic",
                phi_start, phi_compacted, phi.value.back());
    // Bent bridges spring back; rigid bodies and single primaries at least do not sink further.
    if (model == AggregateModel::elastic) CHECK(phi.value.back() > phi_compacted);
    CHECK(phi.value.back() > phi_compacted - p.porosity_tolerance);
    CHECK(phi.value.back() < phi_start);
    double lo = 1e300, hi = -1e300;
    for (std::size_t r = 0; r < phi.value.size(); ++r)
      if (phi.time[r] >= phi.time.back() - p.steady_time * (1 - 1e-9)) {
        lo = std::min(lo, phi.value[r]);
        hi = std::max(hi, phi.value[r]);
      }
    CHECK(hi - lo <= p.porosity_tolerance);
  }
}

TEST(wall_forces_balance_the_particle_forces_newtons_third_law) {
  // Whatever the state, pair and bridge forces cancel in the sum over particles, so the net z
  // force on the particles is the lower wall's push minus the upper wall's.
  Scene s;
  s.effects = effect::all_effects & ~effect::drag;
  s.wall_upper_velocity = -10.0;
  Engine e(small_film(200), s);
  Observables o = e.observe();
  for (int k = 0; k < 40000 && o.force_lower == 0; ++k)
    if (e.step(), k % 100 == 0) o = e.observe();
  o = e.observe();
  CHECK(o.force_upper > 0);
  CHECK(o.force_lower > 0);
  double fz = 0;
  for (const Vec3& f : e.forces()) fz += f.z();
  CHECK_NEAR(fz, o.force_lower - o.force_upper, 1e-9 * o.force_upper);
  CHECK_NEAR(o.pressure_upper, o.force_upper / (100e-9 * 100e-9), 1e-9 * o.pressure_upper);
}

TEST(each_variant_compacts_a_film_to_10_MPa_without_blowing_up) {
  // High pressure: every variant is squeezed to 10 MPa; the engine's own checks (NaN, overlap
  // beyond a quarter radius, speed) would stop the run, and the end state must be sane.
  for (const auto model : {AggregateModel::elastic, AggregateModel::rigid, AggregateModel::none}) {
    Scene s;
    s.aggregate_model = model;
    ProtocolParams p;
    p.wall_speed = 10;
    Film film = small_film(200, 7);
    Engine e(film, stage_scene(s, StageKind::compact));
    const StageState st = stage(e, StageKind::compact, p, film, 100, 10e6);
    CHECK(st.converged);
    const Observables o = e.observe();
    CHECK(o.pressure_upper >= 10e6);
    CHECK(o.porosity_walls > 0 && o.porosity_walls < 1);
    bool finite = true;
    for (const Vec3& x : e.positions()) finite = finite && x.allFinite();
    for (const Vec3& v : e.velocities()) finite = finite && v.allFinite() && v.norm() < 100;
    CHECK(finite);
  }
}
