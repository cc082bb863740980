// Accuracy against time for the DEM engine's knobs: adhesion table resolution and class width, time
// step, neighbour skin. Usage: bench_accuracy FILM.h5 (a deposited film for the timings).
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "filmdem/dem/engine.hpp"
#include "filmdem/rng.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double step_time(const Film& film, const Scene& s, long steps) {
  Engine e(film, s);
  e.run(10);
  const auto t0 = std::chrono::steady_clock::now();
  e.run(steps);
  return seconds_since(t0) / static_cast<double>(steps);
}

// Rebound speed of a head-on Hertz impact of two 10 nm spheres at 1 m/s (exactly 1 without
// damping).
double impact_rebound(double dt) {
  Scene s;
  s.effects = effect::hertz;
  s.dt = dt;
  const double d = 10e-9, dc = s.sizes.contact_diameter(d);
  Film f;
  f.box.edges = Vec3(2e-7, 2e-7, 2e-7);
  f.position = {Vec3(1e-7, 1e-7, 1e-7), Vec3(1e-7 + dc + 1e-12, 1e-7, 1e-7)};
  f.velocity = {Vec3(0.5, 0, 0), Vec3(-0.5, 0, 0)};
  f.radius = {0.5 * d, 0.5 * d};
  f.aggregate = {0, 1};
  f.id = {1, 2};
  Engine e(f, s);
  for (long k = 0; k < static_cast<long>(2e-10 / dt); ++k) e.step();
  return (e.velocities()[1] - e.velocities()[0]).x();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_accuracy FILM.h5\n");
    return 2;
  }
  omp_set_num_threads(1);
  const Film film = read_film(argv[1]);
  std::printf("film: %zu primaries; timings on 1 thread\n\n", film.size());

  // 1. Table: largest force error against the direct model over random pairs and separations.
  // Errors over random pairs and separations in [-0.2, 1.2] nm: the RMS, and the largest, which
  // sits at the meniscus rupture, where the force jumps by ~1 nN and any table smears the jump.
  std::printf(
      "| table points | class width (nm) | RMS force error (nN) | max (nN) | build (s) | step (ms) "
      "|\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (auto [points, width] : {std::pair{900, 0.25e-9}, std::pair{450, 0.25e-9},
                               std::pair{450, 0.5e-9}, std::pair{450, 1e-9}, std::pair{225, 0.5e-9},
                               std::pair{100, 0.5e-9}, std::pair{450, 2e-9}}) {
    Scene s;
    s.table.points = points;
    s.table.class_width = width;
    const auto t0 = std::chrono::steady_clock::now();
    AdhesionTable t(s.sizes, s.capillary, s.solvation, s.table, 5e-9, 20e-9, true, true);
    const double build = seconds_since(t0);
    CounterRng rng(1, 0, 0);
    double worst = 0, sum2 = 0;
    const int samples = 3000;
    for (int k = 0; k < samples; ++k) {
      const double d1 = rng.uniform(5e-9, 20e-9), d2 = rng.uniform(5e-9, 20e-9),
                   sep = rng.uniform(-0.2e-9, 1.2e-9);
      const double direct = AdhesionTable::direct(s.sizes, s.capillary, s.solvation, d1, d2,
                                                  0.5 * (d1 + d2) + sep, true, true);
      const double err =
          std::fabs(t.force(t.pair_index(t.classify(d1), t.classify(d2)), sep) - direct);
      worst = std::max(worst, err);
      sum2 += err * err;
    }
    s.effects = effect::all_effects & ~effect::drag;
    std::printf("| %d | %.2f | %.4f | %.3f | %.2f | %.2f |\n", points, width * 1e9,
                std::sqrt(sum2 / samples) * 1e9, worst * 1e9, build, 1e3 * step_time(film, s, 100));
    std::fflush(stdout);
  }

  // 2. Time step: energy error of a Hertz impact (rebound speed against the impact speed 1 m/s).
  std::printf(
      "\n| dt (s) | rebound speed error | wall time per simulated ns, film (s) |\n|---|---|---|\n");
  for (double f : {0.25, 0.5, 1.0, 2.0}) {
    Scene s;
    s.dt = 5e-13 * f;
    s.effects = effect::all_effects & ~effect::drag;
    const double err = std::fabs(impact_rebound(s.dt) - 1.0);
    std::printf("| %.3g | %.2e | %.3g |\n", s.dt, err, step_time(film, s, 100) * 1e-9 / s.dt);
    std::fflush(stdout);
  }

  // 3. Skin: the list holds every pair in range whatever the skin; results differ only through the
  // rounding of the periodic wrap at rebuilds (different times for different skins).
  std::printf(
      "\n| skin (nm) | step (ms) | largest position difference to the 1 nm run after 200 steps "
      "(nm) |\n|---|---|---|\n");
  std::vector<Vec3> reference;
  for (double skin : {1e-9, 0.25e-9, 0.5e-9, 2e-9, 4e-9}) {
    Scene s;
    s.skin = skin;
    s.effects = effect::all_effects & ~effect::drag;
    Engine e(film, s);
    const auto t0 = std::chrono::steady_clock::now();
    e.run(200);
    const double t = seconds_since(t0) / 200;
    if (reference.empty()) reference = e.positions();
    double diff = 0;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      Vec3 dd = reference[i] - e.positions()[i];
      for (int k = 0; k < 2; ++k)
        dd[k] -= film.box.edges[k] * std::round(dd[k] / film.box.edges[k]);
      diff = std::max(diff, dd.norm());
    }
    std::printf("| %.2f | %.2f | %.2e |\n", skin * 1e9, 1e3 * t, diff * 1e9);
    std::fflush(stdout);
  }
  return 0;
}
