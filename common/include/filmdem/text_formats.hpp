#pragma once
// Text interchange: sphere lists, LAMMPS data files, extended XYZ, and the XDMF sidecar for
// ParaView.
#include <string>
#include <vector>

#include "filmdem/film.hpp"

namespace filmdem {

struct SphereListOptions {
  // Column names in order: x, y, z, r (radius), d (diameter), aggregate, id, skip. Trailing columns
  // after the listed ones are ignored; `aggregate` and `id` may be absent.
  std::vector<std::string> columns{"x", "y", "z", "r", "aggregate"};
  double length_scale = 1.0;  // factor to metres of the file's lengths
  double radius_shift = 0.0;  // added to every radius after scaling (m)
};

// Reads `x y z r [aggregate]` lines (whitespace or comma separated, '#' comments, an optional
// header line). `-` reads stdin. Box: bounding box, non-periodic (callers may replace it).
Film read_sphere_list(const std::string& path, const SphereListOptions& options);

// Reads a LAMMPS data file with atom style sphere or bpm/sphere (from the `Atoms # style` comment),
// including the Velocities section. `length_scale` converts its lengths to metres.
Film read_lammps_data(const std::string& path, double length_scale);

// Writes extended XYZ (OVITO/ASE): lengths divided by `length_scale` (e.g. 1e-9 for nm).
void write_xyz(const std::string& path, const Film& film, double length_scale,
               const std::string& unit_name);

// Writes an XDMF 2 sidecar describing every position frame of the film file `h5_path` (points with
// radius and aggregate attributes, a temporal collection when there are several frames).
void write_xdmf(const std::string& xmf_path, const std::string& h5_path);

// Parses "periodic,periodic,none" into flags; throws UsageError.
std::array<bool, 3> parse_boundary(const std::string& text);

// Writes text atomically: to `path.tmp.*`, then rename; "-" writes to stdout.
void write_text_atomic(const std::string& path, const std::string& content);

}  // namespace filmdem
