#include "filmdem/dem/engine.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {
namespace {

// Cell list over the particles for pair searches up to `cut`: visit(i, j, d) for each j > i with
// |d| < cut, d = x_i - x_j (minimum image), in a fixed order for each i.
class CellList {
 public:
  // Only the particles with mask[i] set (all without a mask) are binned and visited.
  CellList(const std::vector<Vec3>& x, const Box& box, double cut,
           const std::uint8_t* mask = nullptr)
      : x_(x), box_(box) {
    const std::size_t n = x.size();
    Vec3 lo = Vec3::Constant(1e300), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      if (mask && !mask[i]) continue;
      lo = lo.cwiseMin(x[i]);
      hi = hi.cwiseMax(x[i]);
    }
    if (!(lo.x() <= hi.x())) lo = hi = Vec3::Zero();  // nothing to bin
    for (int k = 0; k < 3; ++k) {
      if (box.periodic[k]) {
        origin_[k] = box.offset[k];
        nc_[k] = std::max(1, static_cast<int>(box.edges[k] / cut));
        h_[k] = box.edges[k] / nc_[k];
      } else {
        origin_[k] = lo[k];
        // At most about 64 cells per particle along an open axis: a stray particle must not
        // make the grid explode.
        const double span = hi[k] - lo[k];
        nc_[k] =
            std::max(1, std::min(static_cast<int>(span / cut) + 1, static_cast<int>(64 * n + 1)));
        h_[k] = std::max(cut, span / nc_[k] + 1e-30);
      }
    }
    const double cells = static_cast<double>(nc_[0]) * nc_[1] * nc_[2];
    require_memory(4.0 * cells + 8.0 * static_cast<double>(n),
                   "the neighbour-search grid (" + std::to_string(cells) + " cells)");
    const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];
    start_.assign(ncell + 1, 0);
    std::vector<std::uint32_t> cell(n);
    std::size_t binned = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (mask && !mask[i]) continue;
      ++binned;
      cell[i] = static_cast<std::uint32_t>(
          (static_cast<std::size_t>(cell_of(x[i], 2)) * nc_[1] + cell_of(x[i], 1)) * nc_[0] +
          cell_of(x[i], 0));
      ++start_[cell[i] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    items_.resize(binned);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (!mask || mask[i]) items_[fill[cell[i]]++] = static_cast<std::uint32_t>(i);
    // The positions in cell order: a search reads each cell's candidates from one run of memory
    // rather than gathering them across the film.
    sorted_x_.resize(binned);
    for (std::size_t q = 0; q < binned; ++q) sorted_x_[q] = x[items_[q]];
    cut2_ = cut * cut;
  }

  template <class Visit>
  void visit_pairs_of(std::size_t i, Visit&& visit) const {
    const int c[3] = {cell_of(x_[i], 0), cell_of(x_[i], 1), cell_of(x_[i], 2)};
    int span[3][2];
    for (int k = 0; k < 3; ++k) {
      span[k][0] = c[k] - 1;
      span[k][1] = c[k] + 1;
      if (nc_[k] < 3) {  // few cells: visit each once
        span[k][0] = 0;
        span[k][1] = nc_[k] - 1;
      } else if (!box_.periodic[k]) {
        span[k][0] = std::max(span[k][0], 0);
        span[k][1] = std::min(span[k][1], nc_[k] - 1);
      }
    }
    // The spans reach at most one cell beyond the grid: wrapping is one add or subtract (an
    // integer modulo per visited cell cost more than the distance tests).
    auto wrap_cell = [](int a, int n) { return a < 0 ? a + n : (a >= n ? a - n : a); };
    for (int az = span[2][0]; az <= span[2][1]; ++az) {
      const std::size_t wz = static_cast<std::size_t>(wrap_cell(az, nc_[2]));
      for (int ay = span[1][0]; ay <= span[1][1]; ++ay) {
        const std::size_t row = (wz * nc_[1] + static_cast<std::size_t>(wrap_cell(ay, nc_[1]))) *
                                static_cast<std::size_t>(nc_[0]);
        for (int ax = span[0][0]; ax <= span[0][1]; ++ax) {
          const std::size_t cc = row + static_cast<std::size_t>(wrap_cell(ax, nc_[0]));
          for (std::uint32_t q = start_[cc]; q < start_[cc + 1]; ++q) {
            const std::uint32_t j = items_[q];
            if (j <= i) continue;
            Vec3 d = x_[i] - sorted_x_[q];
            minimum_image(d, box_);
            if (d.squaredNorm() < cut2_) visit(i, j, d);
          }
        }
      }
    }
  }

 private:
  int cell_of(const Vec3& p, int k) const {
    int c = static_cast<int>(std::floor((p[k] - origin_[k]) / h_[k]));
    if (box_.periodic[k]) c = ((c % nc_[k]) + nc_[k]) % nc_[k];
    return std::clamp(c, 0, nc_[k] - 1);
  }
  const std::vector<Vec3>& x_;
  const Box& box_;
  int nc_[3] = {1, 1, 1};
  double h_[3] = {0, 0, 0}, origin_[3] = {0, 0, 0}, cut2_ = 0;
  std::vector<std::uint32_t> start_, items_;
  std::vector<Vec3> sorted_x_;  // x of items_[q]
};

template <class Visit>
void for_pairs_within(const std::vector<Vec3>& x, const Box& box, double cut, Visit&& visit) {
  const CellList cells(x, box, cut);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::size_t i = 0; i < x.size(); ++i) cells.visit_pairs_of(i, visit);
}

}  // namespace

