#include "filmdem/dem/stage.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/progress.hpp"
#include "filmdem/text_formats.hpp"
#include "filmdem/trajectory.hpp"

namespace filmdem::dem {

namespace {
struct Column {
  const char* name;
  const char* unit;
  double (*get)(const Observables&);
};
const Column columns[] = {
    {"kinetic_energy", "J", [](const Observables& o) { return o.kinetic_energy; }},
    {"coordination", "1", [](const Observables& o) { return o.coordination; }},
    {"film_height", "m", [](const Observables& o) { return o.film_height; }},
    {key::wall_lower_position, "m", [](const Observables& o) { return o.wall_lower; }},
    {key::wall_upper_position, "m", [](const Observables& o) { return o.wall_upper; }},
    {"wall_gap", "m", [](const Observables& o) { return o.wall_upper - o.wall_lower; }},
    {"force_lower", "N", [](const Observables& o) { return o.force_lower; }},
    {"force_upper", "N", [](const Observables& o) { return o.force_upper; }},
    {"pressure_lower", "Pa", [](const Observables& o) { return o.pressure_lower; }},
    {"pressure_upper", "Pa", [](const Observables& o) { return o.pressure_upper; }},
    {"porosity_walls", "1", [](const Observables& o) { return o.porosity_walls; }},
    {"porosity_film", "1", [](const Observables& o) { return o.porosity_film; }},
    {"bridges_intact", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_intact); }},
    {"bridges_broken_normal", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_broken_normal); }},
    {"bridges_broken_tangential", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_broken_tangential); }},
};

// The signal that asked the run to stop (0: none). Handlers only set it; the step loop checks it.
volatile std::sig_atomic_t pending_signal = 0;
extern "C" void on_stop_signal(int sig) {
  pending_signal = sig;
}

int guard_depth = 0;

}  // namespace

