#pragma once
// The compaction protocol of the study (paper sec. 2.2.3) as stages on the engine: equilibrate
// (drag until the kinetic energy is steady), compact (upper wall down at constant speed until
// the target pressure), release (wall back up by a fixed height, until the film porosity is
// steady). A stage's stop rule reads the observables recorded in the film, and its own state is
// the small StageState below, so a checkpoint holds everything a resumed stage needs.
#include <string>
#include <vector>

#include "filmdem/dem/engine.hpp"
#include "filmdem/film.hpp"
#include "filmdem/options_fwd.hpp"

namespace filmdem::dem {

enum class StageKind { run = 0, equilibrate = 1, compact = 2, release = 3 };
StageKind parse_stage(const std::string& name);  // throws UsageError
const char* stage_name(StageKind k);

struct ProtocolParams {
  // equilibrate: steady when the mean kinetic energy of the last window differs from that of
  // the window before by at most ke_tolerance times the stage's peak kinetic energy (assumed
  // rule; the paper only says "constant").
  double ke_window = 20e-9;    // s
  double ke_tolerance = 1e-3;  // 1
  // compact (paper: 0.5 m/s, 0.4-3.4 MPa); several targets run as independent branches.
  double wall_speed = 0.5;  // m/s
  std::vector<double> target_pressures;
  // release (paper: 250 nm, constant porosity for 200 ns); steady when the film porosity varies
  // by at most porosity_tolerance (absolute) over the last steady_time with the wall at rest.
  double release_height = 250e-9;    // m
  double steady_time = 200e-9;       // s
  double porosity_tolerance = 1e-4;  // 1
  double max_time = 0;               // s of simulated time for the stage; 0: the stage's default
  void add_options(boost::program_options::options_description& d);
  void resolve(StageKind kind);  // parses and validates; throws UsageError naming the option

 private:
  std::string targets_text_;
};

// What a stage carries between observations: exactly what its checkpoint saves (the extra
// /filmdem/stage_state, see docs/file-format.md).
struct StageState {
  StageKind kind = StageKind::run;
  long start_step = 0;
  double start_time = 0;
  double target_pressure = 0;  // compact, Pa
  int phase = 0;               // release: 0 wall rising, 1 wall at rest
  double turning_point = 0;    // release: the upper wall's height when the stage began, m
  double hold_start = 0;       // release: time the wall came to rest, s
  double wall_velocity = 0;    // upper wall, m/s, at the last checkpoint
  int converged = 0;           // 1 when the stop rule ended the stage
  Film::Extra to_extra() const;
  static bool from_film(const Film& film, StageState& s);  // false if the film has none
};

// The scene a stage runs: protocol stages need walls; equilibrate adds drag.
Scene stage_scene(Scene scene, StageKind kind);

// Starts a stage on an engine: records where it began, sets the wall motion.
StageState begin_stage(Engine& e, StageKind kind, const ProtocolParams& p, double target = 0);
// Puts a resumed stage's wall motion back (the heights are part of the engine state).
void resume_stage(Engine& e, const StageState& s);
// Called at every observation, after `film` got the row of `o`; true ends the stage.
bool stage_done(Engine& e, StageState& s, const ProtocolParams& p, const Film& film,
                const Observables& o);
// The stage's step limit: --max-time, or the stage's default (equilibrate 5 us, compact the
// time for the wall to cross the whole gap, release the rise plus 10 steady windows).
long stage_max_steps(const Engine& e, const Scene& scene, const StageState& s,
                     const ProtocolParams& p);

}  // namespace filmdem::dem
