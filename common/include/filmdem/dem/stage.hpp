#pragma once
// Running the engine for a stage: observables every N steps into the film's /observables (and a
// TSV table), trajectory frames every K steps, checkpoints every M steps and on SIGINT/SIGTERM, a
// progress bar, a diagnostic dump on failure.
#include <csignal>
#include <functional>
#include <string>

#include "filmdem/dem/engine.hpp"

namespace filmdem::dem {

struct StageOptions {
  std::string label = "run";
  long steps = 0;               // the stage's steps, counted from first_step
  long first_step = -1;         // step at which the stage began (-1: the engine's step now)
  bool resumed = false;         // continuing from a checkpoint: no initial observation
  long observe_every = 1000;    // observables interval (steps since first_step)
  long trajectory_every = 0;    // 0: no trajectory
  std::string trajectory_path;  // multi-frame film file
  // Trajectory segments an interrupted run committed (from its checkpoint): with checkpoints the
  // frames go to TRAJ.part<K>.h5, one file per checkpoint interval, joined into TRAJ at the end.
  long trajectory_segments = 0;
  std::string table_path;       // TSV of the stage's observables ("" none, "-" stderr)
  std::string diagnostic_path;  // where the state goes when the run fails
  long checkpoint_every = 0;    // 0: only on SIGINT/SIGTERM
  std::string checkpoint_path;  // "" no checkpoints
  // Adds the caller's state (the protocol's stage_state) to a checkpoint film.
  std::function<void(Film&)> add_to_checkpoint;
  // Told of every observation, before the stop rule is asked (the protocol advances its state
  // here, and a descent writes the branches it passes); the stop rule only reads that state.
  std::function<void(const Observables&)> observed;
  bool quiet = false;
};

// Records one row of observables into the film's time series.
void record_observables(const Observables& o, Film& film);

// The film a checkpoint holds: engine state for an exact continuation, observables, chain.
Film checkpoint_film(const Engine& e, const Film& film, const std::vector<ProvenanceEntry>& chain,
                     const StageOptions& opt);

// Runs the stage up to opt.steps; at every observation opt.observed(o) is told, then `stop(o)`
// is asked, and the stage ends when it returns true. Returns the number of steps of the stage run
// so far. Observables are appended to `film`. On SIGINT/SIGTERM it writes a checkpoint and throws
// Interrupted. Catches SIGINT and SIGTERM for its lifetime (the stage loop then checkpoints and
// stops); the previous handlers come back after. Nested guards share the outermost one's.
class SignalGuard {
 public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// The stage's rows of the observables as TSV (rows recorded at or after `first_step`).
std::string observables_table(const Film& film, long first_step);

long run_stage(Engine& engine, const StageOptions& opt, Film& film,
               const std::vector<ProvenanceEntry>& chain,
               const std::function<bool(const Observables&)>& stop = nullptr);

}  // namespace filmdem::dem
