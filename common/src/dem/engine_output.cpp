#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <type_traits>
#include <utility>

#include "filmdem/dem/engine.hpp"
#include "filmdem/dem/engine_checkpoint_rows.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

Observables Engine::observe() const {
  Observables o;
  o.step = d_.step;
  o.time = time_;
  // Counts and extremes are exact in any order; the sums are taken over the particles in film
  // order (domain.hpp), so that the stop criteria see the same bits on any number of ranks.
  const bool walls = (d_.scene.effects & effect::walls) != 0;
  double top = -1e300, bottom = 1e300;
  long contacts = 0;  // each pair once: on the owner of its first primary
  std::vector<double> terms;
  terms.reserve(4 * d_.n);
  for (std::size_t i = 0; i < d_.n; ++i) {
    if (!d_.particles.owned[i]) continue;
    top = std::max(top, d_.particles.position[i].z() + d_.particles.radius[i]);
    bottom = std::min(bottom, d_.particles.position[i].z() - d_.particles.radius[i]);
    for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k)
      if (d_.list.slot[k] != no_slot) contacts += d_.list.in_contact[d_.list.slot[k]];
    terms.insert(terms.end(), {0.5 * d_.particles.mass[i] * d_.particles.velocity[i].squaredNorm() +
                                   0.5 * d_.particles.inertia(i) *
                                       d_.particles.angular_velocity[i].squaredNorm(),
                               4.0 / 3.0 * M_PI * std::pow(d_.particles.radius[i], 3),
                               walls ? d_.particles.wall_force_lower[i] : 0.0,
                               walls ? d_.particles.wall_force_upper[i] : 0.0});
  }
  for (const auto& b : d_.bridges.state) {
    if (!d_.particles.owned[static_cast<std::size_t>(b.i)]) continue;
    if (b.status == BridgeStatus::intact) ++o.bridges_intact;
    if (b.status == BridgeStatus::broken_normal) ++o.bridges_broken_normal;
    if (b.status == BridgeStatus::broken_tangential) ++o.bridges_broken_tangential;
  }
  for (const auto& x : d_.bridges.detached) {
    if (x.bridge.status == BridgeStatus::broken_normal) ++o.bridges_broken_normal;
    if (x.bridge.status == BridgeStatus::broken_tangential) ++o.bridges_broken_tangential;
  }
  std::vector<double> counts = {static_cast<double>(contacts),
                                static_cast<double>(o.bridges_intact),
                                static_cast<double>(o.bridges_broken_normal),
                                static_cast<double>(o.bridges_broken_tangential)};
  domain_->sum(counts);
  contacts = std::lround(counts[0]);
  o.bridges_intact = std::lround(counts[1]);
  o.bridges_broken_normal = std::lround(counts[2]);
  o.bridges_broken_tangential = std::lround(counts[3]);
  top = domain_->max(top);
  bottom = -domain_->max(-bottom);
  const std::vector<double> s = domain_->sums_in_film_order(terms, 4);
  const double ke = s[0], vp = s[1];
  o.force_lower = s[2];
  o.force_upper = s[3];
  o.kinetic_energy = ke;
  o.film_height = top;
  o.coordination = 2.0 * static_cast<double>(contacts) / static_cast<double>(d_.film_size);
  const double area = d_.film.box.edges.x() * d_.film.box.edges.y();
  if (area > 0 && top > bottom) o.porosity_film = 1 - vp / (area * (top - bottom));
  if (d_.scene.effects & effect::walls) {
    o.wall_lower = d_.walls.lower;
    o.wall_upper = d_.walls.upper;
    if (area > 0) {
      o.pressure_lower = o.force_lower / area;
      o.pressure_upper = o.force_upper / area;
      o.porosity_walls = 1 - vp / (area * (d_.walls.upper - d_.walls.lower));
    }
  }
  return o;
}

Film Engine::state() const {
  // One process: the engine's arrays, in film order; several ranks: rank 0's gathered film.
  const ParticleStore& src = output();
  const std::vector<SinterBridge>* gathered_bridges = domain_->gathered_bridges();
  Film f = d_.film;
  f.position = src.position;
  f.velocity = src.velocity;
  f.angular_velocity = src.angular_velocity;
  f.bridges = gathered_bridges ? *gathered_bridges : d_.bridges.state;
  f.step = d_.step;
  f.time = time_;
  motion_->write_state(f);
  // Along open axes the box is only an extent: widen it to hold the particles where they went.
  for (int k = 0; k < 3; ++k) {
    if (f.box.periodic[k]) continue;
    double lo = f.box.offset[k], hi = f.box.offset[k] + f.box.edges[k];
    for (const Vec3& p : src.position) {
      lo = std::min(lo, p[k]);
      hi = std::max(hi, p[k]);
    }
    f.box.offset[k] = lo;
    // lo + (hi - lo) can round below hi: widen by ulps until the last particle is inside.
    double edge = hi - lo;
    while (lo + edge < hi) edge = std::nextafter(edge, 1e300);
    f.box.edges[k] = edge;
  }
  // Contact history (contact_history.hpp) of the pairs in contact or with history left.
  // (On several ranks: rank 0's rows of all ranks, after gather_to_root(true).)
  Film::Extra h;
  h.unit = "1";
  h.values = domain_->contact_history_rows();
  const auto cols = static_cast<std::int64_t>(d_.list.row_columns());
  const auto rows = static_cast<std::int64_t>(h.values.size()) / cols;
  h.dims = {rows, cols};
  if (rows > 0) f.extras[key::contact_history] = h;
  return f;
}

Film Engine::checkpoint_state() const {
  Film f = state();
  // The store's checkpointed arrays, in film order.
  const ParticleStore& src = output();
  src.for_each([&](const auto& a, const ParticleField& field) {
    if (!field.checkpointed) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::vector<Vec3>>) {
      Film::Extra x;
      x.dims = {static_cast<std::int64_t>(a.size()), 3};
      x.values.reserve(3 * a.size());
      for (const Vec3& p : a) x.values.insert(x.values.end(), {p.x(), p.y(), p.z()});
      x.unit = field.unit;
      f.extras[std::string("engine_") + field.name] = std::move(x);
    } else {
      throw std::logic_error(std::string("checkpoint: array ") + field.name + " is not 3-vectors");
    }
  });
  motion_->write_checkpoint(f);
  Film::Extra st;
  st.values = EngineContinuation{d_.step, drag_, d_.walls.lower, d_.walls.upper}.values();
  st.dims = {static_cast<std::int64_t>(st.values.size())};
  f.extras[key::engine_state] = st;
  if (d_.scene.effects & effect::walls) {
    Film::Extra w;
    w.values = Walls::rows(src, IndexMaps{});
    constexpr auto cols = static_cast<std::int64_t>(WallHistoryRow::columns);
    w.dims = {static_cast<std::int64_t>(w.values.size()) / cols, cols};
    f.extras[key::engine_wall_history] = w;
  }
  return f;
}

}  // namespace filmdem::dem
