#pragma once
// The options of every tool that reads a film: --group, --frame, --radius.
#include <boost/program_options.hpp>

#include "filmdem/film.hpp"

namespace filmdem {

struct FilmReadOptions {
  std::string group;
  long frame = -1;
  double radius = 0;
  void add_to(boost::program_options::options_description& d);
  ReadOptions resolve() const;
};

}  // namespace filmdem
