#include "filmdem/dem/stage.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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

namespace {

// The stage's trajectory: a frame every trajectory_every steps. With checkpoints it is written in
// segments, one per checkpoint interval, each committed before its checkpoint: an interrupted run
// keeps its frames up to the checkpoint, and the resumed run continues them, so the joined
// trajectory equals an uninterrupted run's. Owns the checkpoint's `trajectory_segments` count.
class TrajectoryObserver {
 public:
  TrajectoryObserver(Engine& e, const StageOptions& opt, const std::vector<ProvenanceEntry>& chain)
      : e_(e), opt_(opt), chain_(chain) {
    wanted_ = opt.trajectory_every > 0 && !opt.trajectory_path.empty();
    segmented_ = wanted_ && !opt.checkpoint_path.empty() && opt.trajectory_path != "-";
    segments_ = opt.resumed && segmented_ ? opt.trajectory_segments : 0;
    for (long k = 0; k < segments_; ++k)
      if (!std::ifstream(segment(k))) {
        if (!opt.quiet)
          std::cerr << "dem-run: warning: " << segment(k)
                    << " (written before the interruption) is missing: the trajectory starts at "
                       "the resume step\n";
        segments_ = 0;
      }
    if (!wanted_) return;
    e.gather_to_root(true);
    if (e.is_root())
      writer_ = std::make_unique<TrajectoryWriter>(
          segmented_ ? segment(segments_) : opt.trajectory_path, e.state());
    if (writer_ && segments_ == 0) append();
  }
  void after_step(long done) {
    if (!wanted_ || done % opt_.trajectory_every != 0) return;
    e_.gather_to_root(false);
    if (writer_) append();
  }
  // At a checkpoint (every rank; the engine's state gathered): the frames so far are committed
  // and a fresh segment begins.
  void start_segment() {
    if (!segmented_) return;
    ++segments_;
    if (!writer_) return;
    writer_->finish(chain_);
    writer_ = std::make_unique<TrajectoryWriter>(segment(segments_), e_.state());
  }
  void record_segments(Film& checkpoint) const {
    if (!segmented_) return;
    Film::Extra x;
    x.dims = {1};
    x.values = {static_cast<double>(segments_)};
    checkpoint.extras[key::trajectory_segments] = x;
  }
  // At the stage's end (rank 0): the trajectory file, the segments joined.
  void finish() {
    if (!writer_) return;
    if (segments_ == 0) {
      writer_->finish_as(opt_.trajectory_path, chain_);
      return;
    }
    writer_->finish(chain_);
    std::vector<std::string> parts;
    for (long k = 0; k <= segments_; ++k) parts.push_back(segment(k));
    join_trajectories(parts, opt_.trajectory_path, chain_);
    for (const auto& part : parts) std::remove(part.c_str());
  }

 private:
  std::string segment(long k) const {
    return opt_.trajectory_path + ".part" + std::to_string(k) + ".h5";
  }
  void append() {
    writer_->append(e_.step_count(), e_.time(), e_.output().position, e_.output().velocity);
  }
  Engine& e_;
  const StageOptions& opt_;
  const std::vector<ProvenanceEntry>& chain_;
  bool wanted_ = false, segmented_ = false;
  long segments_ = 0;
  std::unique_ptr<TrajectoryWriter> writer_;
};

// Checkpoints every checkpoint_every steps and on a stop signal (collective; rank 0 writes).
class CheckpointObserver {
 public:
  CheckpointObserver(Engine& e, const StageOptions& opt, const Film& film,
                     const std::vector<ProvenanceEntry>& chain, TrajectoryObserver& trajectory)
      : e_(e), opt_(opt), film_(film), chain_(chain), trajectory_(trajectory) {}
  void after_step(long done) {
    if (opt_.checkpoint_every > 0 && done % opt_.checkpoint_every == 0) write();
  }
  void write() {
    if (opt_.checkpoint_path.empty()) return;
    e_.gather_to_root(true);
    trajectory_.start_segment();
    if (!e_.is_root()) return;
    Film ck = checkpoint_film(e_, film_, chain_, opt_);
    trajectory_.record_segments(ck);
    write_film(opt_.checkpoint_path, ck);
  }