Engine::Engine(const Film& film, const Scene& scene, std::shared_ptr<Communicator> comm)
    : film_(film), scene_(scene), comm_(comm && comm->size() > 1 ? std::move(comm) : nullptr) {
  scene_.validate();
  if (scene_.aggregate_model != AggregateModel::elastic) scene_.effects &= ~effect::bridges;
  n_ = film.size();
  if (n_ == 0) throw DataError("the film has no particles");
  const Box& box = film_.box;
  if (box.periodic[2]) throw DataError("z must not be periodic: films are open in z");
  particles_.position = film.position;
  particles_.velocity = film.velocity.empty() ? std::vector<Vec3>(n_, Vec3::Zero()) : film.velocity;
  particles_.angular_velocity =
      film.angular_velocity.empty() ? std::vector<Vec3>(n_, Vec3::Zero()) : film.angular_velocity;
  particles_.force.assign(n_, Vec3::Zero());
  particles_.torque.assign(n_, Vec3::Zero());
  particles_.frozen.assign(n_, 0);
  particles_.radius = film.radius;
  particles_.contact_radius.resize(n_);
  particles_.mass.resize(n_);
  particles_.inertia.resize(n_);
  std::vector<double> diameters(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const double d = 2 * particles_.radius[i];
    if (scene_.sizes.core_diameter(d) <= 0)
      throw DataError("particle " + std::to_string(i) + ": diameter " + length_text(d) +
                      " is below the core offset " + length_text(scene_.sizes.core_offset) +
                      " (the model is valid for TiO2 primaries of 5-20 nm)");
    particles_.contact_radius[i] = 0.5 * scene_.sizes.contact_diameter(d);
    particles_.mass[i] =
        scene_.sizes.density * 4.0 / 3.0 * M_PI * std::pow(particles_.contact_radius[i], 3);
    particles_.inertia[i] =
        0.4 * particles_.mass[i] * particles_.contact_radius[i] * particles_.contact_radius[i];
    diameters[i] = d;
  }
  const bool adhesion = scene_.effects & (effect::capillary | effect::solvation);
  table_ = std::make_unique<AdhesionTable>(
      scene_.sizes, scene_.capillary, scene_.solvation, scene_.table, diameters,
      scene_.effects & effect::capillary, scene_.effects & effect::solvation);
  particles_.size_class.resize(n_);
  for (std::size_t i = 0; i < n_; ++i)
    particles_.size_class[i] = table_->classify(2 * particles_.radius[i]);
  const int pairs = table_->classes() * (table_->classes() + 1) / 2;
  hertz_coef_.resize(pairs);
  const double d0 = scene_.sizes.contact_offset;
  for (int k = 0; k < pairs; ++k)
    hertz_coef_[k] = hertz_constant(scene_.hertz, table_->contact_force(k), d0);
  list_cut_extra_ = adhesion ? table_->reach() : scene_.sizes.contact_offset;
  drag_ = (scene_.effects & effect::drag) ? scene_.drag_coefficient : 0.0;
  wall_velocity_ = scene_.wall_upper_velocity;
  if (scene_.effects & effect::walls) {
    if (scene_.wall_lower == 0 && scene_.wall_upper == 0) {
      double lo = 1e300, hi = -1e300;
      for (std::size_t i = 0; i < n_; ++i) {
        lo = std::min(lo, particles_.position[i].z() - particles_.contact_radius[i]);
        hi = std::max(hi, particles_.position[i].z() + particles_.contact_radius[i]);
      }
      wall_lo_ = lo - scene_.wall_gap_margin;
      wall_hi_ = hi + scene_.wall_gap_margin;
    } else {
      wall_lo_ = scene_.wall_lower;
      wall_hi_ = scene_.wall_upper;
    }
    // Walls carried in the film by an earlier stage win over the defaults.
    auto lo = film.observables.find(key::wall_lower_position),
         hi = film.observables.find(key::wall_upper_position);
    // (A stage without walls records both at 0: those are not walls.)
    if (scene_.wall_lower == 0 && scene_.wall_upper == 0 && lo != film.observables.end() &&
        hi != film.observables.end() && !lo->second.value.empty() && !hi->second.value.empty() &&
        hi->second.value.back() > lo->second.value.back()) {
      wall_lo_ = lo->second.value.back();
      wall_hi_ = hi->second.value.back();
    }
    particles_.wall_history_lower.assign(n_, {});
    particles_.wall_history_upper.assign(n_, {});
    particles_.wall_force_lower.assign(n_, 0.0);
    particles_.wall_force_upper.assign(n_, 0.0);
  }
  step_ = film.step;
  steps_at_start_ = step_;
  time_ = film.time;
  if (scene_.effects & effect::bridges) {
    bridges_ = film.bridges;
    if (bridges_.empty()) create_bridges();
    bridge_k_.resize(bridges_.size());
    for (std::size_t b = 0; b < bridges_.size(); ++b)
      bridge_k_[b] =
          bridge_stiffness(scene_.bridge, bridges_[b].bridge_radius, bridges_[b].rest_length);
    build_bridge_incidence();
    bridge_force_.assign(bridges_.size(), Vec3::Zero());
    bridge_torque_i_.assign(bridges_.size(), Vec3::Zero());
    bridge_torque_j_.assign(bridges_.size(), Vec3::Zero());
  } else {
    bridges_ = film.bridges;  // kept in the output unchanged
  }
  if (scene_.aggregate_model == AggregateModel::rigid) {
    rigid_ = true;
    build_bodies();
  }
  particles_.owned.assign(n_, 1);
  particles_.local.assign(n_, 1);
  local_count_ = n_;
  if (comm_) {
    // The ghost layer covers the list range of any owned primary and the longest bridge
    // (stretched by a quarter before it is reported), plus the motion until the next build.
    double rmax = 0, longest = 0;
    for (double r : particles_.contact_radius) rmax = std::max(rmax, r);
    if (scene_.effects & effect::bridges)
      for (const auto& b : bridges_) longest = std::max(longest, b.rest_length);
    const double width =
        std::max(2 * rmax + list_cut_extra_ + scene_.skin, 1.25 * longest + scene_.skin);
    decomp_ = ColumnDecomposition(box, comm_->size(), width);
    for (std::size_t i = 0; i < n_; ++i) {
      Vec3 p = particles_.position[i];
      wrap(p);
      particles_.owned[i] = decomp_.owner(p) == comm_->rank();
    }
  }
  if (!restore(film)) {
    if (rigid_) place_members(false);  // the primaries take their body's rigid motion
    build_neighbours();
    load_contact_history(film);
    compute_forces();
  }
  if (rigid_) body_loads();
  // The engine's arrays hold the dynamic state; film_ keeps only what state() does not rebuild.
  film_.position = {};
  film_.velocity = {};
  film_.angular_velocity = {};
  film_.bridges = {};
  // The continuation data belongs to the input's step; the output writes its own.
  for (auto it = film_.extras.begin(); it != film_.extras.end();)
    if (it->first.rfind("engine_", 0) == 0 || it->first == key::contact_history)
      it = film_.extras.erase(it);
    else
      ++it;
}

void Engine::load_contact_history(const Film& film) {
  auto hist = film.extras.find(key::contact_history);
  if (hist == film.extras.end() || hist->second.dims.size() != 2) return;
  const auto cols = static_cast<std::size_t>(hist->second.dims[1]);
  if (cols != ContactHistoryRow::columns && cols != ContactHistoryRow::columns_without_flag) return;
  apply_contact_rows(hist->second.values, cols);
}

void Engine::apply_contact_rows(const std::vector<double>& v, std::size_t cols) {
  for (std::size_t r = 0; r + cols <= v.size(); r += cols) {
    const ContactHistoryRow row = ContactHistoryRow::read(&v[r], cols);
    const std::size_t gi = row.i, gj = row.j;
    if (gi >= n_ || gj >= n_) continue;
    const auto i = static_cast<std::uint32_t>(engine_index(gi)),
               j = static_cast<std::uint32_t>(engine_index(gj));
    auto first = list_j_.begin() + list_start_[i], last = list_j_.begin() + list_start_[i + 1];
    auto it = std::lower_bound(first, last, j);
    if (it == last || *it != j) continue;
    const std::uint32_t slot = contact_slot_[static_cast<std::size_t>(it - list_j_.begin())];
    if (slot == no_slot) continue;  // too far apart to touch: no history to keep
    slip_[slot] = row.slip;
    if (row.has_flag) in_contact_[slot] = row.in_contact;
  }
}

