#include "filmdem/dem/stage_command.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <set>

#include "film_share.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/h5.hpp"
#include "filmdem/text_formats.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

std::string expand_target(const std::string& path, double pressure) {
  const auto at = path.find("{p}");
  if (at == std::string::npos) return path;
  char mpa[32];
  std::snprintf(mpa, sizeof mpa, "%g", pressure * 1e-6);
  return path.substr(0, at) + mpa + path.substr(at + 3);
}

namespace {

// Settings that may differ between an interrupted run and its continuation.
const std::set<std::string> free_settings = {"resume",
                                             "threads",
                                             "checkpoint",
                                             "checkpoint-every",
                                             "config",
                                             "table",
                                             "trajectory",
                                             "trajectory-every",
                                             "seed",
                                             "stage_converged",
                                             "rebalance-threshold",
                                             "rebalance-by",
                                             "mpi_ranks",
                                             "min-primaries-per-block"};

// A film read on rank 0 (a file or stdin). In a distributed run of free primaries rank 0 alone
// keeps it whole: the others get its shell (film_share.hpp), and the engine hands each rank the
// rows it holds. Rigid aggregates need the whole film on every rank (their bodies span columns):
// it is broadcast as its bytes and every rank parses it. A pipe works as in one process.
Film read_input(const std::string& path, const ReadOptions& opt, const Communicator* comm,
                bool whole_everywhere) {
  if (!comm) return read_film(path, opt);
  std::vector<char> bytes;
  const std::string name = path == "-" ? "<stdin>" : path;
  if (!whole_everywhere) {
    // Rank 0 parses the file (or stdin) as one process does, not its image beside the film.
    Film film;
    if (comm->root()) {
      film = read_film(path, opt);
      bytes = film_image(film_shell(film));
    }
    comm->broadcast(bytes);
    if (!comm->root()) film = read_film_image(bytes, name + " (shell)", opt);
    return film;
  }
  if (comm->root()) {
    if (path == "-") {
      bytes.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    } else {
      std::ifstream in(path, std::ios::binary);
      if (!in) throw DataError(path + ": cannot open: " + std::strerror(errno));
      bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  }
  comm->broadcast(bytes);
  return read_film_image(bytes, name, opt);
}

void check_same_settings(const std::string& path, const Film& ck, const ProvenanceEntry& me) {
  if (ck.provenance.empty() || ck.provenance.back().tool != "dem-run")
    throw DataError(path + ": /parameters/provenance: the last entry is not a dem-run stage");
  const auto& then = ck.provenance.back().settings;
  std::string diff;
  std::set<std::string> keys;
  for (const auto& [k, v] : then) keys.insert(k);
  for (const auto& [k, v] : me.settings) keys.insert(k);
  for (const auto& k : keys) {
    if (free_settings.count(k)) continue;
    auto a = then.find(k), b = me.settings.find(k);
    const std::string va = a == then.end() ? "(unset)" : a->second,
                      vb = b == me.settings.end() ? "(unset)" : b->second;
    if (va != vb) diff += "\n  " + k + ": checkpoint " + va + ", now " + vb;
  }
  if (!diff.empty())
    throw UsageError("--resume " + path +
                     ": the checkpoint was written with other settings; give the command of the "
                     "interrupted run:" +
                     diff);
}

// The compaction targets, ascending, each once.
std::vector<double> sorted_targets(const StageCommand& c) {
  std::vector<double> t = c.protocol.target_pressures;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// What ties a checkpoint to the film its stage started from: the particle count and an FNV-1a
// hash of the radii and positions, as two 32-bit halves (exact in doubles).
Film::Extra input_fingerprint(const Film& f) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  for (std::size_t i = 0; i < f.size(); ++i) {
    mix(&f.radius[i], sizeof(double));
    mix(f.position[i].data(), 3 * sizeof(double));
  }
  Film::Extra x;
  x.dims = {3};
  x.values = {static_cast<double>(f.size()), static_cast<double>(h >> 32),
              static_cast<double>(h & 0xffffffffu)};
  return x;
}

// Where a branch starts: a film with its provenance chain and the targets still to reach
// (ascending), and for a continuation the checkpoint's stage state, the trajectory segments its
// run committed and the fingerprint of the film the interrupted stage started from.
struct BranchStart {
  Film film;
  std::vector<ProvenanceEntry> chain;
  std::vector<double> targets;
  struct Resume {
    StageState stage;
    long trajectory_segments = 0;
    Film::Extra fingerprint;
  };
  std::optional<Resume> resume;  // empty: a fresh start
};

// The highest pressure the upper wall has carried in the film's observables, Pa.
double highest_pressure(const Film& film) {
  double highest = 0;
  for (double p : film.observables.at("pressure_upper").value) highest = std::max(highest, p);
  return highest;
}

// One run of the stage. A compaction to several targets is one descent: on the way down, the
// state at the first observation at or above each target is written as that target's output
// (what an independent run to that target alone would write, bit for bit), and the descent goes
// on to the next.
void run_branch(const StageCommand& c, BranchStart start) {
  Film& film = start.film;
  std::vector<ProvenanceEntry>& chain = start.chain;
  std::vector<double>& targets = start.targets;
  const auto& resumed = start.resume;
  if (targets.empty()) targets = {0.0};
  const double last = targets.back();
  std::size_t next = 0;  // the target pursued
  const std::string final_output = expand_target(c.output, last);
  std::string checkpoint = expand_target(c.checkpoint, last);
  if (checkpoint.empty() && final_output != "-") checkpoint = final_output + ".checkpoint.h5";
  const Scene scene = stage_scene(c.scene, c.kind);
  Engine e(film, scene, c.comm);
  e.set_rebalance_threshold(c.rebalance_threshold, c.rebalance_by_time);
  e.set_min_primaries_per_block(static_cast<std::size_t>(c.min_primaries_per_block));
  const bool root = e.is_root();
  if (resumed && !e.restored())
    throw DataError(c.resume +
                    ": /filmdem/engine_*: the engine state is missing or does not "
                    "match the film (step, particle count): not a usable checkpoint");
  StageState st = resumed ? resumed->stage : begin_stage(e, c.kind, c.protocol, targets[0]);
  if (resumed) resume_stage(e, st);
  const double limit = e.stability_limit();
  if (scene.dt > scene.dt_safety * limit && !c.stage.quiet && root)
    std::cerr << "dem-run: warning: dt " << scene.dt << " s exceeds " << scene.dt_safety
              << " of the stability limit " << limit << " s\n";
  StageOptions so = c.stage;
  so.quiet = so.quiet || !root;
  so.table_path = expand_target(so.table_path, last);
  so.trajectory_path = expand_target(so.trajectory_path, last);
  so.label = stage_name(c.kind);
  so.first_step = st.start_step;
  so.resumed = resumed.has_value();
  so.trajectory_segments = resumed ? resumed->trajectory_segments : 0;
  so.steps = c.kind == StageKind::run ? c.run_steps : stage_max_steps(e, scene, st, c.protocol);
  so.checkpoint_path = checkpoint;
  so.diagnostic_path = final_output == "-" ? "" : final_output + ".diagnostic.h5";
  const Film::Extra origin = resumed ? resumed->fingerprint : input_fingerprint(film);
  // The engine holds the state and what the output takes from the input: of the input the stage
  // keeps what it reads (its observables, its provenance), not its per-primary data (in one
  // process a second copy of the film; on rank 0 of several the whole film beside its share).
  const std::size_t primaries = film.size();
  film.position = {};
  film.radius = {};
  film.aggregate = {};
  film.id = {};
  film.velocity = {};
  film.angular_velocity = {};
  film.orientation = {};
  film.bridges = {};
  film.extras = {};
  so.add_to_checkpoint = [&](Film& ck) {
    StageState now = st;
    now.wall_velocity = e.wall_velocity();
    ck.extras[key::stage_state] = now.to_extra();
    ck.extras[key::stage_input] = origin;
  };
  // The output of a finished branch (every rank takes part in the gather; rank 0 writes).
  auto write_output = [&](double target) {
    auto ch = chain;
    ch.back().settings["stage_converged"] = st.converged ? "true" : "false";
    ch.back().end_time = utc_now();
    e.gather_to_root(true);
    if (!root) return;
    Film out = checkpoint_film(e, film, ch, so);
    out.extras.erase(key::stage_input);  // what ties a checkpoint to its input; an output is free
    write_film(expand_target(c.output, target), out);
  };
  // A descent's branch: the table first, as at the end of a stage (a branch whose table does not
  // fit, a full disk, leaves no output that make would take for done), then the film.
  auto write_branch = [&](double target, long step) {
    if (root && !c.stage.table_path.empty() && c.stage.table_path != "-")
      write_text_atomic(expand_target(c.stage.table_path, target),
                        observables_table(film, st.start_step));
    write_output(target);
    if (!so.quiet)
      std::fprintf(stderr, "dem-run compact: %s reached at step %ld (%s)\n",
                   pressure_text(target).c_str(), step, expand_target(c.output, target).c_str());
  };
  // The protocol's observer: each observation advances the stage's state (its convergence, the
  // walls of a release), and a descent writes the branch of every target the wall has passed but
  // the last (written at the end) and pursues the next. The stop rule only reads the state.
  std::function<bool(const Observables&)> stop;
  if (c.kind != StageKind::run) {
    so.observed = [&](const Observables& o) {
      while (stage_done(e, st, c.protocol, film, o) && c.kind == StageKind::compact &&
             next + 1 < targets.size()) {
        write_branch(targets[next], o.step);
        st.target_pressure = targets[++next];
        st.converged = 0;
      }
    };
    stop = [&](const Observables&) { return st.converged != 0; };
  }
  const long step0 = e.step_count();
  const long builds0 = e.neighbour_builds();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    run_stage(e, so, film, chain, stop);
  } catch (const OverlapError& err) {
    if (c.kind != StageKind::compact) throw;
    throw DataError("compact: target pressure " + pressure_text(targets[next]) +
                    " not reached: the film carried at most " +
                    pressure_text(highest_pressure(film)) +
                    " before its particles overlapped beyond max-overlap (" + err.what() +
                    "). A target the model cannot reach, or raise --max-overlap");
  }
  const std::string report = e.parallel_report();
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Observables o = e.observe();
  if (!so.quiet) {
    if (!report.empty())
      std::fprintf(stderr, "dem-run %s: %s\n", stage_name(c.kind), report.c_str());
    const long steps = e.step_count() - step0;
    std::fprintf(stderr,
                 "dem-run %s: %ld steps in %.1f s (%.3g particle-steps/s), t %.4g ns, gap %.4g nm, "
                 "p %.3g MPa, porosity (film) %.4f, bridges broken %ld + %ld, neighbour-list "
                 "builds %ld\n",
                 stage_name(c.kind), steps, sec,
                 sec > 0 ? static_cast<double>(steps) * static_cast<double>(primaries) / sec : 0.0,
                 o.time * 1e9, (o.wall_upper - o.wall_lower) * 1e9, o.pressure_upper * 1e-6,
                 o.porosity_film, o.bridges_broken_normal, o.bridges_broken_tangential,
                 e.neighbour_builds() - builds0);
  }
  if (c.kind == StageKind::compact && !st.converged)
    throw DataError("compact: target pressure " + pressure_text(targets[next]) +
                    " not reached within the stage's time limit (highest " +
                    pressure_text(highest_pressure(film)) +
                    "); raise --max-time or check the film");
  if (c.kind != StageKind::run && !st.converged && !so.quiet)
    std::cerr << "dem-run: warning: " << stage_name(c.kind)
              << " reached its time limit before its steady criterion\n";
  write_output(last);
  if (root && !checkpoint.empty()) std::remove(checkpoint.c_str());
}

}  // namespace

