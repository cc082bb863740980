#pragma once
// The film: the one in-memory model of what every tool reads and writes (docs/file-format.md).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "filmdem/bridge_history.hpp"
#include "filmdem/provenance.hpp"

namespace filmdem {

using Vec3 = Eigen::Vector3d;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles for HDF5 I/O");

// Orthorhombic simulation box [offset, offset + edges]. A film is periodic in x and y; z is open
// (edges[2] is then only the extent of the region the particles were placed in).
struct Box {
  Vec3 offset = Vec3::Zero();
  Vec3 edges = Vec3::Zero();
  std::array<bool, 3> periodic{false, false, false};
};

// One observable time series (H5MD time element): /observables/<name>/{step,time,value}.
struct TimeSeries {
  std::string unit;
  std::vector<std::int64_t> step;
  std::vector<double> time, value;
  void push(std::int64_t s, double t, double v) {
    step.push_back(s);
    time.push_back(t);
    value.push_back(v);
  }
};

struct Film {
  Box box;
  std::int64_t step = 0;                           // frame (step, time) the state below belongs to
  double time = 0.0;                               // s
  std::vector<Vec3> position;                      // m
  std::vector<double> radius;                      // nominal radius, m
  std::vector<std::int64_t> aggregate;             // aggregate label
  std::vector<std::int64_t> id;                    // particle identifier, stable across tools
  std::vector<Vec3> velocity, angular_velocity;    // m/s, rad/s; empty when not present
  std::vector<std::array<double, 4>> orientation;  // unit quaternion (w, x, y, z); empty if absent
  std::vector<SinterBridge> bridges;               // /connectivity/sinter_bridges + state
  std::map<std::string, TimeSeries> observables;   // /observables/<name>
  std::vector<ProvenanceEntry> provenance;         // chain, oldest first
  // Extra named arrays that a stage keeps with the film (e.g. contact history), written under
  // /filmdem/<name>; values are stored flat with the given trailing shape.
  struct Extra {
    std::vector<std::int64_t> dims;
    std::vector<double> values;
    std::string unit;
  };
  std::map<std::string, Extra> extras;

  std::size_t size() const { return position.size(); }
  // Checks internal consistency (array sizes, finite values, radii > 0, bridge indices); `where`
  // names the origin in messages. Throws DataError.
  void validate(const std::string& where) const;
};

struct ReadOptions {
  std::string group;             // particle group under /particles; empty: "all" or the only one
  std::optional<long> frame;     // frame index; negative counts from the end; default: last
  std::optional<double> radius;  // radius (m) for files without a radius dataset
};

// Reads a film file (or another code's H5MD file). `-` reads stdin.
Film read_film(const std::string& path, const ReadOptions& options = {});
// The same from the bytes of a film file (a distributed run reads on rank 0 and broadcasts).
Film read_film_image(const std::vector<char>& image, const std::string& name,
                     const ReadOptions& options = {});

// Writes a film file atomically (temporary name, then rename; `-` writes to stdout).
void write_film(const std::string& path, const Film& film);
// The bytes of that file (read back with read_film_image).
std::vector<char> film_image(const Film& film);

namespace h5 {
class Writer;
}
// The H5MD header and /particles/all/box of a film file (shared by write_film and trajectories).
void write_header_and_box(h5::Writer& w, const Film& film);

// Total volume of the spheres (no overlap correction), m^3.
double sphere_volume(const Film& film);

}  // namespace filmdem
