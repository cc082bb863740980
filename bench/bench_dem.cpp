// Engine throughput: particle-steps per second for effect sets and thread counts. Usage: bench_dem
// FILM.h5 [steps] [repeats] [quick]. Prints a Markdown table (medians).
#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "filmdem/dem/engine.hpp"

using namespace filmdem;
using namespace filmdem::dem;

namespace {
// Bytes the heap holds now (glibc): the engine's memory is the growth while it exists.
std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_dem FILM.h5 [steps] [repeats] [quick]\n");
    return 2;
  }
  const Film film = read_film(argv[1]);
  const long steps = argc > 2 ? std::stol(argv[2]) : 500;
  const int repeats = argc > 3 ? std::stoi(argv[3]) : 3;
  const unsigned all = effect::all_effects & ~effect::drag;
  const unsigned comparable = effect::hertz | effect::damping | effect::sliding | effect::rolling |
                              effect::bridges | effect::walls;
  struct Case {
    std::string name;
    unsigned effects;
  };
  std::vector<Case> cases{{"full model", all}, {"comparable set (no adhesion)", comparable}};
  // "quick" as the fourth argument: only the two headline sets (for scaling measurements).
  const bool quick = argc > 4 && std::string(argv[4]) == "quick";
  for (const auto& e : effect_registry())
    if ((all & e.bit) && !quick)
      cases.push_back({std::string("full model without ") + e.name, all & ~e.bit});
  std::printf("film: %zu primaries, %ld steps per run, median of %d runs\n\n", film.size(), steps,
              repeats);
  std::printf(
      "| effects | threads | particle-steps/s | per core | s/step | list builds | 2-thread "
      "efficiency |\n|---|---|---|---|---|---|---|\n");
  // One run: particle-steps per second after 20 warm-up steps (lists built, caches warm).
  auto measure = [&](const Scene& s, int threads, long& builds) {
    omp_set_num_threads(threads);
    Engine e(film, s);
    e.run(20);
    const long builds_before = e.neighbour_builds();
    const auto t0 = std::chrono::steady_clock::now();
    e.run(steps);
    builds = e.neighbour_builds() - builds_before;
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return static_cast<double>(film.size()) * static_cast<double>(steps) / sec;
  };
  for (const auto& c : cases) {
    Scene s;
    s.effects = c.effects;
    // Without Hertz nothing stops adhesive particles from interpenetrating: allow it here, since
    // only the cost is measured.
    s.max_overlap = 0.99;
    const bool scaling = c.name.find("without") == std::string::npos;
    // 1 and 2 threads alternate, so that a slow spell of this shared machine hits both; the
    // efficiency is the median of the paired ratios.
    std::vector<double> one, two, ratio;
    long builds = 0;
    try {
      for (int r = 0; r < repeats; ++r) {
        one.push_back(measure(s, 1, builds));
        if (!scaling) continue;
        two.push_back(measure(s, 2, builds));
        ratio.push_back(two.back() / (2 * one.back()));
      }
    } catch (const std::exception& ex) {
      std::printf("| %s | | unstable: %s | | | | |\n", c.name.c_str(), ex.what());
      continue;
    }
    const double r1 = median(one);
    std::printf("| %s | 1 | %.3g | %.3g | %.3g | %ld | |\n", c.name.c_str(), r1, r1,
                static_cast<double>(film.size()) / r1, builds);
    if (scaling) {
      const double r2 = median(two);
      std::printf("| %s | 2 | %.3g | %.3g | %.3g | %ld | %.0f%% |\n", c.name.c_str(), r2, r2 / 2,
                  static_cast<double>(film.size()) / r2, builds, 100 * median(ratio));
    }
    std::fflush(stdout);
  }
  // Memory per particle: live heap of an engine (full model, then the comparable set) after 50
  // steps, with its neighbour list, contact slots and bridges. On one thread: mallinfo2 counts
  // only the main arena, and blocks other threads allocate would be missed.
  omp_set_num_threads(1);
  for (const auto& c : {cases[0], cases[1]}) {
    Scene s;
    s.effects = c.effects;
    s.max_overlap = 0.99;
    const std::size_t before = heap_in_use();
    Engine e(film, s);
    e.run(50);
    std::printf("\nmemory, %s: %.0f bytes per particle (live heap)", c.name.c_str(),
                static_cast<double>(heap_in_use() - before) / static_cast<double>(film.size()));
  }
  std::printf("\n");
  return 0;
}
