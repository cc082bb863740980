#include "filmdem/film_options.hpp"

namespace filmdem {

namespace po = boost::program_options;

void FilmReadOptions::add_to(po::options_description& d) {
  po::options_description in("Input (H5MD files of other codes)");
  in.add_options()("group", po::value(&group),
                   "particle group under /particles (default: all or the only one)")(
      "frame", po::value(&frame)->default_value(-1), "frame to read; negative counts from the end")(
      "radius", po::value(&radius)->default_value(0), "radius (m) for files without one");
  d.add(in);
}

ReadOptions FilmReadOptions::resolve() const {
  ReadOptions o;
  o.group = group;
  o.frame = frame;
  if (radius > 0) o.radius = radius;
  return o;
}

}  // namespace filmdem