bool Engine::restore(const Film& film) {
  const auto n = static_cast<std::int64_t>(n_);
  auto get = [&](const char* name, std::int64_t rows, std::int64_t cols) -> const Film::Extra* {
    auto it = film.extras.find(name);
    if (it == film.extras.end()) return nullptr;
    const auto& x = it->second;
    if (x.dims.size() != 2 || (rows >= 0 && x.dims[0] != rows) || x.dims[1] != cols ||
        x.values.size() != static_cast<std::size_t>(x.dims[0] * x.dims[1]))
      return nullptr;
    return &x;
  };
  auto st = film.extras.find(key::engine_state);
  if (st == film.extras.end() || st->second.values.size() != 4) return false;
  // A film edited after it was written (other step, other size) is started afresh.
  if (static_cast<std::int64_t>(st->second.values[0]) != film.step) return false;
  const auto *fx = get(key::engine_force, n, 3), *tx = get(key::engine_torque, n, 3),
             *bx = get(key::engine_position_at_build, n, 3);
  const auto* wx = get(key::engine_wall_history, -1, 9);
  if (!fx || !tx || !bx) return false;
  if ((scene_.effects & effect::walls) && !wx) return false;
  const auto nb = static_cast<std::int64_t>(bodies_.size());
  const auto* body = rigid_ ? get(key::engine_body, nb, 17) : nullptr;
  const auto* offset = rigid_ ? get(key::engine_body_offset, n, 3) : nullptr;
  if (rigid_ && (!body || !offset)) return false;
  if (rigid_) {
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      const double* r = body->values.data() + 17 * b;
      RigidBodyState& bs = bodies_.state[b];
      bs.centre = Vec3(r[0], r[1], r[2]);
      bs.velocity = Vec3(r[3], r[4], r[5]);
      bs.orientation = Eigen::Quaterniond(r[6], r[7], r[8], r[9]);
      bs.momentum_body = Vec3(r[10], r[11], r[12]);
      bodies_.inertia[b] = Vec3(r[13], r[14], r[15]);
      bodies_.mass[b] = r[16];
    }
    for (std::size_t q = 0; q < n_; ++q)
      bodies_.offset[q] =
          Vec3(offset->values[3 * q], offset->values[3 * q + 1], offset->values[3 * q + 2]);
  }
  // The neighbour list exactly as it was last built (positions then were already wrapped).
  std::vector<Vec3> now = std::move(particles_.position);
  particles_.position.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    particles_.position[i] = Vec3(bx->values[3 * i], bx->values[3 * i + 1], bx->values[3 * i + 2]);
    particles_.force[i] = Vec3(fx->values[3 * i], fx->values[3 * i + 1], fx->values[3 * i + 2]);
    particles_.torque[i] = Vec3(tx->values[3 * i], tx->values[3 * i + 1], tx->values[3 * i + 2]);
  }
  build_neighbours();
  for (std::size_t k = 0; k < n_; ++k) particles_.position[k] = now[film_index(k)];
  load_contact_history(film);
  if ((scene_.effects & effect::walls) && wx) {
    const auto& v = wx->values;
    for (std::size_t r = 0; r + 9 <= v.size(); r += 9) {
      if (static_cast<std::size_t>(v[r]) >= n_) continue;
      const std::size_t i = engine_index(static_cast<std::size_t>(v[r]));
      auto& h = v[r + 1] == 0 ? particles_.wall_history_lower[i] : particles_.wall_history_upper[i];
      (v[r + 1] == 0 ? particles_.wall_force_lower[i] : particles_.wall_force_upper[i]) = v[r + 2];
      h.slip = Vec3(v[r + 3], v[r + 4], v[r + 5]);
      h.rolling_torque = Vec3(v[r + 6], v[r + 7], v[r + 8]);
    }
  }
  // A stage that switches drag on or off: the stored forces carry the old drag term.
  const double old_drag = st->second.values[1];
  if (old_drag != drag_)
    for (std::size_t i = 0; i < n_; ++i) {
      particles_.force[i] += (old_drag - drag_) * particles_.velocity[i];
      particles_.torque[i] += (old_drag - drag_) * particles_.contact_radius[i] *
                              particles_.contact_radius[i] * particles_.angular_velocity[i];
    }
  if (scene_.effects & effect::walls) {
    wall_lo_ = st->second.values[2];
    wall_hi_ = st->second.values[3];
  }
  restored_ = true;
  return true;
}

Engine::~Engine() = default;

void Engine::build_bridge_incidence() {
  // Incidence lists: bridges where a particle is first (own) or second (transposed), each in
  // bridge order.
  bridges_of_i_start_.assign(n_ + 1, 0);
  bridges_of_j_start_.assign(n_ + 1, 0);
  for (const auto& b : bridges_) {
    ++bridges_of_i_start_[b.i + 1];
    ++bridges_of_j_start_[b.j + 1];
  }
  for (std::size_t i = 0; i < n_; ++i) {
    bridges_of_i_start_[i + 1] += bridges_of_i_start_[i];
    bridges_of_j_start_[i + 1] += bridges_of_j_start_[i];
  }
  bridges_of_i_.resize(bridges_.size());
  bridges_of_j_.resize(bridges_.size());
  std::vector<std::uint32_t> fa(bridges_of_i_start_.begin(), bridges_of_i_start_.end() - 1),
      fb(bridges_of_j_start_.begin(), bridges_of_j_start_.end() - 1);
  for (std::size_t b = 0; b < bridges_.size(); ++b) {
    bridges_of_i_[fa[bridges_[b].i]++] = static_cast<std::uint32_t>(b);
    bridges_of_j_[fb[bridges_[b].j]++] = static_cast<std::uint32_t>(b);
  }
}

std::vector<Vec3> Engine::film_order(const std::vector<Vec3>& a) const {
  if (perm_.empty()) return a;
  std::vector<Vec3> out(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) out[perm_[k]] = a[k];
  return out;
}

void Engine::create_bridges() {
  double rmax = 0;
  for (double r : particles_.radius) rmax = std::max(rmax, r);
  const double f = scene_.bridge.create_factor;
  std::vector<std::vector<SinterBridge>> found(n_);
  long long coincident = -1;
  for_pairs_within(particles_.position, film_.box, 2 * f * rmax,
                   [&](std::size_t i, std::size_t j, const Vec3& d) {
                     const double r = d.norm();
                     if (r < 1e-3 * (particles_.radius[i] + particles_.radius[j])) {
#pragma omp critical
                       coincident = (static_cast<long long>(i) << 32) | j;
                     }
                     if (film_.aggregate[i] != film_.aggregate[j]) return;
                     if (r >= f * (particles_.radius[i] + particles_.radius[j]) ||
                         r < 1e-3 * (particles_.radius[i] + particles_.radius[j]))
                       return;
                     SinterBridge b;
                     b.i = static_cast<std::int64_t>(i);
                     b.j = static_cast<std::int64_t>(j);
                     b.rest_length = r;
                     b.bridge_radius = scene_.bridge.radius_factor *
                                       std::min(particles_.radius[i], particles_.radius[j]);
                     found[i].push_back(b);
                   });
  if (coincident >= 0)
    throw DataError("particles " + std::to_string(coincident >> 32) + " and " +
                    std::to_string(coincident & 0xffffffff) + " sit at nearly the same centre");
  std::size_t total = 0;
  for (const auto& list : found) total += list.size();
  bridges_.reserve(total);  // exactly: growth by doubling would leave up to half unused
  for (auto& list : found) {
    std::sort(list.begin(), list.end(),
              [](const SinterBridge& a, const SinterBridge& b) { return a.j < b.j; });
    bridges_.insert(bridges_.end(), list.begin(), list.end());
  }
}

int Engine::block_count() const {
  return local_count_ >= 512 ? std::max(1, omp_get_max_threads()) : 1;
}

void Engine::balance_blocks() {
  const int nb = block_count();
  make_chunks(chunks_, particles_.owned, nb);
  if (comm_) make_chunks(held_chunks_, particles_.local, nb);
  thread_moved_.assign(static_cast<std::size_t>(nb), 0.0);
}

