#pragma once
// Cell lists over a film's spheres for the analysers: "is this point inside any sphere" in one
// cell, and "which spheres are near this point" over a range of cells. Periodic in x and y, and in
// z too when the box is (bulk packings of other codes).
#include <cstdint>
#include <vector>

#include "filmdem/film.hpp"

namespace filmdem {

class SphereGrid {
 public:
  // `cell` is the cell edge; 0 picks one from the radii. Lateral edges come from the box (periodic
  // in x and y required); z spans the spheres.
  SphereGrid(const Film& film, double cell = 0);

  // True if p lies inside (or on) any sphere. p.x, p.y may be anywhere (wrapped); z anywhere.
  bool inside(const Vec3& p) const;

  // Spheres whose surface comes within `reach` of p: relative centre (minimum image) and radius,
  // appended to the SoA arrays. Returns the number found.
  std::size_t gather(const Vec3& p, double reach, std::vector<double>& dx, std::vector<double>& dy,
                     std::vector<double>& dz, std::vector<double>& r) const;

  // The z range: the spheres' extent, or the box when it is periodic in z.
  double z_min() const { return z0_; }
  double z_max() const { return z1_; }
  double max_radius() const { return rmax_; }
  bool periodic_z() const { return periodic_z_; }
  const Box& box() const { return box_; }

 private:
  // A regular grid of cells over [0, Lx) x [0, Ly) x [z0, z1].
  struct Cells {
    double h[3] = {0, 0, 0};
    int n[3] = {1, 1, 1};
    void setup(double lx, double ly, double lz, double cell, bool periodic_z);
    std::size_t index(int ix, int iy, int iz) const {
      return (static_cast<std::size_t>(iz) * n[1] + iy) * n[0] + ix;
    }
    std::size_t count() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  };
  Box box_;
  double z0_ = 0, z1_ = 0, rmax_ = 0;
  bool periodic_z_ = false;
  Cells fine_, coarse_;  // fine: overlap table; coarse: centre table
  std::vector<double> x_, y_, z_, r_;
  // Compressed rows: spheres overlapping each cell (for inside()), spheres centred in each cell
  // (for gather()).
  std::vector<std::uint32_t> overlap_start_, overlap_, centre_start_, centre_;
};

}  // namespace filmdem