void run_stage_command(const StageCommand& c, ProvenanceEntry me) {
  if (c.comm) me.settings["mpi_ranks"] = std::to_string(c.comm->size());
  SignalGuard signals;  // from the start: a signal while the stage prepares waits for its loop
  h5::remove_stale_temporaries(c.output);
  if (!c.checkpoint.empty()) h5::remove_stale_temporaries(c.checkpoint);
  if (c.output != "-") {
    const auto t = sorted_targets(c);
    for (double p : t) h5::remove_stale_temporaries(expand_target(c.output, p));
    h5::remove_stale_temporaries(expand_target(c.output, t.empty() ? 0 : t.back()) +
                                 ".checkpoint.h5");
  }
  const bool whole_everywhere = c.scene.aggregate_model == AggregateModel::rigid;
  if (!c.resume.empty()) {
    Film ck = read_input(c.resume, ReadOptions{}, c.comm.get(), whole_everywhere);
    Film::Extra origin;
    if (auto it = ck.extras.find(key::stage_input); it != ck.extras.end()) {
      origin = it->second;
      // Rank 0 alone holds the films whole (an error there ends every rank).
      if (!c.input.empty() && (!c.comm || c.comm->root())) {
        const Film in = read_film(c.input, c.read);
        const Film::Extra now = input_fingerprint(in);
        if (now.values != origin.values)
          throw DataError("--resume " + c.resume + ": the checkpoint belongs to another film (" +
                          std::to_string(static_cast<long>(origin.values.at(0))) +
                          " particles) than " + c.input + " (" + std::to_string(in.size()) +
                          " particles" + (in.size() == ck.size() ? ", other positions" : "") +
                          "); give the input of the interrupted run");
      }
    } else {
      origin = input_fingerprint(ck);  // a checkpoint from before the fingerprint: no check
    }
    ck.extras.erase(key::stage_input);
    StageState st;
    if (!StageState::from_film(ck, st))
      throw DataError(c.resume + ": /filmdem/stage_state is missing: not a dem-run checkpoint");
    if (st.kind != c.kind)
      throw UsageError("--resume " + c.resume + ": the checkpoint is of stage " +
                       stage_name(st.kind) + ", not " + stage_name(c.kind));
    check_same_settings(c.resume, ck, me);
    auto chain = ck.provenance;
    me.settings.erase("stage_converged");
    chain.back() = me;
    long segments = 0;  // trajectory segments the interrupted run committed
    if (auto it = ck.extras.find(key::trajectory_segments); it != ck.extras.end()) {
      if (it->second.values.size() == 1 && it->second.values[0] >= 0)
        segments = static_cast<long>(it->second.values[0]);
      ck.extras.erase(it);
    }
    // A descent to several targets continues with those it had not reached (written already:
    // the ones below).
    std::vector<double> rest;
    for (double p : sorted_targets(c)) {
      if (p >= st.target_pressure) rest.push_back(p);
    }
    if (c.kind == StageKind::compact && (rest.empty() || rest.front() != st.target_pressure))
      throw UsageError("--resume " + c.resume + ": the checkpoint pursues " +
                       pressure_text(st.target_pressure) +
                       ", which --target-pressure does not list; give the interrupted command");
    run_branch(c, BranchStart{std::move(ck), std::move(chain), std::move(rest),
                              BranchStart::Resume{st, segments, origin}});
    return;
  }
  Film film = read_input(c.input, c.read, c.comm.get(), whole_everywhere);
  auto chain = film.provenance;
  chain.push_back(me);
  const auto& targets = c.protocol.target_pressures;
  if (targets.size() > 1 && c.output.find("{p}") == std::string::npos)
    throw UsageError("several --target-pressure values need {p} in -o (one file per target)");
  if (targets.size() > 1 && c.output == "-")
    throw UsageError("several --target-pressure values cannot all go to stdout");
  run_branch(c, BranchStart{std::move(film), std::move(chain), sorted_targets(c), std::nullopt});
}

}  // namespace filmdem::dem