void Engine::make_chunks(Chunks& chunks, const std::vector<std::uint8_t>& mask, int nb) {
  std::vector<std::size_t> block(static_cast<std::size_t>(nb) + 1, n_);
  block[0] = 0;
  if (nb > 1) {
    auto work = [&](std::size_t i) { return mask[i] ? particle_work(i) : 0.0; };
    double total = 0;
    for (std::size_t i = 0; i < n_; ++i) total += work(i);
    double acc = 0;
    int b = 1;
    for (std::size_t i = 0; i < n_ && b < nb; ++i) {
      acc += work(i);
      while (b < nb && acc >= total * b / nb) block[b++] = i + 1;
    }
  }
  // Chunks of 256 particles (the last of a block shorter): small enough to rebalance a stalled
  // thread's block, large enough that taking one (an atomic add) costs nothing. Only the runs of
  // particles in the mask (in a distributed run: owned, or held).
  constexpr std::size_t chunk = 256;
  chunks.lo.clear();
  chunks.hi.clear();
  chunks.block.assign(1, 0);
  for (int b = 0; b < nb; ++b) {
    std::size_t lo = block[b];
    while (lo < block[b + 1]) {
      if (!mask[lo]) {
        ++lo;
        continue;
      }
      std::size_t hi = lo + 1;
      while (hi < block[b + 1] && hi < lo + chunk && mask[hi]) ++hi;
      chunks.lo.push_back(lo);
      chunks.hi.push_back(hi);
      lo = hi;
    }
    chunks.block.push_back(chunks.lo.size());
  }
  chunks.next.reset(new ChunkCounter[static_cast<std::size_t>(nb)]);
}

template <class Body>
void Engine::for_chunks(const Chunks& ch, Body&& body) {
  const int nb = static_cast<int>(ch.block.size()) - 1;
  if (nb <= 1) {
    for (std::size_t c = 0; c < ch.lo.size(); ++c) body(ch.lo[c], ch.hi[c], c, 0);
    return;
  }
  for (int b = 0; b < nb; ++b) ch.next[b].next.store(ch.block[b], std::memory_order_relaxed);
#pragma omp parallel num_threads(nb)
  {
    // Own block first, then whatever the others left; with fewer threads than blocks granted,
    // the same loop still takes every chunk once.
    const int t = omp_get_thread_num();
    for (int k = 0; k < nb; ++k) {
      const int b = (t + k) % nb;
      for (;;) {
        const std::size_t c = ch.next[b].next.fetch_add(1, std::memory_order_relaxed);
        if (c >= ch.block[b + 1]) break;
        body(ch.lo[c], ch.hi[c], c, t);
      }
    }
  }
}

void Engine::build_neighbours() {
  const Box& box = film_.box;
  for (std::size_t i = 0; i < n_; ++i) wrap(particles_.position[i]);
  if (comm_) redistribute();
  double rmax = 0;
  for (double r : particles_.contact_radius) rmax = std::max(rmax, r);
  const double cut = 2 * rmax + list_cut_extra_ + scene_.skin;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k] && box.edges[k] < 2 * cut)
      throw DataError("the periodic box (" + length_text(box.edges[k]) + " along " +
                      std::string(1, "xyz"[k]) +
                      ") is narrower than twice the interaction range (" + length_text(cut) +
                      ": the largest contact diameter, adhesion reach and skin)");
  // Each thread searches the pairs of its own block of rows, in order, into its own buffer:
  // entries (j << 1) | near, near: closer than contact + skin, so the pair may touch before the
  // next rebuild (each particle moves less than half the skin until then). The rows then lie in
  // the buffers in list order, and the list is their concatenation.
  const CellList cells(particles_.position, box, cut, comm_ ? particles_.local.data() : nullptr);
  std::vector<std::uint32_t> start(n_ + 1, 0), slot_start(n_ + 1, 0);
  // The first build, or the held set changed.
  if (chunks_.block.empty() || comm_) balance_blocks();
  std::vector<std::vector<std::uint32_t>> rows(held_chunks().lo.size());
  for_held_blocks([&](std::size_t lo, std::size_t hi, std::size_t c, int) {
    auto& buf = rows[c];
    buf.reserve(list_start_.size() == n_ + 1 ? list_start_[hi] - list_start_[lo] + (hi - lo)
                                             : hi - lo);
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t first = buf.size();
      cells.visit_pairs_of(i, [&](std::size_t, std::size_t j, const Vec3& d) {
        // Within a rigid body contacts are internal forces: they would cancel, so they are left
        // out.
        if (rigid_ && bodies_.body_of[i] == bodies_.body_of[j]) return;
        if (!particles_.owned[i] && !particles_.owned[j])
          return;  // two ghosts: their owners compute the pair
        const double contact = particles_.contact_radius[i] + particles_.contact_radius[j];
        const double range = contact + list_cut_extra_ + scene_.skin, near = contact + scene_.skin;
        const double r2 = d.squaredNorm();
        if (r2 < range * range)
          buf.push_back(static_cast<std::uint32_t>(j << 1) | (r2 < near * near ? 1u : 0u));
      });
      std::sort(buf.begin() + static_cast<std::ptrdiff_t>(first), buf.end());
      std::uint32_t near = 0;
      for (std::size_t q = first; q < buf.size(); ++q) near += buf[q] & 1u;
      start[i + 1] = static_cast<std::uint32_t>(buf.size() - first);
      slot_start[i + 1] = near;
    }
  });
  for (std::size_t i = 0; i < n_; ++i) {
    start[i + 1] += start[i];
    slot_start[i + 1] += slot_start[i];
  }
  std::vector<std::uint32_t> nl(start[n_]), slot(start[n_]);
  std::vector<Vec3> slip(slot_start[n_], Vec3::Zero());
  for_held_blocks([&](std::size_t lo, std::size_t hi, std::size_t c, int) {
    const std::uint32_t* entry = rows[c].data();
    for (std::size_t i = lo; i < hi; ++i) {
      std::uint32_t next = slot_start[i];
      for (std::uint32_t k = start[i]; k < start[i + 1]; ++k, ++entry) {
        nl[k] = *entry >> 1;
        slot[k] = (*entry & 1u) ? next++ : no_slot;
      }
      if (list_start_.empty()) continue;
      // Carry the tangential history of pairs that stay in the list (both lists sorted by j).
      std::uint32_t a = list_start_[i], b = start[i];
      while (a < list_start_[i + 1] && b < start[i + 1]) {
        if (list_j_[a] < nl[b]) {
          ++a;
        } else if (list_j_[a] > nl[b]) {
          ++b;
        } else {
          if (contact_slot_[a] != no_slot && slot[b] != no_slot)
            slip[slot[b]] = slip_[contact_slot_[a]];
          ++a;
          ++b;
        }
      }
    }
    rows[c] = {};  // freed as soon as copied, before the list arrays below grow
  });
  list_start_ = std::move(start);
  list_j_ = std::move(nl);
  contact_slot_ = std::move(slot);
  slip_ = std::move(slip);
  const std::size_t m = list_j_.size(), contacts = slip_.size();
  // Every pair's force and every slot's torques are written by each force evaluation: no fill.
  pair_force_.resize(m);
  pair_torque_j_.resize(contacts);
  in_contact_.assign(contacts, 0);
  // Transposed index, pairs of each j in increasing i: each thread counts and then fills the
  // pairs of its own range of rows, after the ranges before it (fixed ranges, not for_blocks:
  // the fill order must follow the rows).
  const int threads = n_ >= 512 ? omp_get_max_threads() : 1;
  std::vector<std::uint32_t> count(static_cast<std::size_t>(threads) * (n_ + 1), 0);
  transposed_start_.assign(n_ + 1, 0);
  transposed_.resize(m);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t lo = n_ * t / nt, hi = n_ * (t + 1) / nt;
    std::uint32_t* mine = count.data() + static_cast<std::size_t>(t) * (n_ + 1);
    for (std::size_t k = list_start_[lo]; k < list_start_[hi]; ++k) ++mine[list_j_[k]];
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t j = 0; j < n_; ++j) {
        std::uint32_t at = transposed_start_[j];
        for (int u = 0; u < nt; ++u) {
          std::uint32_t& c = count[static_cast<std::size_t>(u) * (n_ + 1) + j];
          const std::uint32_t here = c;
          c = at;
          at += here;
        }
        transposed_start_[j + 1] = at;
      }
    }
    for (std::size_t i = lo; i < hi; ++i)
      for (std::uint32_t k = list_start_[i]; k < list_start_[i + 1]; ++k)
        transposed_[mine[list_j_[k]]++] = k;
  }
  particles_.position_at_build = particles_.position;
  ++builds_;
  balance_blocks();
  if (!pending_rows_.empty()) {  // the history of primaries that arrived from other ranks
    apply_contact_rows(pending_rows_, ContactHistoryRow::columns);
    pending_rows_.clear();
  }
  if (comm_) setup_cross_forces();
}

