#pragma once
// A multi-frame film file written as a run goes: static data once, then one position frame (and
// velocities) per call; the file appears at its path only when finished (temporary + rename).
// It is a valid film file (the last frame is the state) that `convert` turns into an XDMF series.
#include <memory>
#include <string>

#include "filmdem/film.hpp"

namespace filmdem {

namespace h5 {
class Writer;
}

class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::string& path, const Film& first);
  ~TrajectoryWriter();
  void append(std::int64_t step, double time, const std::vector<Vec3>& position,
              const std::vector<Vec3>& velocity);
  void finish(const std::vector<ProvenanceEntry>& chain);
  // finish() into `path` (same directory) instead of the path given at construction.
  void finish_as(const std::string& path, const std::vector<ProvenanceEntry>& chain);
  long frames() const { return frames_; }

 private:
  std::unique_ptr<h5::Writer> w_;
  long frames_ = 0;
};

// Joins trajectory files that one run wrote one after the other (the segments a stage commits
// at each checkpoint) into `path`: the header, box and static data of the first, then every
// frame of each in order.
void join_trajectories(const std::vector<std::string>& parts, const std::string& path,
                       const std::vector<ProvenanceEntry>& chain);

}  // namespace filmdem
