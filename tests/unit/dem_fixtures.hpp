#pragma once
// Small scenes for the engine tests.
#include <vector>

#include "filmdem/dem/engine.hpp"
#include "filmdem/film.hpp"

namespace fixtures {

struct Sphere {
  filmdem::Vec3 x;
  double diameter;
  long aggregate;
  filmdem::Vec3 v = filmdem::Vec3::Zero(), w = filmdem::Vec3::Zero();
};

// A film of the given spheres in a box of edge `box` (periodic in x, y when periodic is true).
inline filmdem::Film make_film(const std::vector<Sphere>& spheres, double box = 200e-9,
                               bool periodic = false) {
  filmdem::Film f;
  f.box.edges = filmdem::Vec3(box, box, box);
  f.box.periodic = {periodic, periodic, false};
  for (const auto& s : spheres) {
    f.position.push_back(s.x);
    f.radius.push_back(0.5 * s.diameter);
    f.aggregate.push_back(s.aggregate);
    f.id.push_back(static_cast<std::int64_t>(f.id.size()) + 1);
    f.velocity.push_back(s.v);
    f.angular_velocity.push_back(s.w);
  }
  return f;
}

inline filmdem::dem::Scene scene_with(unsigned effects, double dt = 5e-13) {
  filmdem::dem::Scene s;
  s.effects = effects;
  s.dt = dt;
  return s;
}

}  // namespace fixtures
