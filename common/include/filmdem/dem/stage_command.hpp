#pragma once
// One dem-run invocation: a stage (run, equilibrate, compact, release) from a film or from a
// checkpoint, for one or several independent compaction targets, written atomically.
#include <string>

#include "filmdem/dem/protocol.hpp"
#include "filmdem/dem/stage.hpp"
#include "filmdem/film.hpp"
#include "filmdem/provenance.hpp"

namespace filmdem::dem {

struct StageCommand {
  StageKind kind = StageKind::run;
  std::string input;       // film file ("-" stdin)
  std::string output;      // film file ("-" stdout); {p} becomes the target pressure in MPa
  std::string resume;      // checkpoint to continue ("" none)
  std::string checkpoint;  // checkpoint path ("" : OUTPUT.checkpoint.h5 for a file output)
  long run_steps = 0;      // stage run: steps
  ReadOptions read;
  Scene scene;
  ProtocolParams protocol;
  StageOptions stage;                   // observe/trajectory/table/checkpoint intervals
  std::shared_ptr<Communicator> comm;   // distributed run (null: one process)
  double rebalance_threshold = 1.1;     // see Engine::set_rebalance_threshold
  long min_primaries_per_block = 2048;  // see Engine::set_min_primaries_per_block
  bool rebalance_by_time = false;
};

// Runs the command; `me` is this invocation's provenance entry. Throws DataError/UsageError.
void run_stage_command(const StageCommand& c, ProvenanceEntry me);

// `path` with {p} replaced by the pressure in MPa ("1.2").
std::string expand_target(const std::string& path, double pressure);

}  // namespace filmdem::dem
