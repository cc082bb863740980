// convert: text sphere lists and LAMMPS data files to film files; film files to XYZ and XDMF.
#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/text_formats.hpp"
#include "filmdem/units.hpp"

using namespace filmdem;

namespace {
std::string by_extension(const std::string& path, const std::string& fallback) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".h5") || ends(".hdf5") || ends(".h5md")) return "film";
  if (ends(".xyz")) return "xyz";
  if (ends(".xmf") || ends(".xdmf")) return "xdmf";
  if (ends(".data") || ends(".lmp")) return "lammps";
  return fallback;
}
}  // namespace

int main(int argc, char** argv) {
  return run_tool("convert", [&] {
    Cli cli("convert", "INPUT -o OUTPUT [options]",
            "Converts sphere lists (x y z r [aggregate]) and LAMMPS data files into film files,\n"
            "and film files into extended XYZ text or an XDMF sidecar that ParaView opens.",
            "convert spheres.txt --length-unit nm --box 200,200,300 -o film.h5");
    std::string from, to, unit, columns, box, boundary, group;
    double shift = 0, radius = 0;
    long frame = -1;
    cli.options().add_options()("from", po::value(&from)->default_value("auto"),
                                "input format: auto, text, lammps, film")(
        "to", po::value(&to)->default_value("auto"), "output format: auto, film, xyz, xdmf")(
        "length-unit", po::value(&unit)->default_value("m"),
        "length unit of text input / XYZ output")(
        "columns", po::value(&columns)->default_value("x,y,z,r,aggregate"),
        "text columns: x,y,z,r|d,aggregate,id,skip")("radius-shift",
                                                     po::value(&shift)->default_value(0),
                                                     "add to every radius (m), e.g. -0.075e-9")(
        "box", po::value(&box), "box edges LX,LY,LZ (input length unit); default: bounding box")(
        "boundary", po::value(&boundary),
        "periodic/none per axis (default with --box: periodic,periodic,none)")(
        "group", po::value(&group), "H5MD particle group of a film input")(
        "frame", po::value(&frame)->default_value(-1),
        "frame of a film input (negative: from the end)")("radius", po::value(&radius),
                                                          "radius (m) for H5MD inputs without one");
    cli.inputs(1, 1);
    cli.needs_output(true);
    auto vm = cli.parse(argc, argv);
    const std::string in = cli.common().inputs[0], out = cli.common().output;
    if (from == "auto") from = by_extension(in, "text");
    if (to == "auto") to = by_extension(out, "");
    if (to.empty()) throw UsageError("cannot tell the output format from '" + out + "'; use --to");
    double scale;
    try {
      scale = units::to_si(unit);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--length-unit: ") + e.what());
    }
    if (to == "xdmf") {
      if (from != "film")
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
      film = read_film(in, ro);
    } else if (from == "text") {
      SphereListOptions so;
      so.columns.clear();
      std::stringstream ss(columns);
      for (std::string c; std::getline(ss, c, ',');) so.columns.push_back(c);
      so.length_scale = scale;
      so.radius_shift = shift;
      film = read_sphere_list(in, so);
    } else if (from == "lammps") {
      film = read_lammps_data(in, scale);
    } else {
      throw UsageError("--from: unknown format '" + from + "'");
    }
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
    } else {
      throw UsageError("--to: unknown format '" + to + "'");
    }
    return 0;
  });
}