 private:
  Engine& e_;
  const StageOptions& opt_;
  const Film& film_;
  const std::vector<ProvenanceEntry>& chain_;
  TrajectoryObserver& trajectory_;
};

// The progress bar (rank 0, a terminal, not quiet), updated at every observation.
class ProgressObserver {
 public:
  ProgressObserver(const StageOptions& opt, long done_at_start, bool root)
      : done_at_start_(done_at_start),
        bar_(opt.label, static_cast<std::uint64_t>(std::max(1L, opt.steps - done_at_start)),
             opt.quiet || !root) {}
  void observed(long done, const Observables& o) {
    char status[160];
    std::snprintf(status, sizeof status, "t %.4g ns gap %.4g nm p %.3g MPa KE %.3g J", o.time * 1e9,
                  (o.wall_upper - o.wall_lower) * 1e9, o.pressure_upper * 1e-6, o.kinetic_energy);
    bar_.update(static_cast<std::uint64_t>(done - done_at_start_), status);
  }
  void finish() { bar_.finish(); }

 private:
  long done_at_start_;  // a resumed stage shows the rate and ETA of this process
  ProgressBar bar_;
};

// Keeps the failed state for inspection: beside the output, or where there is room (TMPDIR, /tmp)
// when that folder is full; never an error of its own. Returns what became of it, for the message.
std::string write_diagnostic(const StageOptions& opt, const Film& dump) {
  std::vector<std::string> places{opt.diagnostic_path};
  const char* tmp = std::getenv("TMPDIR");
  const std::string name = opt.diagnostic_path.substr(opt.diagnostic_path.find_last_of('/') + 1);
  for (const std::string& folder : {std::string(tmp && *tmp ? tmp : "/tmp"), std::string("/tmp")})
    if (places.back() != folder + "/" + name) places.push_back(folder + "/" + name);
  std::string why;
  for (const auto& path : places) {
    try {
      write_film(path, dump);
      return "state written to " + path;
    } catch (const std::exception& e) {
      if (why.empty()) why = e.what();
    }
  }
  return "the failed state was not kept (" + why + ")";
}

// The stage's observables table at its end (rank 0).
void write_table(const StageOptions& opt, const Film& film, long first) {
  if (opt.table_path.empty()) return;
  if (opt.table_path == "-")
    std::cerr << observables_table(film, first);
  else
    write_text_atomic(opt.table_path, observables_table(film, first));
}

}  // namespace

long run_stage(Engine& e, const StageOptions& opt, Film& film,
               const std::vector<ProvenanceEntry>& chain,
               const std::function<bool(const Observables&)>& stop) {
  SignalGuard guard;
  // In a distributed run every rank runs this loop (the engine's calls are collective); rank 0
  // alone writes files and shows progress.
  const bool root = e.is_root();
  const long first = opt.first_step < 0 ? e.step_count() : opt.first_step;
  TrajectoryObserver trajectory(e, opt, chain);
  CheckpointObserver checkpoint(e, opt, film, chain, trajectory);
  long done = e.step_count() - first;
  ProgressObserver progress(opt, done, root);
  if (!opt.resumed) {
    const Observables o = e.observe();
    record_observables(o, film);
    if (opt.observed) opt.observed(o);
    if (stop && stop(o)) done = opt.steps;
  }
  try {
    while (done < opt.steps) {
      e.step();
      ++done;
      trajectory.after_step(done);
      if (done % opt.observe_every == 0 || done == opt.steps) {
        const Observables o = e.observe();
        record_observables(o, film);
        progress.observed(done, o);
        if (opt.observed) opt.observed(o);
        if (stop && stop(o)) break;
      }
      checkpoint.after_step(done);
      // Every rank stops at the same step; across ranks the flag is compared every 64 steps
      // (one collective fewer per step).
      if ((!e.distributed() || done % 64 == 0) && e.any_rank(pending_signal != 0)) {
        const int sig = pending_signal != 0 ? static_cast<int>(pending_signal) : SIGTERM;
        progress.finish();
        checkpoint.write();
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
      const std::string what = std::string(err.what()) + "; " + write_diagnostic(opt, dump);
      if (dynamic_cast<const OverlapError*>(&err)) throw OverlapError(what);
      throw DataError(what);
    }
    throw;
  }
  progress.finish();
  if (!root) return done;
  trajectory.finish();
  write_table(opt, film, first);
  return done;
}

}  // namespace filmdem::dem