template <unsigned E>
void Engine::pair_forces() {
  const Box& box = film_.box;
  const double dt = scene_.dt;
  const AdhesionTable& table = *table_;
  const double arm_shift = scene_.sliding.lever_arm_shift;
  (void)arm_shift;
  for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
    for (std::size_t i = lo; i < hi; ++i) {
      const Vec3 xi = particles_.position[i];
      const double ri = particles_.radius[i], rci = particles_.contact_radius[i];
      // Row i's share of f_i and t_i, summed here in row order (the order compute_forces adds the
      // other rows' shares after it): the same bits as summing stored values later, without the
      // per-slot torque on i.
      Vec3 f_row = Vec3::Zero(), t_row = Vec3::Zero();
      for (std::uint32_t k = list_start_[i]; k < list_start_[i + 1]; ++k) {
        const std::uint32_t j = list_j_[k], s = contact_slot_[k];
        Vec3 d = xi - particles_.position[j];
        minimum_image(d, box);
        const double r2 = d.squaredNorm();
        const double rcj = particles_.contact_radius[j];
        const double contact = rci + rcj;
        const double range = std::max(particles_.radius[j] + ri + list_cut_extra_, contact);
        Vec3 force = Vec3::Zero(), ti = Vec3::Zero(), tj = Vec3::Zero();
        std::uint8_t touching = 0;
        if (r2 < range * range) {
          const double r = std::sqrt(r2);
          if (r < 1e-3 * contact) {  // reported after the loop: no exceptions inside OpenMP
#pragma omp critical
            bad_pair_ = (static_cast<long long>(film_index(i)) << 32) | film_index(j);
            continue;
          }
          const Vec3 n = d / r;
          const int pair = table.pair_index(particles_.size_class[i], particles_.size_class[j]);
          double fn = 0;
          if constexpr ((E & (effect::capillary | effect::solvation)) != 0)
            fn += table.force(pair, r - ri - particles_.radius[j]);
          const double overlap = contact - r;
          if (overlap > 0 && s == no_slot) {  // cannot happen while the list is rebuilt in time
#pragma omp critical
            bad_slot_ = (static_cast<long long>(film_index(i)) << 32) | film_index(j);
            continue;
          }
          if (overlap > 0) {
            touching = 1;
            const double reff = rci * rcj / contact;
            if constexpr ((E & effect::hertz) != 0)
              fn += hertz_force_from_constant(hertz_coef_[pair], overlap);
            if constexpr ((E & (effect::damping | effect::sliding)) != 0) {
              const double arm_i = rci - arm_shift * overlap, arm_j = rcj - arm_shift * overlap;
              const Vec3 vrel =
                  particles_.velocity[i] - particles_.velocity[j] -
                  (arm_i * particles_.angular_velocity[i] + arm_j * particles_.angular_velocity[j])
                      .cross(n);
              const double vn = vrel.dot(n);
              if constexpr ((E & effect::damping) != 0)
                fn += normal_damping_force(scene_.damping, reff, vn);
              if constexpr ((E & effect::sliding) != 0) {
                const double area = contact_area(rci, rcj, r);
                const Vec3 ft = sliding_force(scene_.sliding, area, n, vrel - vn * n, dt, slip_[s]);
                force += ft;
                const Vec3 lever_i = -arm_i * n, lever_j = -arm_j * n;
                ti += lever_i.cross(ft);
                tj += lever_j.cross(ft);
              }
            }
            if constexpr ((E & effect::rolling) != 0) {
              const double area = contact_area(rci, rcj, r);
              const Vec3 m =
                  rolling_torque(scene_.rolling, area, reff, n,
                                 particles_.angular_velocity[i] - particles_.angular_velocity[j]);
              ti += m;
              tj -= m;
            }
          } else if constexpr ((E & effect::sliding) != 0) {
            if (s != no_slot) slip_[s].setZero();  // the contact has opened
          }
          force += fn * n;
        } else if constexpr ((E & effect::sliding) != 0) {
          if (s != no_slot) slip_[s].setZero();
        }
        pair_force_[k] = force;
        f_row += force;
        if (s != no_slot) {
          t_row += ti;
          pair_torque_j_[s] = tj;
          in_contact_[s] = touching;
        }
      }
      particles_.force[i] = f_row;
      particles_.torque[i] = t_row;
    }
  });
}

template <std::size_t... I>
std::array<void (Engine::*)(), sizeof...(I)> Engine::pair_table(std::index_sequence<I...>) {
  return {{&Engine::pair_forces<static_cast<unsigned>(I)>...}};
}

void Engine::dispatch_pair_forces() {
  // One instantiation of the pair loop per subset of the six pair effects (bits 0-5).
  static const auto table = pair_table(std::make_index_sequence<64>{});
  bad_pair_ = bad_slot_ = -1;
  (this->*table[scene_.effects & effect::pair_effects])();
  if (bad_slot_ >= 0)
    throw DataError("step " + std::to_string(step_) + ": internal error: particles " +
                    std::to_string(bad_slot_ >> 32) + " and " +
                    std::to_string(bad_slot_ & 0xffffffff) +
                    " touch without a contact slot (the neighbour list was not rebuilt in time)");
  if (bad_pair_ >= 0)
    throw DataError("step " + std::to_string(step_) + ": particles " +
                    std::to_string(bad_pair_ >> 32) + " and " +
                    std::to_string(bad_pair_ & 0xffffffff) + " sit at nearly the same centre");
}

