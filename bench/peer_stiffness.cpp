// The Hertz constants a peer code needs to apply our normal force to a film: dem-run sets
// F = C delta^1.5 per pair of size classes with C = -F_nb(d_m) / delta_0^1.5 (hertz_repulsion.hpp,
// the engine's hertz_coef_), which LAMMPS' `hertz` writes as k_n sqrt(R*) delta^1.5 and LIGGGHTS'
// `hertz` as (4/3) E* sqrt(R*) delta^1.5. Usage: peer_stiffness FILM.h5. Prints, for the pair of
// the film's most populated class with itself: C, R* (contact radii), LAMMPS k_n, LIGGGHTS Young's
// modulus for the given Poisson ratio (E* = Y / (2 (1 - nu^2)) for two equal materials), and
// the number of classes (1 means every pair of the film gets exactly these constants).
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/dem/scene.hpp"
#include "filmdem/film.hpp"

using namespace filmdem;
using namespace filmdem::dem;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: peer_stiffness FILM.h5 [poisson_ratio]\n");
    return 2;
  }
  const Film film = read_film(argv[1]);
  const double nu = argc > 2 ? std::atof(argv[2]) : 0.28;
  const Scene scene;
  std::vector<double> diameters;
  for (double r : film.radius) diameters.push_back(2 * r);
  const AdhesionTable table(scene.sizes, scene.capillary, scene.solvation, scene.table, diameters,
                            true, true);
  std::map<int, long> members;
  for (double d : diameters) ++members[table.classify(d)];
  int top = members.begin()->first;
  for (const auto& [c, n] : members)
    if (n > members[top]) top = c;
  const double d = table.class_diameter(top);
  const double d0 = scene.sizes.contact_offset;
  const double coef = -table.contact_force(table.pair_index(top, top)) / (d0 * std::sqrt(d0));
  const double reff = 0.25 * scene.sizes.contact_diameter(d);  // R* of two equal contact spheres
  const double kn = coef / std::sqrt(reff);
  const double estar = 0.75 * kn;
  std::printf(
      "class_diameter %.9g\ncontact_radius %.9g\nC %.9g\nR_eff %.9g\nlammps_kn %.9g\n"
      "liggghts_youngs_modulus %.9g\npoisson_ratio %.9g\nclasses %d\nclass_share %.6f\n",
      d, 0.5 * scene.sizes.contact_diameter(d), coef, reff, kn, 2 * estar * (1 - nu * nu), nu,
      table.classes(), static_cast<double>(members[top]) / static_cast<double>(diameters.size()));
  return 0;
}
