#pragma once
// Text interchange: sphere lists, extended XYZ, and the XDMF sidecar for ParaView (the files of
// LAMMPS and LIGGGHTS: peer_formats.hpp).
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
// header line; gzip too). `-` reads stdin (`stdin_bytes`: stdin already read). Box: bounding box,
// non-periodic (callers may replace it).
Film read_sphere_list(const std::string& path, const SphereListOptions& options,
                      const std::vector<char>* stdin_bytes = nullptr);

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
