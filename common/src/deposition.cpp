#include "filmdem/deposition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "filmdem/error.hpp"
#include "filmdem/geometry.hpp"
#include "filmdem/progress.hpp"

namespace filmdem {

void DepositionParams::validate() const {
  if (!(box_x > 0 && box_y > 0) || !std::isfinite(box_x) || !std::isfinite(box_y))
    throw UsageError("--box: lateral edges must be positive");
  if (target_primaries <= 0 && target_aggregates <= 0 && !(target_height > 0))
    throw UsageError("give a positive --primaries, --aggregates or --height");
  if (!(target_height >= 0) || !std::isfinite(target_height))
    throw UsageError("--height must be >= 0");
  if (max_primaries < 1) throw UsageError("--max-primaries must be >= 1");
  if (target_height <= 0 && target_aggregates <= 0 && target_primaries > max_primaries)
    throw UsageError("--primaries " + std::to_string(target_primaries) +
                     " exceeds --max-primaries " + std::to_string(max_primaries));
}

double aggregate_extent(const Aggregate& a) {
  double e = 0;
  for (std::size_t i = 0; i < a.position.size(); ++i)
    e = std::max(e, a.position[i].norm() + a.radius[i]);
  return e;
}

LibrarySource::LibrarySource(std::vector<Aggregate> lib, std::uint64_t seed, bool reuse,
                             std::string name)
    : lib_(std::move(lib)), seed_(seed), reuse_(reuse), name_(std::move(name)) {
  if (lib_.empty()) throw DataError(name_ + ": the aggregate library is empty");
  for (const auto& a : lib_) {
    primaries_ += static_cast<long>(a.radius.size());
    for (double r : a.radius) max_radius_ = std::max(max_radius_, r);
  }
}

void LibrarySource::exhausted() const {
  throw DataError(name_ + ": the library's " + std::to_string(lib_.size()) + " aggregates (" +
                  std::to_string(primaries_) +
                  " primaries) do not reach the target; lower it, or pass --reuse-library to "
                  "drop the aggregates again");
}

const Aggregate& LibrarySource::operator()(std::uint64_t k) {
  if (k >= lib_.size() && !reuse_) exhausted();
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
    const int ix = static_cast<int>(std::floor(x / cx_)),
              iy = static_cast<int>(std::floor(y / cy_));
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

namespace {
double wrap_coordinate(double x, double l) {
  x -= l * std::floor(x / l);
  return x >= l ? 0.0 : x;
}
}  // namespace

BallisticFilm::BallisticFilm(double box_x, double box_y, double max_radius)
    : grid_(std::make_unique<ColumnGrid>(box_x, box_y, 2 * max_radius)), max_radius_(max_radius) {
  film_.box.edges = Vec3(box_x, box_y, 0);
  film_.box.periodic = {true, true, false};
}

BallisticFilm::~BallisticFilm() = default;

double BallisticFilm::drop(const std::vector<Vec3>& rel, const std::vector<double>& radius,
                           double X, double Y, std::int64_t label) {
  const double lx = film_.box.edges.x(), ly = film_.box.edges.y();
  const std::size_t m = rel.size();
  double land = -1e300;
  for (std::size_t i = 0; i < m; ++i) land = std::max(land, radius[i] - rel[i].z());  // substrate
  for (std::size_t i = 0; i < m; ++i) {
    const double ri = radius[i];
    if (ri > max_radius_) throw DataError("primary radius exceeds the grid's maximum radius");
    const Vec3 here(wrap_coordinate(X + rel[i].x(), lx), wrap_coordinate(Y + rel[i].y(), ly), 0);
    grid_->visit(
        here.x(), here.y(), ri + max_radius_,
        [&](std::uint32_t j) {
          const double s = ri + film_.radius[j];
          const Vec3 d =
              minimum_image(here, Vec3(film_.position[j].x(), film_.position[j].y(), 0), film_.box);
          const double rho2 = d.x() * d.x() + d.y() * d.y();
          if (rho2 >= s * s) return;
          land = std::max(land, film_.position[j].z() + std::sqrt(s * s - rho2) - rel[i].z());
        },
        [&](double column_top) { return column_top + ri - rel[i].z() <= land; });
  }
  for (std::size_t i = 0; i < m; ++i) {
    const Vec3 x(wrap_coordinate(X + rel[i].x(), lx), wrap_coordinate(Y + rel[i].y(), ly),
                 land + rel[i].z());
    const auto idx = static_cast<std::uint32_t>(film_.size());
    film_.position.push_back(x);
    film_.radius.push_back(radius[i]);
    film_.aggregate.push_back(label);
    film_.id.push_back(static_cast<std::int64_t>(idx) + 1);
    grid_->insert(idx, x.x(), x.y(), x.z() + radius[i]);
    height_ = std::max(height_, x.z() + radius[i]);
    solid_ += 4.0 / 3.0 * M_PI * radius[i] * radius[i] * radius[i];
  }
  film_.box.edges[2] = height_;
  return land;
}

Film deposit(const AggregateSource& source, double max_radius, const DepositionParams& p,
             std::uint64_t seed, bool quiet, DepositionSummary& summary) {
  p.validate();
  BallisticFilm bf(p.box_x, p.box_y, max_radius);
  const std::uint64_t total =
      p.target_height > 0 ? 0
                          : (p.target_aggregates > 0 ? p.target_aggregates : p.target_primaries);
  if (p.target_height > 0) {
    // A film of fractal aggregates is at least 2% solid: a height that needs more primaries than
    // the limit even then is refused before the work starts.
    const Aggregate& first = source(0);
    double v = 0;
    for (double r : first.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
    v /= static_cast<double>(std::max<std::size_t>(1, first.radius.size()));
    const double least = 0.02 * p.box_x * p.box_y * p.target_height / v;
    if (least > static_cast<double>(p.max_primaries)) {
      char msg[240];
      std::snprintf(msg, sizeof msg,
                    "--height %.4g nm needs at least %.3g primaries in this box (a film 2%% "
                    "solid), more than --max-primaries %ld; lower --height or raise the limit",
                    p.target_height * 1e9, least, p.max_primaries);
      throw DataError(msg);
    }
  }
  ProgressBar bar("deposit", total, quiet || total == 0);
  std::vector<Vec3> rel;
  for (std::uint64_t k = 0;; ++k) {
    const long n_now = static_cast<long>(bf.film().size());
    if (p.target_height > 0       ? bf.height() >= p.target_height
        : p.target_aggregates > 0 ? static_cast<long>(k) >= p.target_aggregates
                                  : n_now >= p.target_primaries)
      break;
    if (n_now >= p.max_primaries) {
      char msg[240];
      std::snprintf(msg, sizeof msg,
                    "stopped at --max-primaries %ld primaries (%llu aggregates) with the film %.4g "
                    "nm high: the %s is not reached; raise --max-primaries or ask for less",
                    p.max_primaries, static_cast<unsigned long long>(k), bf.height() * 1e9,
                    p.target_height > 0 ? "--height" : "--aggregates");
      throw DataError(msg);
    }
    const Aggregate& agg = source(k);
    const double span = 2 * aggregate_extent(agg), box = std::min(p.box_x, p.box_y);
    if (span >= box) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "--box is smaller than an aggregate: aggregate %llu spans up to %.4g nm, the "
                    "box %.4g nm (it could touch its own periodic image)",
                    static_cast<unsigned long long>(k), span * 1e9, box * 1e9);
      throw UsageError(msg);
    }
    CounterRng rng(seed, 21, k);
    const Eigen::Matrix3d R = random_rotation(rng).toRotationMatrix();
    const double X = rng.uniform(0, p.box_x), Y = rng.uniform(0, p.box_y);
    rel.resize(agg.position.size());
    for (std::size_t i = 0; i < rel.size(); ++i) rel[i] = R * agg.position[i];
    bf.drop(rel, agg.radius, X, Y, static_cast<std::int64_t>(k));
    summary.aggregates = static_cast<long>(k) + 1;
    bar.update(p.target_aggregates > 0 ? k + 1 : bf.film().size());
  }
  summary.primaries = static_cast<long>(bf.film().size());
  summary.height = bf.height();
  summary.porosity =
      bf.height() > 0 ? 1 - bf.solid_volume() / (p.box_x * p.box_y * bf.height()) : 1.0;
  return std::move(bf.film());
}

Film deposit_library(LibrarySource& source, DepositionParams p, bool targets_given,
                     std::uint64_t seed, bool quiet, DepositionSummary& summary) {
  const long n_agg = static_cast<long>(source.aggregates());
  if (!targets_given) {
    p.target_aggregates = n_agg;
  } else if (p.target_height <= 0) {
    // Refused before any work: a count the library cannot give without repeating itself.
    const bool by_aggregates = p.target_aggregates > 0;
    const long want = by_aggregates ? p.target_aggregates : p.target_primaries;
    const long have = by_aggregates ? n_agg : source.primaries();
    if (want > have && !source.reuses()) source.exhausted();
  }
  Film film = deposit(std::ref(source), source.max_radius(), p, seed, quiet, summary);
  if (summary.aggregates > n_agg) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "deposit: the library's %ld aggregates were reused: %ld fell, each %.2f times on "
                  "average (--reuse-library)\n",
                  n_agg, summary.aggregates,
                  static_cast<double>(summary.aggregates) / static_cast<double>(n_agg));
    std::fputs(msg, stderr);
  }
  return film;
}

}  // namespace filmdem
