// The data the engine's parts share (engine_data.hpp): the operations on it that the engine, its
// domain and its motion all use.
#include "filmdem/dem/engine_data.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "filmdem/film_keys.hpp"

namespace filmdem::dem {

void EngineData::wrap(Vec3& x) const {
  const Box& box = film.box;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k]) {
      const double L = box.edges[k], o = box.offset[k];
      if (x[k] < o || x[k] >= o + L) x[k] -= L * std::floor((x[k] - o) / L);
    }
}

double EngineData::particle_work(std::size_t i) const {
  // Pairs and bridges evaluated (4 each: on the development machine a pair and a bridge cost
  // about the same, 4 times a term of the sums), pairs and bridges summed, integration.
  if (list.start.size() != n + 1 || list.transposed_start.size() != n + 1) return 1.0;
  double w = 4.0 * (list.start[i + 1] - list.start[i]) +
             (list.transposed_start[i + 1] - list.transposed_start[i]) + 8.0;
  if (bridges.of_i_start.size() == n + 1 && (scene.effects & effect::bridges))
    w += 4.0 * (bridges.of_i_start[i + 1] - bridges.of_i_start[i]) +
         (bridges.of_j_start[i + 1] - bridges.of_j_start[i]);
  return w;
}

int EngineData::block_count() const {
  const std::size_t most = n / std::max<std::size_t>(1, min_primaries_per_block);
  return static_cast<int>(
      std::max<std::size_t>(1, std::min(most, static_cast<std::size_t>(omp_get_max_threads()))));
}

int EngineData::balance_chunks() {
  const int nb = block_count();
  chunks.make(particles.owned, nb, [this](std::size_t i) { return particle_work(i); });
  thread_moved.assign(static_cast<std::size_t>(nb), 0.0);
  return nb;
}

void EngineData::add_contact_row(std::vector<double>& rows, std::size_t i, std::size_t j,
                                 std::uint32_t slot) const {
  if (list.has_history(slot)) list.append_row(rows, film_index(i), film_index(j), slot);
}

std::vector<double> EngineData::contact_rows() const {
  std::vector<double> rows;
  for (std::size_t i = 0; i < n; ++i)
    if (particles.owned[i])
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        add_contact_row(rows, i, list.partner[k], list.slot[k]);
  return rows;
}

void EngineData::apply_contact_rows(const std::vector<double>& v, std::size_t cols) {
  for (std::size_t r = 0; r + cols <= v.size(); r += cols) {
    const ContactHistoryRow row = ContactHistoryRow::read(&v[r], list.history_width, cols);
    const std::size_t i = engine_index(row.i), j = engine_index(row.j);
    if (i >= n || j >= n) continue;  // not in the film, or not held here
    const std::uint32_t slot = list.slot_of(i, static_cast<std::uint32_t>(j));
    if (slot == NeighbourList::no_slot) continue;  // not listed or too far apart to touch
    list.set_from_row(slot, row);
  }
}

SinterBridge EngineData::bridge_in_film_indices(std::size_t b) const {
  SinterBridge x = bridges.state[b];
  x.i = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.j)));
  return x;
}

void EngineData::set_bridge_from_film_indices(std::size_t film_bridge, SinterBridge x) {
  x.i = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.j)));
  bridges.state[maps.bridge_engine_index(film_bridge)] = x;
}

void Walls::place(double lowest, double highest, const Film& film, const Scene& scene) {
  if (scene.wall_lower == 0 && scene.wall_upper == 0) {
    lower = lowest - scene.wall_gap_margin;
    upper = highest + scene.wall_gap_margin;
  } else {
    lower = scene.wall_lower;
    upper = scene.wall_upper;
  }
  // Walls carried in the film by an earlier stage win over the defaults.
  auto lo = film.observables.find(key::wall_lower_position),
       hi = film.observables.find(key::wall_upper_position);
  // (A stage without walls records both at 0: those are not walls.)
  if (scene.wall_lower == 0 && scene.wall_upper == 0 && lo != film.observables.end() &&
      hi != film.observables.end() && !lo->second.value.empty() && !hi->second.value.empty() &&
      hi->second.value.back() > lo->second.value.back()) {
    lower = lo->second.value.back();
    upper = hi->second.value.back();
  }
}

