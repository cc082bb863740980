#include "filmdem/sphere_grid.hpp"

#include <algorithm>
#include <cmath>

#include "filmdem/error.hpp"
#include "filmdem/memory_limit.hpp"

namespace filmdem {

namespace {
int wrap(int i, int n) {
  return ((i % n) + n) % n;
}
}  // namespace

SphereGrid::SphereGrid(const Film& f, double cell) : box_(f.box) {
  if (!box_.periodic[0] || !box_.periodic[1])
    throw DataError("the analysers need a box periodic in x and y (the film's lateral boundary)");
  const std::size_t n = f.size();
  if (n == 0) throw DataError("the film has no particles");
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  r_ = f.radius;
  z0_ = 1e300;
  z1_ = -1e300;
  double rsum = 0;
  periodic_z_ = box_.periodic[2];
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = f.position[i] - box_.offset;
    x_[i] = p.x() - box_.edges.x() * std::floor(p.x() / box_.edges.x());
    y_[i] = p.y() - box_.edges.y() * std::floor(p.y() / box_.edges.y());
    // Periodic in z too (a bulk packing): z like x and y, from the box's bottom.
    z_[i] = periodic_z_
                ? box_.offset.z() + p.z() - box_.edges.z() * std::floor(p.z() / box_.edges.z())
                : f.position[i].z();
    z0_ = std::min(z0_, z_[i] - r_[i]);
    z1_ = std::max(z1_, z_[i] + r_[i]);
    rmax_ = std::max(rmax_, r_[i]);
    rsum += r_[i];
  }
  if (periodic_z_) {  // the region is the box, whatever the spheres
    z0_ = box_.offset.z();
    z1_ = box_.offset.z() + box_.edges.z();
  }
  // Overlap table: cells about two mean radii, so a point tests few spheres and a sphere sits in
  // few cells. Centre table: coarser cells, since gather() scans ranges of many radii.
  if (cell <= 0) cell = 2 * rsum / static_cast<double>(n);
  fine_.setup(box_.edges.x(), box_.edges.y(), z1_ - z0_, cell, periodic_z_);
  coarse_.setup(box_.edges.x(), box_.edges.y(), z1_ - z0_, std::max(4 * cell, 2 * rmax_),
                periodic_z_);
  if (fine_.count() > (1ull << 31)) throw DataError("film too large for the analysis grid");
  {
    // Every sphere is listed in each fine cell it touches: estimate the lists before building.
    double entries = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double cells = 1;
      for (int k = 0; k < 3; ++k)
        cells *= std::min(static_cast<double>(fine_.n[k]), 2 * r_[i] / fine_.h[k] + 2);
      entries += cells;
    }
    require_memory(4.0 * (entries + static_cast<double>(fine_.count() + coarse_.count())) +
                       32.0 * static_cast<double>(n),
                   "the analysis grid of this film (" + std::to_string(fine_.count()) +
                       " cells for " + std::to_string(n) + " spheres)");
  }
  const std::size_t nfine = fine_.count(), ncoarse = coarse_.count();
  overlap_start_.assign(nfine + 1, 0);
  centre_start_.assign(ncoarse + 1, 0);
  auto overlap_cells = [&](std::size_t i, auto&& visit) {
    const double c[3] = {x_[i], y_[i], z_[i] - z0_};
    int a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = static_cast<int>(std::floor((c[k] - r_[i]) / fine_.h[k]));
      b[k] = static_cast<int>(std::floor((c[k] + r_[i]) / fine_.h[k]));
    }
    b[0] = std::min(b[0], a[0] + fine_.n[0] - 1);
    b[1] = std::min(b[1], a[1] + fine_.n[1] - 1);
    if (periodic_z_) {
      b[2] = std::min(b[2], a[2] + fine_.n[2] - 1);
    } else {
      a[2] = std::max(a[2], 0);
      b[2] = std::min(b[2], fine_.n[2] - 1);
    }
    for (int iz = a[2]; iz <= b[2]; ++iz)
      for (int iy = a[1]; iy <= b[1]; ++iy)
        for (int ix = a[0]; ix <= b[0]; ++ix)
          visit(fine_.index(wrap(ix, fine_.n[0]), wrap(iy, fine_.n[1]), wrap(iz, fine_.n[2])));
  };
  auto centre_cell = [&](std::size_t i) {
    const int cx = wrap(static_cast<int>(x_[i] / coarse_.h[0]), coarse_.n[0]);
    const int cy = wrap(static_cast<int>(y_[i] / coarse_.h[1]), coarse_.n[1]);
    const int cz = periodic_z_ ? wrap(static_cast<int>((z_[i] - z0_) / coarse_.h[2]), coarse_.n[2])
                               : std::clamp(static_cast<int>((z_[i] - z0_) / coarse_.h[2]), 0,
                                            coarse_.n[2] - 1);
    return coarse_.index(cx, cy, cz);
  };
  // Each table in two passes over the spheres: count per cell, then fill.
  for (std::size_t i = 0; i < n; ++i) {
    overlap_cells(i, [&](std::size_t c) { ++overlap_start_[c + 1]; });
    ++centre_start_[centre_cell(i) + 1];
  }
  for (std::size_t c = 0; c < nfine; ++c) overlap_start_[c + 1] += overlap_start_[c];
  for (std::size_t c = 0; c < ncoarse; ++c) centre_start_[c + 1] += centre_start_[c];
  overlap_.resize(overlap_start_[nfine]);
  centre_.resize(centre_start_[ncoarse]);
  std::vector<std::uint32_t> ofill(overlap_start_.begin(), overlap_start_.end() - 1);
  std::vector<std::uint32_t> cfill(centre_start_.begin(), centre_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    overlap_cells(i, [&](std::size_t c) { overlap_[ofill[c]++] = static_cast<std::uint32_t>(i); });
    centre_[cfill[centre_cell(i)]++] = static_cast<std::uint32_t>(i);
  }
}

