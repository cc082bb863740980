#include "filmdem/dem/stage.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "filmdem/error.hpp"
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
    {"wall_lower_position", "m", [](const Observables& o) { return o.wall_lower; }},
    {"wall_upper_position", "m", [](const Observables& o) { return o.wall_upper; }},
    {"wall_gap", "m", [](const Observables& o) { return o.wall_upper - o.wall_lower; }},
    {"force_lower", "N", [](const Observables& o) { return o.force_lower; }},
    {"force_upper", "N", [](const Observables& o) { return o.force_upper; }},
    {"pressure_lower", "Pa", [](const Observables& o) { return o.pressure_lower; }},
    {"pressure_upper", "Pa", [](const Observables& o) { return o.pressure_upper; }},
    {"porosity_walls", "1", [](const Observables& o) { return o.porosity_walls; }},
    {"bridges_intact", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_intact); }},
    {"bridges_broken_normal", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_broken_normal); }},
    {"bridges_broken_tangential", "1",
     [](const Observables& o) { return static_cast<double>(o.bridges_broken_tangential); }},
};
}  // namespace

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
  std::unique_ptr<TrajectoryWriter> traj;
  if (opt.trajectory_every > 0 && !opt.trajectory_path.empty()) {
    traj = std::make_unique<TrajectoryWriter>(opt.trajectory_path, e.state());
    traj->append(e.step_count(), e.time(), e.positions(), e.velocities());
  }
  std::ostringstream table;
  table << "step\ttime";
  for (const auto& c : columns) table << "\t" << c.name;
  table << "\n";
  auto observe = [&]() {
    const Observables o = e.observe();
    record_observables(o, film);
    table << o.step << "\t" << o.time;
    for (const auto& c : columns) table << "\t" << c.get(o);
    table << "\n";
    return o;
  };
  ProgressBar bar(opt.label, static_cast<std::uint64_t>(opt.steps), opt.quiet);
  long done = 0;
  Observables last = observe();
  try {
    while (done < opt.steps) {
      e.step();
      ++done;
      if (traj && done % opt.trajectory_every == 0)
        traj->append(e.step_count(), e.time(), e.positions(), e.velocities());
      if (done % opt.observe_every == 0 || done == opt.steps) {
        last = observe();
        char status[160];
        std::snprintf(status, sizeof status, "t %.3g s gap %.4g nm p %.3g MPa", last.time,
                      (last.wall_upper - last.wall_lower) * 1e9, last.pressure_upper * 1e-6);
        bar.update(static_cast<std::uint64_t>(done), status);
        if (stop && stop(last)) break;
      }
    }
  } catch (const DataError& err) {
    // Keep the state that failed for inspection, then report.
    if (!opt.diagnostic_path.empty()) {
      Film dump = e.state();
      dump.observables = film.observables;
      dump.provenance = chain;
      try {
        write_film(opt.diagnostic_path, dump);
      } catch (const std::exception&) {
      }
      throw DataError(std::string(err.what()) + "; state written to " + opt.diagnostic_path);
    }
    throw;
  }
  bar.finish();
  if (traj) traj->finish(chain);
  if (!opt.table_path.empty()) {
    if (opt.table_path == "-")
      std::cerr << table.str();
    else
      write_text_atomic(opt.table_path, table.str());
  }
  return done;
}

}  // namespace filmdem::dem