template <bool Conventions>
void Engine::bridge_forces() {
  const Box& box = film_.box;
  const double dt = scene_.dt;
  const SinterBridgeParams& bp = scene_.bridge;
  // Each bridge is computed by the thread that owns its first particle (see for_blocks), on the
  // rank that owns it.
  for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
    for (std::uint32_t q = bridges_of_i_start_[lo]; q < bridges_of_i_start_[hi]; ++q) {
      const std::uint32_t b = bridges_of_i_[q];
      SinterBridge& br = bridges_[b];
      bridge_force_[b].setZero();
      bridge_torque_i_[b].setZero();
      bridge_torque_j_[b].setZero();
      if (br.status != BridgeStatus::intact) continue;
      const std::size_t i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      Vec3 d = particles_.position[i] - particles_.position[j];
      minimum_image(d, box);
      const double r = d.norm();
      const Vec3 n = d / r;
      double Ri = particles_.radius[i], Rj = particles_.radius[j];
      double li = r * Ri / (Ri + Rj), lj = r - li;  // contact point divides r by the radii
      BridgeUpdate update;
      if constexpr (Conventions) {
        const double Rci = particles_.contact_radius[i], Rcj = particles_.contact_radius[j];
        if (bp.dem_lever_arms) {
          li = Rci;
          lj = Rcj;
        }
        if (bp.dem_radii_rotation) {
          Ri = Rci;
          Rj = Rcj;
        }
        if (bp.twist_gap_defect && r > Rci + Rcj) update.axial_scale = r;
        update.incremental = bp.incremental_loads;
      }
      const Vec3 vrel =
          particles_.velocity[i] - particles_.velocity[j] -
          (li * particles_.angular_velocity[i] + lj * particles_.angular_velocity[j]).cross(n);
      const double vn = vrel.dot(n);
      const Vec3 vt = vrel - vn * n;
      const Vec3 wrel =
          bp.rotation == BridgeRotation::authors
              ? Vec3((Ri * particles_.angular_velocity[i] - Rj * particles_.angular_velocity[j]) /
                     r)
              : Vec3(particles_.angular_velocity[i] - particles_.angular_velocity[j]);
      sinter_bridge_step(bridge_k_[b], br, n, r, vn, vt, wrel, dt, update);
      if (bp.breakable) {
        double sigma, tau;
        bridge_stresses(bp, br, bridge_k_[b].normal * (r - br.rest_length), sigma, tau);
        const bool normal = sigma >= bp.tensile_strength, tangential = tau >= bp.shear_strength;
        if (normal || tangential) {
          br.status = normal ? BridgeStatus::broken_normal : BridgeStatus::broken_tangential;
          br.break_time = time_;
          Vec3 mid = particles_.position[j] + 0.5 * d;
          br.break_position = mid;
          br.break_sigma = sigma;
          br.break_tau = tau;
          if (!Conventions || !bp.force_on_break_step) continue;
        }
      }
      bridge_force_[b] = br.normal_force + br.shear_force;
      const Vec3 moment = br.twist_moment + br.bend_moment;
      bridge_torque_i_[b] = moment + (-li * n).cross(br.shear_force);
      bridge_torque_j_[b] = -moment - (lj * n).cross(br.shear_force);
    }
  });
}

void Engine::wall_forces() {
  const double dt = scene_.dt;
  // One wall on particle i: `depth` its overlap, `nrm` the wall's normal into the film, `speed`
  // the wall's velocity along z. (Subtracting a zero velocity for the fixed wall is exact.)
  auto one_wall = [&](std::size_t i, double depth, const Vec3& nrm, double speed, WallHistory& h,
                      double& fn) {
    if (depth <= 0) {
      h = {};
      fn = 0;
      return;
    }
    Vec3 force, torque;
    fn = wall_contact(scene_.wall, particles_.contact_radius[i], particles_.mass[i], depth, nrm,
                      particles_.velocity[i] - Vec3(0, 0, speed), particles_.angular_velocity[i],
                      dt, h, force, torque);
    particles_.force[i] += force;
    particles_.torque[i] += torque;
  };
  for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
    for (std::size_t i = lo; i < hi; ++i) {
      const double R = particles_.contact_radius[i];
      one_wall(i, R - (particles_.position[i].z() - wall_lo_), Vec3::UnitZ(), 0.0,
               particles_.wall_history_lower[i], particles_.wall_force_lower[i]);
      one_wall(i, R - (wall_hi_ - particles_.position[i].z()), -Vec3::UnitZ(), wall_velocity_,
               particles_.wall_history_upper[i], particles_.wall_force_upper[i]);
    }
  });
}

void Engine::compute_forces() {
  dispatch_pair_forces();
  if (scene_.effects & effect::bridges) {
    if (scene_.bridge.any_convention())
      bridge_forces<true>();
    else
      bridge_forces<false>();
  }
  if (comm_) exchange_cross_forces();
  for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
    for (std::size_t i = lo; i < hi; ++i) {
      Vec3 f = particles_.force[i], t = particles_.torque[i];  // row i's pairs (pair_forces)
      for (std::uint32_t q = transposed_start_[i]; q < transposed_start_[i + 1]; ++q) {
        const std::uint32_t k = transposed_[q];
        f -= pair_force_[k];
        if (contact_slot_[k] != no_slot) t += pair_torque_j_[contact_slot_[k]];
      }
      if (!bridges_.empty() && (scene_.effects & effect::bridges)) {
        for (std::uint32_t q = bridges_of_i_start_[i]; q < bridges_of_i_start_[i + 1]; ++q) {
          f += bridge_force_[bridges_of_i_[q]];
          t += bridge_torque_i_[bridges_of_i_[q]];
        }
        for (std::uint32_t q = bridges_of_j_start_[i]; q < bridges_of_j_start_[i + 1]; ++q) {
          f -= bridge_force_[bridges_of_j_[q]];
          t += bridge_torque_j_[bridges_of_j_[q]];
        }
      }
      if (drag_ > 0) {
        f -= drag_ * particles_.velocity[i];
        t -= drag_ * particles_.contact_radius[i] * particles_.contact_radius[i] *
             particles_.angular_velocity[i];
      }
      particles_.force[i] = f;
      particles_.torque[i] = t;
    }
  });
  if (scene_.effects & effect::walls) wall_forces();
  for (const auto& [g, fe] : external_)
    if (particles_.owned[engine_index(g)]) particles_.force[engine_index(g)] += fe;
}

void Engine::set_external_force(std::size_t i, const Vec3& f) {
  for (auto& e : external_)
    if (e.first == i) {
      e.second = f;
      return;
    }
  external_.push_back({i, f});
}

double Engine::bridge_energy() const {
  double e = 0;
  for (std::size_t b = 0; b < bridges_.size() && b < bridge_k_.size(); ++b) {
    const auto& br = bridges_[b];
    if (br.status != BridgeStatus::intact || !particles_.owned[static_cast<std::size_t>(br.i)])
      continue;
    const auto& k = bridge_k_[b];
    e += 0.5 * (br.normal_force.squaredNorm() / k.normal + br.shear_force.squaredNorm() / k.shear +
                br.twist_moment.squaredNorm() / k.twist + br.bend_moment.squaredNorm() / k.bend);
  }
  if (comm_) {
    std::vector<double> v = {e};
    comm_->sum(v);
    e = v[0];
  }
  return e;
}

