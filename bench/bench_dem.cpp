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
      "| effects | threads | particle-steps/s | per core | s/step | list builds |\n"
      "|---|---|---|---|---|---|\n");
  for (const auto& c : cases)
    for (int threads : {1, 2}) {
      if (threads == 2 && c.name.find("without") != std::string::npos) continue;
      omp_set_num_threads(threads);
      Scene s;
      s.effects = c.effects;
      // Without Hertz nothing stops adhesive particles from interpenetrating: allow it here, since
      // only the cost is measured.
      s.max_overlap = 0.99;
      std::vector<double> rates;
      long builds = 0;
      try {
        for (int r = 0; r < repeats; ++r) {
          Engine e(film, s);
          e.run(20);  // warm up: lists built, caches warm
          const long builds_before = e.neighbour_builds();
          const auto t0 = std::chrono::steady_clock::now();
          e.run(steps);
          builds = e.neighbour_builds() - builds_before;
          const double sec =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          rates.push_back(static_cast<double>(film.size()) * static_cast<double>(steps) / sec);
        }
      } catch (const std::exception& ex) {
        std::printf("| %s | %d | unstable: %s | | | |\n", c.name.c_str(), threads, ex.what());
        continue;
      }
      const double rate = median(rates);
      std::printf("| %s | %d | %.3g | %.3g | %.3g | %ld |\n", c.name.c_str(), threads, rate,
                  rate / threads, static_cast<double>(film.size()) / rate, builds);
      std::fflush(stdout);
    }
  // Memory per particle: live heap of an engine (full model, then the comparable set) after 50
  // steps, with its neighbour list, contact slots and bridges.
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
