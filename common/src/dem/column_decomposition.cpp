#include "filmdem/dem/column_decomposition.hpp"

#include <algorithm>
#include <cmath>

#include "filmdem/error.hpp"

namespace filmdem::dem {

namespace {
// Distance from coordinate c to [a, b) along an axis of length L (minimum image if periodic).
double gap(double c, double a, double b, double L, bool periodic) {
  if (c >= a && c < b) return 0;
  if (!periodic) return c < a ? a - c : c - b;
  const double before = std::fmod(std::fmod(a - c, L) + L, L);  // c -> a going up
  const double after = std::fmod(std::fmod(c - b, L) + L, L);   // b -> c going up
  return std::min(before, after);
}

// Cuts at equal quantiles of a weight histogram over [lo, lo + len): parts + 1 positions.
std::vector<double> quantile_cuts(const double* w, int bins, int parts, double lo, double len) {
  std::vector<double> cut(parts + 1);
  cut[0] = lo;
  cut[parts] = lo + len;
  double total = 0;
  for (int b = 0; b < bins; ++b) total += w[b];
  if (!(total > 0)) {
    for (int k = 1; k < parts; ++k) cut[k] = lo + len * k / parts;
    return cut;
  }
  double acc = 0;
  int k = 1;
  for (int b = 0; b < bins && k < parts; ++b) {
    acc += w[b];
    // The cut at the bin edge where the cumulative weight first reaches k / parts, but never a
    // column narrower than one bin.
    while (k < parts && acc >= total * k / parts) {
      cut[k] = std::max(lo + len * (b + 1) / bins, cut[k - 1] + len / bins);
      ++k;
    }
  }
  for (; k < parts; ++k) cut[k] = cut[k - 1] + len / bins;
  for (int q = parts - 1; q >= 1; --q)  // keep every column at least one bin wide at the end too
    cut[q] = std::min(cut[q], cut[q + 1] - len / bins);
  return cut;
}
}  // namespace

ColumnDecomposition::ColumnDecomposition(const Box& box, int ranks, double ghost_width)
    : ghost_width_(ghost_width) {
  if (ranks < 1) throw UsageError("ranks must be >= 1");
  for (int k = 0; k < 2; ++k) {
    lo_[k] = box.offset[k];
    len_[k] = box.edges[k];
    periodic_[k] = box.periodic[k];
    if (!(len_[k] > 0)) throw DataError("the box has no extent along " + std::string(1, "xy"[k]));
  }
  // The factorisation whose columns are closest to square.
  double best = 1e300;
  for (int a = 1; a <= ranks; ++a) {
    if (ranks % a) continue;
    const int b = ranks / a;
    const double aspect = (len_[0] / a) / (len_[1] / b);
    const double score = std::fabs(std::log(aspect));
    if (score < best - 1e-12) {
      best = score;
      px_ = a;
      py_ = b;
    }
  }
  xcut_.resize(px_ + 1);
  for (int i = 0; i <= px_; ++i) xcut_[i] = lo_[0] + len_[0] * i / px_;
  ycut_.assign(px_, std::vector<double>(py_ + 1));
  for (auto& c : ycut_)
    for (int j = 0; j <= py_; ++j) c[j] = lo_[1] + len_[1] * j / py_;
}

int ColumnDecomposition::slab(double x) const {
  const auto it = std::upper_bound(xcut_.begin() + 1, xcut_.end() - 1, x);
  return static_cast<int>(it - (xcut_.begin() + 1));
}

int ColumnDecomposition::owner(const Vec3& p) const {
  const int s = slab(p.x());
  const auto& c = ycut_[s];
  const auto it = std::upper_bound(c.begin() + 1, c.end() - 1, p.y());
  return s * py_ + static_cast<int>(it - (c.begin() + 1));
}

void ColumnDecomposition::column(int r, double& x0, double& x1, double& y0, double& y1) const {
  const int s = r / py_, q = r % py_;
  x0 = xcut_[s];
  x1 = xcut_[s + 1];
  y0 = ycut_[s][q];
  y1 = ycut_[s][q + 1];
}

void ColumnDecomposition::ghost_ranks(const Vec3& p, int owner, std::vector<int>& out) const {
  out.clear();
  // Deep inside its own column a point is farther than that from every other column.
  {
    double x0, x1, y0, y1;
    column(owner, x0, x1, y0, y1);
    if (p.x() - x0 >= ghost_width_ && x1 - p.x() >= ghost_width_ && p.y() - y0 >= ghost_width_ &&
        y1 - p.y() >= ghost_width_)
      return;
  }
  const double w2 = ghost_width_ * ghost_width_;
  for (int s = 0; s < px_; ++s) {
    const double gx = gap(p.x(), xcut_[s], xcut_[s + 1], len_[0], periodic_[0]);
    if (gx >= ghost_width_) continue;
    for (int q = 0; q < py_; ++q) {
      const int r = s * py_ + q;
      if (r == owner) continue;
      const double gy = gap(p.y(), ycut_[s][q], ycut_[s][q + 1], len_[1], periodic_[1]);
      if (gx * gx + gy * gy < w2) out.push_back(r);
    }
  }
}

int ColumnDecomposition::x_bin(double x) const {
  const int b = static_cast<int>(std::floor((x - lo_[0]) / len_[0] * x_bins()));
  return std::clamp(b, 0, x_bins() - 1);
}

int ColumnDecomposition::y_bin(double y) const {
  const int b = static_cast<int>(std::floor((y - lo_[1]) / len_[1] * y_bins()));
  return std::clamp(b, 0, y_bins() - 1);
}

void ColumnDecomposition::balance_x(const std::vector<double>& w) {
  xcut_ = quantile_cuts(w.data(), x_bins(), px_, lo_[0], len_[0]);
}

void ColumnDecomposition::balance_y(const std::vector<double>& w) {
  for (int s = 0; s < px_; ++s)
    ycut_[s] = quantile_cuts(w.data() + static_cast<std::size_t>(s) * y_bins(), y_bins(), py_,
                             lo_[1], len_[1]);
}

}  // namespace filmdem::dem