void Engine::check_state() const {
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i] &&
        (!particles_.position[i].allFinite() || !particles_.velocity[i].allFinite() ||
         !particles_.angular_velocity[i].allFinite()))
      throw DataError("step " + std::to_string(step_) + ": particle " +
                      std::to_string(film_index(i)) +
                      " has a non-finite position or velocity (unstable: reduce dt?)");
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i] && particles_.velocity[i].norm() > scene_.max_speed)
      throw DataError("step " + std::to_string(step_) + ": particle " +
                      std::to_string(film_index(i)) + " moves at " +
                      std::to_string(particles_.velocity[i].norm()) +
                      " m/s, beyond max-speed (unstable: reduce dt?)");
  for (std::size_t i = 0; i < n_; ++i)
    for (std::uint32_t k = list_start_[i]; k < list_start_[i + 1]; ++k) {
      if (contact_slot_[k] == no_slot || !in_contact_[contact_slot_[k]] || !particles_.owned[i])
        continue;
      const std::uint32_t j = list_j_[k];
      Vec3 d = particles_.position[i] - particles_.position[j];
      minimum_image(d, film_.box);
      const double overlap = particles_.contact_radius[i] + particles_.contact_radius[j] - d.norm();
      const double limit =
          scene_.max_overlap * std::min(particles_.contact_radius[i], particles_.contact_radius[j]);
      if (overlap > limit)
        throw OverlapError("step " + std::to_string(step_) + ": particles " +
                           std::to_string(film_index(i)) + " and " + std::to_string(film_index(j)) +
                           " overlap by " + std::to_string(overlap * 1e9) +
                           " nm, beyond max-overlap " + std::to_string(limit * 1e9) +
                           " nm (unstable?)");
    }
}

double Engine::moved_since_build(std::size_t i) const {
  Vec3 d = particles_.position[i] - particles_.position_at_build[i];
  minimum_image(d, film_.box);
  return d.squaredNorm();
}

void Engine::step() {
  const double dt = scene_.dt;
  if (chunks_.block.size() != static_cast<std::size_t>(block_count()) + 1)
    balance_blocks();  // the thread count changed since the last build
  std::fill(thread_moved_.begin(), thread_moved_.end(), 0.0);
  // Displacement since the last build, as the minimum image (a rigid body's primaries are
  // wrapped into the box as they go); measured in the drift pass, which reads particles_.position
  // anyway.
  if (rigid_) {
    rigid_step();
    for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int t) {
      double m = thread_moved_[t];
      for (std::size_t i = lo; i < hi; ++i) m = std::max(m, moved_since_build(i));
      thread_moved_[t] = m;
    });
  } else {
    for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int t) {
      double m = thread_moved_[t];
      // Owned primaries only: ghosts get their new state from their owners.
      for (std::size_t i = lo; i < hi; ++i) {
        if (!particles_.frozen[i]) {
          particles_.velocity[i] += 0.5 * dt / particles_.mass[i] * particles_.force[i];
          particles_.angular_velocity[i] += 0.5 * dt / particles_.inertia[i] * particles_.torque[i];
        }
        particles_.position[i] += dt * particles_.velocity[i];
        m = std::max(m, moved_since_build(i));
      }
      thread_moved_[t] = m;
    });
  }
  double moved = *std::max_element(thread_moved_.begin(), thread_moved_.end());
  if (comm_) moved = comm_->max(moved);
  wall_hi_ += dt * wall_velocity_;
  time_ += dt;
  ++step_;
  if (4 * moved > scene_.skin * scene_.skin)
    build_neighbours();
  else if (comm_ && !rigid_)  // a rigid body's primaries are placed from its (shared) state
    exchange_ghosts(ghost_step_send_, ghost_step_recv_);
  compute_forces();
  if (rigid_) {
    body_loads();
    rigid_kick();
    place_members(false);
  } else {
    for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
      for (std::size_t i = lo; i < hi; ++i) {
        if (particles_.frozen[i]) continue;
        particles_.velocity[i] += 0.5 * dt / particles_.mass[i] * particles_.force[i];
        particles_.angular_velocity[i] += 0.5 * dt / particles_.inertia[i] * particles_.torque[i];
      }
    });
  }
  if (step_ % 1000 == 0) check_state();
}

void Engine::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
  check_state();
}

Observables Engine::observe() const {
  Observables o;
  o.step = step_;
  o.time = time_;
  double ke = 0, top = -1e300, bottom = 1e300, vp = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!particles_.owned[i]) continue;
    ke += 0.5 * particles_.mass[i] * particles_.velocity[i].squaredNorm() +
          0.5 * particles_.inertia[i] * particles_.angular_velocity[i].squaredNorm();
    top = std::max(top, particles_.position[i].z() + particles_.radius[i]);
    bottom = std::min(bottom, particles_.position[i].z() - particles_.radius[i]);
    vp += 4.0 / 3.0 * M_PI * std::pow(particles_.radius[i], 3);
  }
  long contacts = 0;
  if (!comm_) {
    for (std::uint8_t c : in_contact_) contacts += c;
  } else {  // each pair once: on the owner of its first primary
    for (std::size_t i = 0; i < n_; ++i)
      if (particles_.owned[i])
        for (std::uint32_t k = list_start_[i]; k < list_start_[i + 1]; ++k)
          if (contact_slot_[k] != no_slot) contacts += in_contact_[contact_slot_[k]];
  }
  for (const auto& b : bridges_) {
    if (!particles_.owned[static_cast<std::size_t>(b.i)]) continue;
    if (b.status == BridgeStatus::intact) ++o.bridges_intact;
    if (b.status == BridgeStatus::broken_normal) ++o.bridges_broken_normal;
    if (b.status == BridgeStatus::broken_tangential) ++o.bridges_broken_tangential;
  }
  if (scene_.effects & effect::walls)
    for (std::size_t i = 0; i < n_; ++i) {  // sequential: the same sum whatever the threads
      if (!particles_.owned[i]) continue;
      o.force_lower += particles_.wall_force_lower[i];
      o.force_upper += particles_.wall_force_upper[i];
    }
  if (comm_) {
    // Counts and extremes are exact in any order; the sums are taken over the particles in film
    // order, as in one process, so that the stop criteria see the same bits.
    std::vector<double> counts = {static_cast<double>(contacts),
                                  static_cast<double>(o.bridges_intact),
                                  static_cast<double>(o.bridges_broken_normal),
                                  static_cast<double>(o.bridges_broken_tangential)};
    comm_->sum(counts);
    contacts = std::lround(counts[0]);
    o.bridges_intact = std::lround(counts[1]);
    o.bridges_broken_normal = std::lround(counts[2]);
    o.bridges_broken_tangential = std::lround(counts[3]);
    top = comm_->max(top);
    bottom = -comm_->max(-bottom);
    const bool walls = (scene_.effects & effect::walls) != 0;
    std::vector<double> terms;
    for (std::size_t i = 0; i < n_; ++i) {
      if (!particles_.owned[i]) continue;
      terms.insert(terms.end(),
                   {0.5 * particles_.mass[i] * particles_.velocity[i].squaredNorm() +
                        0.5 * particles_.inertia[i] * particles_.angular_velocity[i].squaredNorm(),
                    4.0 / 3.0 * M_PI * std::pow(particles_.radius[i], 3),
                    walls ? particles_.wall_force_lower[i] : 0.0,
                    walls ? particles_.wall_force_upper[i] : 0.0});
    }
    const std::vector<double> s = sums_in_film_order(terms, 4);
    ke = s[0];
    vp = s[1];
    o.force_lower = s[2];
    o.force_upper = s[3];
  }
  o.kinetic_energy = ke;
  o.film_height = top;
  o.coordination = 2.0 * static_cast<double>(contacts) / static_cast<double>(n_);
  const double area = film_.box.edges.x() * film_.box.edges.y();
  if (area > 0 && top > bottom) o.porosity_film = 1 - vp / (area * (top - bottom));
  if (scene_.effects & effect::walls) {
    o.wall_lower = wall_lo_;
    o.wall_upper = wall_hi_;
    if (area > 0) {
      o.pressure_lower = o.force_lower / area;
      o.pressure_upper = o.force_upper / area;
      o.porosity_walls = 1 - vp / (area * (wall_hi_ - wall_lo_));
    }
  }
  return o;
}

