#include "filmdem/deposition.hpp"

#include <algorithm>
#include <cmath>

#include "filmdem/error.hpp"
#include "filmdem/geometry.hpp"
#include "filmdem/progress.hpp"

namespace filmdem {

void DepositionParams::validate() const {
  if (!(box_x > 0 && box_y > 0) || !std::isfinite(box_x) || !std::isfinite(box_y))
    throw UsageError("--box: lateral edges must be positive");
  if (target_primaries <= 0 && target_aggregates <= 0 && !(target_height > 0))
    throw UsageError("give a positive --primaries, --aggregates or --height");
}

double aggregate_extent(const Aggregate& a) {
  double e = 0;
  for (std::size_t i = 0; i < a.position.size(); ++i)
    e = std::max(e, a.position[i].norm() + a.radius[i]);
  return e;
}

LibrarySource::LibrarySource(std::vector<Aggregate> lib, std::uint64_t seed)
    : lib_(std::move(lib)), seed_(seed) {
  if (lib_.empty()) throw DataError("the aggregate library is empty");
  for (const auto& a : lib_) {
    max_extent_ = std::max(max_extent_, aggregate_extent(a));
    for (double r : a.radius) max_radius_ = std::max(max_radius_, r);
  }
}

const Aggregate& LibrarySource::operator()(std::uint64_t k) {
  const std::uint64_t pass = k / lib_.size();
  if (pass != pass_) {
    order_.resize(lib_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
    CounterRng rng(seed_, 20, pass);
    for (std::size_t i = order_.size(); i > 1; --i) std::swap(order_[i - 1], order_[rng.below(i)]);
    pass_ = pass;
  }
  return lib_[order_[k % lib_.size()]];
}

const Aggregate& GeneratedSource::operator()(std::uint64_t k) {
  current_ = build_aggregate(p_, seed_, k, aggregate_size(p_, seed_, k));
  return current_;
}

double GeneratedSource::max_extent() const {
  // R_g of the largest aggregate from the law; a fractal aggregate's primaries lie within a few
  // R_g of its centre: 3 R_g + the largest diameter bounds it generously.
  const int nmax = p_.fixed_size > 0 ? p_.fixed_size : p_.size_max;
  const double rg = 0.5 * p_.diameter_max * std::pow(nmax / p_.fractal_prefactor, 1 / p_.fractal_dimension);
  return 3 * rg + p_.diameter_max;
}

namespace {

// Columns of the deposited film on a lateral grid; each column keeps its primaries and the highest
// primary top, so a falling primary only looks at the columns within reach.
class ColumnGrid {
 public:
  ColumnGrid(double lx, double ly, double cell) : lx_(lx), ly_(ly) {
    nx_ = std::max(1, static_cast<int>(lx / cell));
    ny_ = std::max(1, static_cast<int>(ly / cell));
    cx_ = lx / nx_;
    cy_ = ly / ny_;
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    top_.assign(cells_.size(), -1.0);
  }
  void insert(std::uint32_t index, double x, double y, double top) {
    const std::size_t c = cell_of(x, y);
    cells_[c].push_back(index);
    top_[c] = std::max(top_[c], top);
  }
  // Calls f(index) for primaries in the columns within `reach` of (x, y); `skip(top)` lets the
  // caller drop whole columns whose highest top cannot matter.
  template <class F, class Skip>
  void visit(double x, double y, double reach, F&& f, Skip&& skip) const {
    const int ix = static_cast<int>(std::floor(x / cx_)), iy = static_cast<int>(std::floor(y / cy_));
    const int rx = std::min(static_cast<int>(std::ceil(reach / cx_)), (nx_ - 1) / 2 + 1);
    const int ry = std::min(static_cast<int>(std::ceil(reach / cy_)), (ny_ - 1) / 2 + 1);
    const int x0 = ix - rx, x1 = std::min(ix + rx, x0 + nx_ - 1);
    const int y0 = iy - ry, y1 = std::min(iy + ry, y0 + ny_ - 1);
    for (int a = x0; a <= x1; ++a)
      for (int b = y0; b <= y1; ++b) {
        const std::size_t c = static_cast<std::size_t>(wrap(a, nx_)) * ny_ + wrap(b, ny_);
        if (cells_[c].empty() || skip(top_[c])) continue;
        for (std::uint32_t j : cells_[c]) f(j);
      }
  }

 private:
  static int wrap(int i, int n) { return ((i % n) + n) % n; }
  std::size_t cell_of(double x, double y) const {
    const int ix = wrap(static_cast<int>(std::floor(x / cx_)), nx_);
    const int iy = wrap(static_cast<int>(std::floor(y / cy_)), ny_);
    return static_cast<std::size_t>(ix) * ny_ + iy;
  }
  double lx_, ly_, cx_ = 0, cy_ = 0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
  std::vector<double> top_;
};

double wrap_coordinate(double x, double l) {
  x -= l * std::floor(x / l);
  return x >= l ? 0.0 : x;
}

}  // namespace

Film deposit(const AggregateSource& source, double max_extent, double max_radius,
             const DepositionParams& p, std::uint64_t seed, bool quiet,
             DepositionSummary& summary) {
  p.validate();
  if (2 * max_extent >= std::min(p.box_x, p.box_y))
    throw UsageError("--box is smaller than an aggregate: the largest spans " +
                     std::to_string(2 * max_extent) + " m, the box " +
                     std::to_string(std::min(p.box_x, p.box_y)) +
                     " m (it would touch its own periodic image)");
  Film film;
  film.box.edges = Vec3(p.box_x, p.box_y, 0);
  film.box.periodic = {true, true, false};
  ColumnGrid grid(p.box_x, p.box_y, 2 * max_radius);
  Box lateral = film.box;
  lateral.periodic = {true, true, false};
  double height = 0, solid = 0;
  const std::uint64_t total =
      p.target_height > 0 ? 0 : (p.target_aggregates > 0 ? p.target_aggregates : p.target_primaries);
  ProgressBar bar("deposit", total, quiet || total == 0);
  std::vector<Vec3> rel;
  for (std::uint64_t k = 0;; ++k) {
    const long n_now = static_cast<long>(film.size());
    if (p.target_height > 0 ? height >= p.target_height
        : p.target_aggregates > 0 ? static_cast<long>(k) >= p.target_aggregates
                                  : n_now >= p.target_primaries)
      break;
    const Aggregate& agg = source(k);
    CounterRng rng(seed, 21, k);
    const Eigen::Matrix3d R = random_rotation(rng).toRotationMatrix();
    const double X = rng.uniform(0, p.box_x), Y = rng.uniform(0, p.box_y);
    const std::size_t m = agg.position.size();
    rel.resize(m);
    // Landing height of the centre of mass: the highest of all first contacts.
    double land = -1e300;
    for (std::size_t i = 0; i < m; ++i) {
      rel[i] = R * agg.position[i];
      land = std::max(land, agg.radius[i] - rel[i].z());  // substrate contact
    }
    for (std::size_t i = 0; i < m; ++i) {
      const double ri = agg.radius[i];
      const double xi = wrap_coordinate(X + rel[i].x(), p.box_x);
      const double yi = wrap_coordinate(Y + rel[i].y(), p.box_y);
      const Vec3 here(xi, yi, 0);
      grid.visit(
          xi, yi, ri + max_radius,
          [&](std::uint32_t j) {
            const double s = ri + film.radius[j];
            const Vec3 d = minimum_image(here, Vec3(film.position[j].x(), film.position[j].y(), 0),
                                         lateral);
            const double rho2 = d.x() * d.x() + d.y() * d.y();
            if (rho2 >= s * s) return;
            land = std::max(land, film.position[j].z() + std::sqrt(s * s - rho2) - rel[i].z());
          },
          [&](double column_top) { return column_top + ri - rel[i].z() <= land; });
    }
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3 x(wrap_coordinate(X + rel[i].x(), p.box_x), wrap_coordinate(Y + rel[i].y(), p.box_y),
                   land + rel[i].z());
      const std::uint32_t idx = static_cast<std::uint32_t>(film.size());
      film.position.push_back(x);
      film.radius.push_back(agg.radius[i]);
      film.aggregate.push_back(static_cast<std::int64_t>(k));
      film.id.push_back(static_cast<std::int64_t>(idx) + 1);
      grid.insert(idx, x.x(), x.y(), x.z() + agg.radius[i]);
      height = std::max(height, x.z() + agg.radius[i]);
      solid += 4.0 / 3.0 * M_PI * std::pow(agg.radius[i], 3);
    }
    summary.aggregates = static_cast<long>(k) + 1;
    bar.update(p.target_aggregates > 0 ? k + 1 : film.size());
  }
  film.box.edges[2] = height;
  summary.primaries = static_cast<long>(film.size());
  summary.height = height;
  summary.porosity = height > 0 ? 1 - solid / (p.box_x * p.box_y * height) : 1.0;
  return film;
}

}  // namespace filmdem
