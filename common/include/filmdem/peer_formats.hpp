#pragma once
// Files of the codes our users come from: LAMMPS and LIGGGHTS `dump custom` / `dump atom` text
// (gzip too) and data files (`write_data`), read into films; films written as data files either
// code reads. docs/file-format.md lists the variants.
#include <string>
#include <vector>

#include "filmdem/film.hpp"

namespace filmdem {

// What a file is, from its first bytes (decompressed): "film" (HDF5), "dump" (ITEM: lines),
// "lammps" (a data file: a title line, then header lines such as "N atoms"), or "text".
std::string detect_format(const std::string& head);

struct DumpReadOptions {
  long frame = -1;            // frame index; negative counts from the end
  double length_scale = 1.0;  // the dump's length unit in metres (default: ITEM: UNITS or SI)
  bool length_scale_given = false;
  double radius = 0.0;           // radius (m) for dumps without a radius or diameter column
  std::string aggregate_column;  // column holding the aggregate label (default: mol, molecule,
                                 // or a compute/fix column whose name contains "clust")
};

// Reads one frame of a dump. `stdin_bytes`: the bytes of stdin when the path is "-" and they were
// already read to detect the format.
Film read_lammps_dump(const std::string& path, const DumpReadOptions& options,
                      const std::vector<char>* stdin_bytes = nullptr);

struct DataReadOptions {
  double length_scale = 1.0;
  // The atom style of the Atoms section: sphere, granular, bpm/sphere or "hybrid SUB ..."; empty:
  // from the section's comment, else told from the column count (docs/file-format.md).
  std::string atom_style;
};

Film read_lammps_data(const std::string& path, const DataReadOptions& options,
                      const std::vector<char>* stdin_bytes = nullptr);

struct DataWriteOptions {
  std::string atom_style = "sphere";  // sphere, granular, bpm/sphere, or "hybrid sphere bond" ...
  double density = 4230.0;            // written as it is: kg/m3 for units si (TiO2, the model)
  double length_scale = 1.0;          // the data file's length unit in metres
  double radius_shift = 0.0;          // added to every radius written (m)
  std::string title;                  // first line
};

// Writes a data file that LAMMPS (atom style as given) or LIGGGHTS (granular, hybrid granular
// molecular) reads with read_data; the aggregate label is the molecule ID where the style has one.
void write_lammps_data(const std::string& path, const Film& film, const DataWriteOptions& options);

}  // namespace filmdem
