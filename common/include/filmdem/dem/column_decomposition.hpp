#pragma once
// How a distributed run divides a film among ranks: columns in x and y (the axes along which films
// are periodic and keep their extent; they collapse in z). px slabs along x, each cut into py
// columns along y at its own heights, so that both cuts can follow where the primaries are. A rank
// owns the primaries whose centre lies in its column and holds copies (ghosts) of those within the
// ghost width of it, across rank boundaries and the periodic seam alike.
#include <algorithm>
#include <cmath>
#include <vector>

#include "filmdem/film.hpp"

namespace filmdem::dem {

class ColumnDecomposition {
 public:
  ColumnDecomposition() = default;
  // ranks split as px x py with px / py close to the box's Lx / Ly; equal columns to begin with.
  ColumnDecomposition(const Box& box, int ranks, double ghost_width);
  int ranks() const { return px_ * py_; }
  int px() const { return px_; }
  int py() const { return py_; }
  double ghost_width() const { return ghost_width_; }
  int owner(const Vec3& p) const;
  // Ranks other than `owner` whose column is closer than the ghost width to p (minimum image).
  void ghost_ranks(const Vec3& p, int owner, std::vector<int>& out) const;
  // Column of rank r: [x0, x1) x [y0, y1).
  void column(int r, double& x0, double& x1, double& y0, double& y1) const;
  // Histogram resolution of balance(): bins per slab (x) and per column (y).
  static constexpr int bins_per_cut = 64;
  // New x cuts at equal quantiles of `x_weight` (bins of the x range, px * bins_per_cut of them).
  void balance_x(const std::vector<double>& x_weight);
  // New y cuts of each slab from `y_weight`[slab * nbins + bin] (py * bins_per_cut bins each).
  void balance_y(const std::vector<double>& y_weight);
  // Both: new x cuts, then new y cuts per slab, from the weights of the primaries one process
  // counts (each(add) calls add(position, weight) for each) with sum(histogram) adding in the
  // others' (every process then cuts alike). The list builds and rank 0's first cut of the input
  // both balance through this.
  template <class Each, class Sum>
  void balance(Each&& each, Sum&& sum) {
    std::vector<double> hx(x_bins(), 0.0);
    each([&](const Vec3& p, double w) { hx[x_bin(p.x())] += w; });
    sum(hx);
    balance_x(hx);
    const auto yb = static_cast<std::size_t>(y_bins());
    std::vector<double> hy(static_cast<std::size_t>(px_) * yb, 0.0);
    each([&](const Vec3& p, double w) { hy[slab(p.x()) * yb + y_bin(p.y())] += w; });
    sum(hy);
    balance_y(hy);
  }
  int x_bins() const { return px_ * bins_per_cut; }
  int y_bins() const { return py_ * bins_per_cut; }
  int x_bin(double x) const;
  int y_bin(double y) const;
  int slab(double x) const;

 private:
  double lo_[2] = {0, 0}, len_[2] = {1, 1};
  bool periodic_[2] = {true, true};
  int px_ = 1, py_ = 1;
  double ghost_width_ = 0;
  std::vector<double> xcut_;               // px + 1
  std::vector<std::vector<double>> ycut_;  // per slab, py + 1
};

// Load balance by measured time: each rank's weight is the cost of a unit of its work relative to
// the others (the cuts give every rank an equal share of work x weight). Feedback on what the ranks
// measured, not a model of it: a rank busier than the mean over the last window (compute time,
// waiting excluded) has its weight multiplied by the square root of the ratio, then the weights
// are normalised to a mean of 1 and kept within [1/4, 4]. The square root damps the step: it
// halves the (logarithmic) error of a lasting speed ratio each window (a third slower: within 1%
// after 5 windows), and a single noisy window moves the weight half as far as its error. Busy times
// <= 0 (not measured) leave the weights alone.
inline void correct_rank_weights(std::vector<double>& weight, const std::vector<double>& busy) {
  const std::size_t P = busy.size();
  weight.resize(P, 1.0);
  double mean_busy = 0;
  for (double b : busy) {
    if (!(b > 0)) return;
    mean_busy += b / static_cast<double>(P);
  }
  double mean_weight = 0;
  for (std::size_t r = 0; r < P; ++r) {
    weight[r] *= std::sqrt(busy[r] / mean_busy);
    mean_weight += weight[r] / static_cast<double>(P);
  }
  for (double& w : weight) w = std::clamp(w / mean_weight, 0.25, 4.0);
}

}  // namespace filmdem::dem