void SphereGrid::Cells::setup(double lx, double ly, double lz, double cell, bool periodic_z) {
  n[0] = std::max(1, static_cast<int>(lx / cell));
  n[1] = std::max(1, static_cast<int>(ly / cell));
  // A periodic axis needs whole cells of at least `cell` (the searches wrap by cell counts).
  n[2] = std::max(
      1, periodic_z ? static_cast<int>(lz / cell) : static_cast<int>(std::ceil(lz / cell)));
  h[0] = lx / n[0];
  h[1] = ly / n[1];
  h[2] = std::max(lz / n[2], 1e-30);
}

bool SphereGrid::inside(const Vec3& p) const {
  double zr = p.z() - z0_;
  const double lz = z1_ - z0_;
  if (periodic_z_)
    zr -= lz * std::floor(zr / lz);
  else if (zr < 0 || zr > lz)
    return false;
  const double lx = box_.edges.x(), ly = box_.edges.y();
  double px = p.x() - box_.offset.x(), py = p.y() - box_.offset.y();
  px -= lx * std::floor(px / lx);
  py -= ly * std::floor(py / ly);
  const int ix = std::min(static_cast<int>(px / fine_.h[0]), fine_.n[0] - 1);
  const int iy = std::min(static_cast<int>(py / fine_.h[1]), fine_.n[1] - 1);
  const int iz = std::min(static_cast<int>(zr / fine_.h[2]), fine_.n[2] - 1);
  const std::size_t c = fine_.index(ix, iy, iz);
  for (std::uint32_t k = overlap_start_[c]; k < overlap_start_[c + 1]; ++k) {
    const std::uint32_t i = overlap_[k];
    double dx = px - x_[i], dy = py - y_[i];
    dx -= lx * std::round(dx / lx);
    dy -= ly * std::round(dy / ly);
    double dz = p.z() - z_[i];
    if (periodic_z_) {
      dz = z0_ + zr - z_[i];
      dz -= lz * std::round(dz / lz);
    }
    if (dx * dx + dy * dy + dz * dz <= r_[i] * r_[i]) return true;
  }
  return false;
}

std::size_t SphereGrid::gather(const Vec3& p, double reach, std::vector<double>& dxs,
                               std::vector<double>& dys, std::vector<double>& dzs,
                               std::vector<double>& rs) const {
  const double lx = box_.edges.x(), ly = box_.edges.y();
  double px = p.x() - box_.offset.x(), py = p.y() - box_.offset.y();
  px -= lx * std::floor(px / lx);
  py -= ly * std::floor(py / ly);
  const double range = reach + rmax_;
  const Cells& g = coarse_;
  const int ax = static_cast<int>(std::floor((px - range) / g.h[0]));
  const int bx = std::min(static_cast<int>(std::floor((px + range) / g.h[0])), ax + g.n[0] - 1);
  const int ay = static_cast<int>(std::floor((py - range) / g.h[1]));
  const int by = std::min(static_cast<int>(std::floor((py + range) / g.h[1])), ay + g.n[1] - 1);
  const double lz = z1_ - z0_;
  double pz = p.z() - z0_;
  if (periodic_z_) pz -= lz * std::floor(pz / lz);
  int az = static_cast<int>(std::floor((pz - range) / g.h[2]));
  int bz = static_cast<int>(std::floor((pz + range) / g.h[2]));
  if (periodic_z_) {
    bz = std::min(bz, az + g.n[2] - 1);
  } else {
    az = std::max(0, az);
    bz = std::min(g.n[2] - 1, bz);
  }
  std::size_t found = 0;
  for (int iz = az; iz <= bz; ++iz)
    for (int iy = ay; iy <= by; ++iy)
      for (int ix = ax; ix <= bx; ++ix) {
        const std::size_t c = g.index(wrap(ix, g.n[0]), wrap(iy, g.n[1]), wrap(iz, g.n[2]));
        for (std::uint32_t k = centre_start_[c]; k < centre_start_[c + 1]; ++k) {
          const std::uint32_t i = centre_[k];
          double dx = x_[i] - px, dy = y_[i] - py;
          dx -= lx * std::round(dx / lx);
          dy -= ly * std::round(dy / ly);
          double dz = z_[i] - p.z();
          if (periodic_z_) {
            dz = z_[i] - z0_ - pz;
            dz -= lz * std::round(dz / lz);
          }
          const double lim = reach + r_[i];
          if (dx * dx + dy * dy + dz * dz > lim * lim) continue;
          dxs.push_back(dx);
          dys.push_back(dy);
          dzs.push_back(dz);
          rs.push_back(r_[i]);
          ++found;
        }
      }
  return found;
}

}  // namespace filmdem
