// convert: sphere lists, LAMMPS/LIGGGHTS dumps and data files, other codes' H5MD -> film files;
// film files -> XYZ, XDMF, LAMMPS and LIGGGHTS data files.
#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/peer_formats.hpp"
#include "filmdem/text_formats.hpp"
#include "filmdem/text_input.hpp"
#include "filmdem/units.hpp"

using namespace filmdem;

namespace {
std::string by_extension(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".h5") || ends(".hdf5") || ends(".h5md")) return "film";
  if (ends(".xyz")) return "xyz";
  if (ends(".xmf") || ends(".xdmf")) return "xdmf";
  if (ends(".data") || ends(".lmp")) return "lammps";
  return "";
}
}  // namespace

int main(int argc, char** argv) {
  return run_tool("convert", [&] {
    Cli cli("convert", "INPUT -o OUTPUT [options]",
            "Reads sphere lists (x y z r [aggregate]), LAMMPS and LIGGGHTS dumps (dump custom or\n"
            "atom, gzip too) and data files (write_data), and other codes' H5MD into film files;\n"
            "writes films as XYZ, an XDMF sidecar for ParaView, or LAMMPS / LIGGGHTS data files.\n"
            "The input format is told from the file's first lines.",
            "convert dump.pack.gz --frame -1 -o pack.h5");
    std::string from, to, unit, columns, box, boundary, group, style, agg;
    double shift = 0, radius = 0, density = 4230;
    long frame = -1;
    cli.options().add_options()("from", po::value(&from)->default_value("auto"),
                                "input format: auto, text, dump, lammps, film")(
        "to", po::value(&to)->default_value("auto"),
        "output format: auto (by extension), film, xyz, xdmf, lammps, liggghts")(
        "length-unit", po::value(&unit)->default_value("m"),
        "length unit of text, dump and data files, and of XYZ output")(
        "columns", po::value(&columns)->default_value("x,y,z,r,aggregate"),
        "text columns: x,y,z,r|d,aggregate,id,skip")(
        "radius-shift", po::value(&shift)->default_value(0),
        "add to every radius read or written (m), e.g. -0.075e-9 from DEM to nominal radii")(
        "box", po::value(&box), "box edges LX,LY,LZ (input length unit); default: bounding box")(
        "boundary", po::value(&boundary),
        "periodic/none per axis (default with --box and for data files: periodic,periodic,none)")(
        "group", po::value(&group), "H5MD particle group of a film input")(
        "frame", po::value(&frame)->default_value(-1),
        "frame of a film or dump input (negative: from the end)")(
        "radius", po::value(&radius), "radius (m) for inputs without one (H5MD, dump atom)")(
        "aggregate-column", po::value(&agg),
        "dump column with the aggregate label (default: mol, molecule or a *clust* compute)")(
        "atom-style", po::value(&style),
        "data files: atom style (read: default from the file; write: default sphere for "
        "lammps, hybrid granular molecular for liggghts)")(
        "density", po::value(&density)->default_value(density),
        "data output: particle density, written as given (kg/m3 for units si)");
    cli.inputs(1, 1);
    cli.needs_output(true);
    auto vm = cli.parse(argc, argv);
    const std::string in = cli.common().inputs[0], out = cli.common().output;
    if (to == "auto") to = by_extension(out);
    if (to.empty()) throw UsageError("cannot tell the output format from '" + out + "'; use --to");
    double scale;
    try {
      scale = units::to_si(unit);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--length-unit: ") + e.what());
    }
    std::vector<char> piped;  // stdin, read once to tell its format
    // A film by its name (a damaged one is then reported as such), anything else by its content.
    if (from == "auto")
      from = by_extension(in) == "film" ? "film" : detect_format(sniff(in, &piped));
    if (to == "xdmf") {
      if (from != "film" || in == "-")
        throw UsageError("an XDMF sidecar describes a film file; give one as input");
      write_xdmf(out, in);
      return 0;
    }
    Film film;
    if (from == "film") {
      ReadOptions ro;
      ro.group = group;
      ro.frame = frame;
      if (vm.count("radius")) ro.radius = radius;
      film =
          in == "-" && !piped.empty() ? read_film_image(piped, "<stdin>", ro) : read_film(in, ro);
    } else if (from == "text") {
      SphereListOptions so;
      so.columns.clear();
      std::stringstream ss(columns);
      for (std::string c; std::getline(ss, c, ',');) so.columns.push_back(c);
      so.length_scale = scale;
      so.radius_shift = shift;
      film = read_sphere_list(in, so, &piped);
    } else if (from == "dump") {
      DumpReadOptions d;
      d.frame = frame;
      d.length_scale = scale;
      d.length_scale_given = !vm["length-unit"].defaulted();
      if (vm.count("radius")) d.radius = radius;
      d.aggregate_column = agg;
      film = read_lammps_dump(in, d, &piped);
    } else if (from == "lammps") {
      DataReadOptions d;
      d.length_scale = scale;
      d.atom_style = style;
      film = read_lammps_data(in, d, &piped);
    } else {
      throw UsageError("--from: unknown format '" + from + "'");
    }
    if (from == "dump" || from == "lammps")
      for (double& r : film.radius) r += shift;
    if (vm.count("box")) {
      auto e = parse_list(box, "box");
      if (e.size() != 3) throw UsageError("--box needs LX,LY,LZ");
      for (int k = 0; k < 3; ++k) {
        require_positive(e[k], "box");
        film.box.edges[k] = e[k] * scale;
      }
      film.box.offset.setZero();
      film.box.periodic = {true, true, false};
    }
    if (vm.count("boundary")) film.box.periodic = parse_boundary(boundary);
    if (to == "xyz") {
      write_xyz(out, film, scale, unit);
    } else if (to == "film") {
      film.provenance.push_back(cli.provenance(vm, false));
      write_film(out, film);
    } else if (to == "lammps" || to == "liggghts") {
      DataWriteOptions d;
      d.atom_style = !style.empty()   ? style
                     : to == "lammps" ? "sphere"
                                      : "hybrid granular molecular";
      d.density = density;
      d.length_scale = scale;
      d.radius_shift = from == "film" ? shift : 0.0;
      d.title = "LAMMPS data file written by filmdem convert from " + in;
      write_lammps_data(out, film, d);
    } else {
      throw UsageError("--to: unknown format '" + to + "'");
    }
    return 0;
  });
}