// Only the outermost guard installs the handlers (and clears the flag): a signal that arrives
// while a command prepares its stage (reading, building tables) is kept for the stage loop.
SignalGuard::SignalGuard() {
  if (guard_depth++ > 0) return;
  pending_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

SignalGuard::~SignalGuard() {
  if (--guard_depth > 0) return;
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

std::string observables_table(const Film& film, long first_step) {
  std::ostringstream t;
  t.precision(10);
  t << "step\ttime";
  for (const auto& c : columns) t << "\t" << c.name;
  t << "\n";
  auto ke = film.observables.find("kinetic_energy");
  if (ke == film.observables.end()) return t.str();
  const auto& steps = ke->second.step;
  std::size_t rows = 0;
  while (rows < steps.size() && steps[steps.size() - 1 - rows] >= first_step) ++rows;
  for (std::size_t r = steps.size() - rows; r < steps.size(); ++r) {
    t << steps[r] << "\t" << ke->second.time[r];
    const std::size_t back = steps.size() - r;
    for (const auto& c : columns) {
      auto it = film.observables.find(c.name);
      if (it != film.observables.end() && it->second.value.size() >= back)
        t << "\t" << it->second.value[it->second.value.size() - back];
      else
        t << "\tnan";
    }
    t << "\n";
  }
  return t.str();
}

Film checkpoint_film(const Engine& e, const Film& film, const std::vector<ProvenanceEntry>& chain,
                     const StageOptions& opt) {
  Film ck = e.checkpoint_state();
  ck.observables = film.observables;
  ck.provenance = chain;
  if (opt.add_to_checkpoint) opt.add_to_checkpoint(ck);
  return ck;
}

void record_observables(const Observables& o, Film& film) {
  for (const auto& c : columns) {
    auto& ts = film.observables[c.name];
    ts.unit = c.unit;
    ts.push(o.step, o.time, c.get(o));
  }
}

long run_stage(Engine& e, const StageOptions& opt, Film& film,
               const std::vector<ProvenanceEntry>& chain,
               const std::function<bool(const Observables&)>& stop) {
  SignalGuard guard;
  // In a distributed run every rank runs this loop (the engine's calls are collective); rank 0
  // alone writes files and shows progress.
  const bool root = e.is_root();
  const long first = opt.first_step < 0 ? e.step_count() : opt.first_step;
  // With checkpoints the trajectory is written in segments, one per checkpoint interval, each
  // committed before its checkpoint: an interrupted run keeps its frames up to the checkpoint, and
  // the resumed run continues them, so the joined trajectory equals an uninterrupted run's.
  std::unique_ptr<TrajectoryWriter> traj;
  const bool want_traj = opt.trajectory_every > 0 && !opt.trajectory_path.empty();
  const bool segmented = want_traj && !opt.checkpoint_path.empty() && opt.trajectory_path != "-";
  auto segment = [&](long k) { return opt.trajectory_path + ".part" + std::to_string(k) + ".h5"; };
  long segments = opt.resumed && segmented ? opt.trajectory_segments : 0;
  for (long k = 0; k < segments; ++k)
    if (!std::ifstream(segment(k))) {
      if (!opt.quiet)
        std::cerr << "dem-run: warning: " << segment(k)
                  << " (written before the interruption) is missing: the trajectory starts at the "
                     "resume step\n";
      segments = 0;
    }
  if (want_traj) {
    e.gather_to_root(true);
    if (root)
      traj = std::make_unique<TrajectoryWriter>(segmented ? segment(segments) : opt.trajectory_path,
                                                e.state());
    if (traj && segments == 0)
      traj->append(e.step_count(), e.time(), e.film_order(e.positions()),
                   e.film_order(e.velocities()));
  }
  auto write_checkpoint = [&] {
    if (opt.checkpoint_path.empty()) return;
    e.gather_to_root(true);
    if (segmented) ++segments;
    if (!root) return;
    if (segmented) {  // the frames so far, then a fresh segment for the next interval
      traj->finish(chain);
      traj = std::make_unique<TrajectoryWriter>(segment(segments), e.state());
    }
    Film ck = checkpoint_film(e, film, chain, opt);
    if (segmented) {
      Film::Extra x;
      x.dims = {1};
      x.values = {static_cast<double>(segments)};
      ck.extras[key::trajectory_segments] = x;
    }
    write_film(opt.checkpoint_path, ck);
  };
  long done = e.step_count() - first;
  const long done_at_start = done;  // a resumed stage shows the rate and ETA of this process
  ProgressBar bar(opt.label, static_cast<std::uint64_t>(std::max(1L, opt.steps - done)),
                  opt.quiet || !root);
  if (!opt.resumed) {
    const Observables o = e.observe();
    record_observables(o, film);
    if (stop && stop(o)) done = opt.steps;
  }
  try {
    while (done < opt.steps) {
      e.step();
      ++done;
      if (want_traj && done % opt.trajectory_every == 0) {
        e.gather_to_root(false);
        if (traj)
          traj->append(e.step_count(), e.time(), e.film_order(e.positions()),
                       e.film_order(e.velocities()));
      }
      bool finished = false;
      if (done % opt.observe_every == 0 || done == opt.steps) {
        const Observables o = e.observe();
        record_observables(o, film);
        char status[160];
        std::snprintf(status, sizeof status, "t %.4g ns gap %.4g nm p %.3g MPa KE %.3g J",
                      o.time * 1e9, (o.wall_upper - o.wall_lower) * 1e9, o.pressure_upper * 1e-6,
                      o.kinetic_energy);
        bar.update(static_cast<std::uint64_t>(done - done_at_start), status);
        finished = stop && stop(o);
      }
      if (finished) break;
      if (opt.checkpoint_every > 0 && done % opt.checkpoint_every == 0) write_checkpoint();
      // Every rank stops at the same step; across ranks the flag is compared every 64 steps
      // (one collective fewer per step).
      if ((!e.distributed() || done % 64 == 0) && e.any_rank(pending_signal != 0)) {
        const int sig = pending_signal != 0 ? static_cast<int>(pending_signal) : SIGTERM;
        bar.finish();
        write_checkpoint();
        throw Interrupted("stopped by signal " + std::to_string(sig) + " at step " +
                              std::to_string(e.step_count()) +
                              (opt.checkpoint_path.empty()
                                   ? std::string("; no checkpoint path, state lost")
                                   : "; checkpoint " + opt.checkpoint_path +
                                         " (continue with --resume " + opt.checkpoint_path + ")"),
                          sig);
      }
    }
  } catch (const DataError& err) {
    // Keep the state that failed for inspection, then report.
    // (Not in a distributed run: the other ranks are not here to gather; the job is aborted.)
    if (!opt.diagnostic_path.empty() && !e.distributed()) {
      Film dump = e.state();
      dump.observables = film.observables;
      dump.provenance = chain;
      try {
        write_film(opt.diagnostic_path, dump);
      } catch (const std::exception&) {
      }
      const std::string what =
          std::string(err.what()) + "; state written to " + opt.diagnostic_path;
      if (dynamic_cast<const OverlapError*>(&err)) throw OverlapError(what);
      throw DataError(what);
    }
    throw;
  }
  bar.finish();
  if (!root) return done;
  if (traj && segments == 0) {
    traj->finish_as(opt.trajectory_path, chain);
  } else if (traj) {
    traj->finish(chain);
    std::vector<std::string> parts;
    for (long k = 0; k <= segments; ++k) parts.push_back(segment(k));
    join_trajectories(parts, opt.trajectory_path, chain);
    for (const auto& part : parts) std::remove(part.c_str());
  }
  if (!opt.table_path.empty()) {
    if (opt.table_path == "-")
      std::cerr << observables_table(film, first);
    else
      write_text_atomic(opt.table_path, observables_table(film, first));
  }
  return done;
}

}  // namespace filmdem::dem