Film Engine::state() const {
  Film f = film_;
  f.position = film_order(particles_.position);
  f.velocity = film_order(particles_.velocity);
  f.angular_velocity = film_order(particles_.angular_velocity);
  f.bridges.resize(bridges_.size());
  for (std::size_t k = 0; k < bridges_.size(); ++k)
    f.bridges[bridge_film_index(k)] = bridge_in_film_indices(k);
  f.step = step_;
  f.time = time_;
  if (rigid_) {  // each primary turns with its body: the body's principal frame -> world
    f.orientation.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const auto& q = bodies_.state[bodies_.body_of[engine_index(i)]].orientation;
      f.orientation[i] = {q.w(), q.x(), q.y(), q.z()};
    }
  }
  // Along open axes the box is only an extent: widen it to hold the particles where they went.
  for (int k = 0; k < 3; ++k) {
    if (f.box.periodic[k]) continue;
    double lo = f.box.offset[k], hi = f.box.offset[k] + f.box.edges[k];
    for (const Vec3& p : particles_.position) {
      lo = std::min(lo, p[k]);
      hi = std::max(hi, p[k]);
    }
    f.box.offset[k] = lo;
    // lo + (hi - lo) can round below hi: widen by ulps until the last particle is inside.
    double edge = hi - lo;
    while (lo + edge < hi) edge = std::nextafter(edge, 1e300);
    f.box.edges[k] = edge;
  }
  // Contact history: (i, j, slip, in contact) for pairs in contact or with a non-zero slip.
  // (On several ranks: rank 0's rows of all ranks, after gather_to_root(true).)
  Film::Extra h;
  h.unit = "1";
  h.values = comm_ ? gathered_rows_ : contact_rows();
  constexpr auto cols = static_cast<std::int64_t>(ContactHistoryRow::columns);
  const auto rows = static_cast<std::int64_t>(h.values.size()) / cols;
  h.dims = {rows, cols};
  if (rows > 0) f.extras[key::contact_history] = h;
  return f;
}

Film Engine::checkpoint_state() const {
  Film f = state();
  auto vec3s = [&](const std::vector<Vec3>& a) {
    Film::Extra x;
    x.dims = {static_cast<std::int64_t>(a.size()), 3};
    x.values.reserve(3 * a.size());
    for (const Vec3& p : a) x.values.insert(x.values.end(), {p.x(), p.y(), p.z()});
    return x;
  };
  f.extras[key::engine_force] = vec3s(film_order(particles_.force));
  f.extras[key::engine_force].unit = "N";
  f.extras[key::engine_torque] = vec3s(film_order(particles_.torque));
  f.extras[key::engine_torque].unit = "N m";
  f.extras[key::engine_position_at_build] = vec3s(film_order(particles_.position_at_build));
  f.extras[key::engine_position_at_build].unit = "m";
  if (rigid_) {
    Film::Extra b;
    b.dims = {static_cast<std::int64_t>(bodies_.size()), 17};
    for (std::size_t k = 0; k < bodies_.size(); ++k) {
      const RigidBodyState& s = bodies_.state[k];
      const auto& q = s.orientation;
      b.values.insert(b.values.end(),
                      {s.centre.x(), s.centre.y(), s.centre.z(), s.velocity.x(), s.velocity.y(),
                       s.velocity.z(), q.w(), q.x(), q.y(), q.z(), s.momentum_body.x(),
                       s.momentum_body.y(), s.momentum_body.z(), bodies_.inertia[k].x(),
                       bodies_.inertia[k].y(), bodies_.inertia[k].z(), bodies_.mass[k]});
    }
    f.extras[key::engine_body] = b;
    f.extras[key::engine_body_offset] = vec3s(bodies_.offset);
    f.extras[key::engine_body_offset].unit = "m";
  }
  Film::Extra st;
  st.dims = {4};
  st.values = {static_cast<double>(step_), drag_, wall_lo_, wall_hi_};
  f.extras[key::engine_state] = st;
  if (scene_.effects & effect::walls) {
    // Rows (i, side 0 lower / 1 upper, normal force, slip xyz, rolling torque xyz) for touching
    // walls.
    Film::Extra w;
    long rows = 0;
    for (std::size_t g = 0; g < n_; ++g)
      for (int side = 0; side < 2; ++side) {
        const std::size_t i = engine_index(g);
        const WallHistory& h =
            side == 0 ? particles_.wall_history_lower[i] : particles_.wall_history_upper[i];
        const double fn =
            side == 0 ? particles_.wall_force_lower[i] : particles_.wall_force_upper[i];
        if (fn == 0 && h.slip.squaredNorm() == 0 && h.rolling_torque.squaredNorm() == 0) continue;
        w.values.insert(w.values.end(), {static_cast<double>(g), static_cast<double>(side), fn,
                                         h.slip.x(), h.slip.y(), h.slip.z(), h.rolling_torque.x(),
                                         h.rolling_torque.y(), h.rolling_torque.z()});
        ++rows;
      }
    w.dims = {rows, 9};
    f.extras[key::engine_wall_history] = w;
  }
  return f;
}

double Engine::rayleigh_step() const {
  // Rayleigh step with the bridge material's shear modulus (model notes sec. 5).
  const double G = scene_.bridge.shear_modulus(), nu = scene_.bridge.poisson_ratio;
  double rmin = 1e300;
  for (double r : particles_.contact_radius) rmin = std::min(rmin, r);
  return M_PI * rmin * std::sqrt(scene_.sizes.density / G) / (0.1631 * nu + 0.8766);
}

double Engine::stability_limit() const {
  double limit = 1e300;
  // Bridges: axial spring on the reduced mass, and the rotational springs on the moment of inertia.
  for (std::size_t b = 0; b < bridges_.size(); ++b) {
    const auto i = static_cast<std::size_t>(bridges_[b].i),
               j = static_cast<std::size_t>(bridges_[b].j);
    const double m =
        particles_.mass[i] * particles_.mass[j] / (particles_.mass[i] + particles_.mass[j]);
    const double I = std::min(particles_.inertia[i], particles_.inertia[j]);
    const auto& k = bridge_k_.empty() ? bridge_stiffness(scene_.bridge, bridges_[b].bridge_radius,
                                                         bridges_[b].rest_length)
                                      : bridge_k_[b];
    const double l = 0.5 * bridges_[b].rest_length;
    limit = std::min({limit, 2 * std::sqrt(m / k.normal),
                      2 * std::sqrt(I / (k.bend + k.shear * l * l)), 2 * std::sqrt(I / k.twist)});
  }
  // Contacts: the Hertz tangent stiffness at the nominal overlap of the stiffest class pair.
  double mmin = 1e300;
  for (double m : particles_.mass) mmin = std::min(mmin, m);
  const double d0 = scene_.sizes.contact_offset;
  for (double c : hertz_coef_)
    limit = std::min(limit, 2 * std::sqrt(0.5 * mmin / (1.5 * std::fabs(c) * std::sqrt(d0))));
  return limit;
}

}  // namespace filmdem::dem