std::vector<double> Walls::rows(const ParticleStore& p, const IndexMaps& maps) {
  // Engine order is film order (one process, rank 0's gathered film, or a rank's held rows).
  std::vector<double> v;
  for (std::size_t i = 0; i < p.position.size(); ++i)
    for (int side = 0; side < 2; ++side) {
      WallHistoryRow row{maps.film_index(i), side,
                         side == 0 ? p.wall_force_lower[i] : p.wall_force_upper[i],
                         side == 0 ? p.wall_history_lower[i] : p.wall_history_upper[i]};
      if (row.normal_force == 0 && row.history.slip.squaredNorm() == 0 &&
          row.history.rolling_torque.squaredNorm() == 0)
        continue;
      row.append_to(v);
    }
  return v;
}

void Walls::apply_rows(const std::vector<double>& v, ParticleStore& p, const IndexMaps& maps) {
  constexpr std::size_t cols = WallHistoryRow::columns;
  for (std::size_t r = 0; r + cols <= v.size(); r += cols) {
    const WallHistoryRow row = WallHistoryRow::read(&v[r]);
    const std::size_t i = maps.engine_index(row.i);
    if (i >= p.position.size()) continue;  // not in the film, or not held here
    (row.side == 0 ? p.wall_history_lower[i] : p.wall_history_upper[i]) = row.history;
    (row.side == 0 ? p.wall_force_lower[i] : p.wall_force_upper[i]) = row.normal_force;
  }
}

void BridgeSet::prepare(const SinterBridgeParams& params, std::size_t n) {
  stiffness.resize(state.size());
  for (std::size_t b = 0; b < state.size(); ++b)
    stiffness[b] = bridge_stiffness(params, state[b].bridge_radius, state[b].rest_length);
  build_incidence(n);
  force.assign(state.size(), Vec3::Zero());
  torque_i.assign(state.size(), Vec3::Zero());
  torque_j.assign(state.size(), Vec3::Zero());
}

void BridgeSet::build_incidence(std::size_t n) {
  // Incidence lists: bridges where a particle is first (own) or second (transposed), each in
  // bridge order.
  of_i_start.assign(n + 1, 0);
  of_j_start.assign(n + 1, 0);
  for (const auto& b : state) {
    ++of_i_start[b.i + 1];
    ++of_j_start[b.j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    of_i_start[i + 1] += of_i_start[i];
    of_j_start[i + 1] += of_j_start[i];
  }
  of_i.resize(state.size());
  of_j.resize(state.size());
  std::vector<std::uint32_t> fa(of_i_start.begin(), of_i_start.end() - 1),
      fb(of_j_start.begin(), of_j_start.end() - 1);
  for (std::size_t b = 0; b < state.size(); ++b) {
    of_i[fa[state[b].i]++] = static_cast<std::uint32_t>(b);
    of_j[fb[state[b].j]++] = static_cast<std::uint32_t>(b);
  }
}

namespace {
template <class V>
void shrink_if_far_larger(V& v) {
  if (v.capacity() > 2 * v.size() + 4096) v.shrink_to_fit();
}
}  // namespace

void BridgeSet::release_excess() {
  shrink_if_far_larger(state);
  shrink_if_far_larger(stiffness);
  shrink_if_far_larger(of_i_start);
  shrink_if_far_larger(of_j_start);
  shrink_if_far_larger(of_i);
  shrink_if_far_larger(of_j);
  shrink_if_far_larger(force);
  shrink_if_far_larger(torque_i);
  shrink_if_far_larger(torque_j);
}

double BridgeSet::energy(const std::vector<std::uint8_t>& owned) const {
  double e = 0;
  for (std::size_t b = 0; b < state.size() && b < stiffness.size(); ++b) {
    const auto& br = state[b];
    if (br.status != BridgeStatus::intact || !owned[static_cast<std::size_t>(br.i)]) continue;
    const auto& k = stiffness[b];
    e += 0.5 * (br.normal_force.squaredNorm() / k.normal + br.shear_force.squaredNorm() / k.shear +
                br.twist_moment.squaredNorm() / k.twist + br.bend_moment.squaredNorm() / k.bend);
  }
  return e;
}

}  // namespace filmdem::dem
