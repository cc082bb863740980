#pragma once
// Running the engine for a stage: observables every N steps into the film's /observables (and a
// TSV table), trajectory frames every K steps, a progress line, a diagnostic dump on failure.
#include <functional>
#include <string>

#include "filmdem/dem/engine.hpp"

namespace filmdem::dem {

struct StageOptions {
  std::string label = "run";
  long steps = 0;               // maximum number of steps
  long observe_every = 1000;    // observables interval (steps)
  long trajectory_every = 0;    // 0: no trajectory
  std::string trajectory_path;  // multi-frame film file
  std::string table_path;       // TSV of the observables ("" none, "-" stderr)
  std::string diagnostic_path;  // where the state goes when the run fails
  bool quiet = false;
};

// Records one row of observables into the film's time series.
void record_observables(const Observables& o, Film& film);

// Runs up to opt.steps steps; `stop(o)` is asked at every observation and ends the stage when it
// returns true. Returns the number of steps run. Observables are appended to `film`.
long run_stage(Engine& engine, const StageOptions& opt, Film& film,
               const std::vector<ProvenanceEntry>& chain,
               const std::function<bool(const Observables&)>& stop = nullptr);

}  // namespace filmdem::dem
