// The engine's part of a distributed run: ownership, migration with history, ghosts, the
// cross-rank forces, load balance. Only the Communicator interface is used here: the serial build
// compiles this file too and never calls it (comm_ is null).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"
#include "rank_message.hpp"

namespace filmdem::dem {

double Engine::particle_work(std::size_t i) const {
  // Pairs and bridges evaluated (4 each: on the development machine a pair and a bridge cost
  // about the same, 4 times a term of the sums), pairs and bridges summed, integration.
  if (list_.start.size() != n_ + 1 || list_.transposed_start.size() != n_ + 1) return 1.0;
  double w = 4.0 * (list_.start[i + 1] - list_.start[i]) +
             (list_.transposed_start[i + 1] - list_.transposed_start[i]) + 8.0;
  if (bridges_of_i_start_.size() == n_ + 1 && (scene_.effects & effect::bridges))
    w += 4.0 * (bridges_of_i_start_[i + 1] - bridges_of_i_start_[i]) +
         (bridges_of_j_start_[i + 1] - bridges_of_j_start_[i]);
  return w;
}

void Engine::rebalance(double weight) {
  // Each primary weighs its list work times its rank's weight (what a unit of work costs there
  // relative to the others; 1 by work): by time the new columns take equal time, not equal pairs.
  std::vector<double> hx(decomp_.x_bins(), 0.0);
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i])
      hx[decomp_.x_bin(particles_.position[i].x())] += weight * particle_work(i);
  comm_->sum(hx);
  decomp_.balance_x(hx);
  const auto yb = static_cast<std::size_t>(decomp_.y_bins());
  std::vector<double> hy(static_cast<std::size_t>(decomp_.px()) * yb, 0.0);
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i])
      hy[decomp_.slab(particles_.position[i].x()) * yb +
         decomp_.y_bin(particles_.position[i].y())] += weight * particle_work(i);
  comm_->sum(hy);
  decomp_.balance_y(hy);
}

void Engine::redistribute() {
  const auto started = std::chrono::steady_clock::now();
  const int P = comm_->size(), me = comm_->rank();
  // Load balance. A rank's load is its list work (per step, the lists of the interval now
  // ending) times its weight (correct_rank_weights): by work alone (the default) every weight is
  // 1; by time the weights follow the ranks' measured compute time over windows of at least a
  // fifth of a second, so that the parts of the work the list count leaves out (the ghosts'
  // rows, the exchange) and a slower node or core are balanced too.
  {
    const double clock =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    const double waited = comm_->seconds_waiting();
    double work = 0;
    for (std::size_t i = 0; i < n_; ++i)
      if (particles_.owned[i]) work += particle_work(i);
    const bool first = redistributions_ == 0;
    if (!first) window_busy_ += (clock - clock_at_build_) - (waited - wait_at_build_);
    clock_at_build_ = clock;
    wait_at_build_ = waited;
    std::vector<double> v(2 * static_cast<std::size_t>(P), 0.0);
    v[me] = work;
    v[P + me] = window_busy_;
    comm_->sum(v);  // the same numbers on every rank: the same decisions
    weight_.resize(static_cast<std::size_t>(P), 1.0);
    if (rebalance_by_time_ && *std::max_element(v.begin() + P, v.end()) >= 0.2) {
      correct_rank_weights(weight_, std::vector<double>(v.begin() + P, v.end()));
      window_busy_ = 0;
    }
    double total = 0, top = 0;
    for (int r = 0; r < P; ++r) {
      total += v[r] * weight_[r];
      top = std::max(top, v[r] * weight_[r]);
    }
    const double imbalance = total > 0 ? top * P / total : 1.0;
    if (!first) {  // the first build only balances the initial columns
      imbalance_sum_ += imbalance;
      imbalance_max_ = std::max(imbalance_max_, imbalance);
    }
    if (first || imbalance > rebalance_threshold_) {
      rebalance(weight_[me]);
      if (!first) ++rebalances_;
    }
    ++redistributions_;
  }
  // Migration: a primary whose centre left the column goes to its new owner with its velocities,
  // wall history, and the history of the contacts and bridges it is the first primary of (this
  // rank computed those; the others, their first primary's owner computes and keeps).
  std::vector<std::vector<char>> out(P), in;
  // A primary's state goes with it; its per-step outputs are recomputed by the new owner.
  const unsigned migrated = ParticleStore::bit(ParticleRole::state);
  const bool bridges = (scene_.effects & effect::bridges) != 0 && !bridges_.empty();
  auto put_bridge = [&](Packer& pk, std::uint32_t b) {
    pk.put(static_cast<std::uint32_t>(bridge_film_index(b)));
    pk.put(bridge_in_film_indices(b));
  };
  for (std::size_t i = 0; i < n_; ++i) {
    if (!particles_.owned[i]) continue;
    const int r = decomp_.owner(particles_.position[i]);
    if (r == me) continue;
    particles_.owned[i] = 0;
    ++migrated_;
    Packer pk{out[r]};
    pk.put(static_cast<std::uint32_t>(film_index(i)));
    particles_.pack(i, migrated, [&](const auto& v) { pk.put(v); });
    std::vector<double> rows;
    if (list_.start.size() == n_ + 1) {
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k)
        add_contact_row(rows, i, list_.partner[k], list_.slot[k]);
    }
    pk.put(static_cast<std::uint32_t>(rows.size()));
    for (double v : rows) pk.put(v);
    const std::uint32_t nb = bridges ? bridges_of_i_start_[i + 1] - bridges_of_i_start_[i] : 0;
    pk.put(nb);
    if (bridges)
      for (std::uint32_t q = bridges_of_i_start_[i]; q < bridges_of_i_start_[i + 1]; ++q)
        put_bridge(pk, bridges_of_i_[q]);
  }
  comm_->exchange(out, in);
  for (int r = 0; r < P; ++r) {
    Unpacker up{in[r]};
    while (!up.done()) {
      const std::size_t i = engine_index(up.get<std::uint32_t>());
      particles_.owned[i] = 1;
      particles_.unpack(i, migrated, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      const auto nrows = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nrows; ++k) pending_rows_.push_back(up.get<double>());
      const auto nb = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nb; ++k) {
        const auto g = up.get<std::uint32_t>();
        set_bridge_from_film_indices(g, up.get<SinterBridge>());
      }
    }
  }
  // Ghosts: every owned primary within the ghost width of another column is sent there.
  ghost_send_.assign(P, {});
  std::vector<int> ranks;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!particles_.owned[i]) continue;
    decomp_.ghost_ranks(particles_.position[i], me, ranks);
    for (int r : ranks) ghost_send_[r].push_back(static_cast<std::uint32_t>(film_index(i)));
  }
  for (int r = 0; r < P; ++r) {
    out[r].resize(ghost_send_[r].size() * sizeof(std::uint32_t));
    if (!ghost_send_[r].empty()) std::memcpy(out[r].data(), ghost_send_[r].data(), out[r].size());
  }
  comm_->exchange(out, in);
  ghost_recv_.assign(P, {});
  particles_.local = particles_.owned;
  for (int r = 0; r < P; ++r) {
    ghost_recv_[r].resize(in[r].size() / sizeof(std::uint32_t));
    if (!in[r].empty()) std::memcpy(ghost_recv_[r].data(), in[r].data(), in[r].size());
    for (std::uint32_t g : ghost_recv_[r]) particles_.local[engine_index(g)] = 1;
  }
  local_count_ =
      static_cast<std::size_t>(std::count(particles_.local.begin(), particles_.local.end(), 1));
  // The held primaries first, each group in film order.
  {
    std::vector<std::uint8_t> held(n_);
    for (std::size_t k = 0; k < n_; ++k) held[film_index(k)] = particles_.local[k];
    std::vector<std::uint32_t> order;
    order.reserve(n_);
    for (std::size_t g = 0; g < n_; ++g)
      if (held[g]) order.push_back(static_cast<std::uint32_t>(g));
    for (std::size_t g = 0; g < n_; ++g)
      if (!held[g]) order.push_back(static_cast<std::uint32_t>(g));
    if (order != perm_) permute_particles(order);
  }
  for (int r = 0; r < P; ++r) {
    for (auto& g : ghost_send_[r]) g = static_cast<std::uint32_t>(engine_index(g));
    for (auto& g : ghost_recv_[r]) g = static_cast<std::uint32_t>(engine_index(g));
  }
  exchange_ghosts(ghost_send_, ghost_recv_);
  redistribute_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (rigid_) {
    local_bodies_.clear();
    for (std::size_t b = 0; b < bodies_.size(); ++b)
      for (std::uint32_t q = bodies_.member_start[b]; q < bodies_.member_start[b + 1]; ++q)
        if (particles_.local[bodies_.member[q]]) {
          local_bodies_.push_back(static_cast<std::uint32_t>(b));
          break;
        }
  }
}

std::vector<double> Engine::sums_in_film_order(const std::vector<double>& terms, int width) const {
  const auto w = static_cast<std::size_t>(width);
  std::vector<char> mine;
  Packer pk{mine};
  std::size_t t = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!particles_.owned[i]) continue;
    pk.put(static_cast<std::uint32_t>(film_index(i)));
    for (std::size_t c = 0; c < w; ++c) pk.put(terms[t++]);
  }
  const auto all = comm_->gather(mine);
  std::vector<char> result(w * sizeof(double));
  if (comm_->root()) {
    std::vector<double> by_film(w * n_, 0.0);
    for (const auto& part : all) {
      Unpacker up{part};
      while (!up.done()) {
        const auto g = up.get<std::uint32_t>();
        for (std::size_t c = 0; c < w; ++c) by_film[w * g + c] = up.get<double>();
      }
    }
    std::vector<double> s(w, 0.0);
    for (std::size_t g = 0; g < n_; ++g)
      for (std::size_t c = 0; c < w; ++c) s[c] += by_film[w * g + c];
    std::memcpy(result.data(), s.data(), result.size());
  }
  comm_->broadcast(result);
  std::vector<double> s(w);
  std::memcpy(s.data(), result.data(), result.size());
  return s;
}

void Engine::permute_particles(const std::vector<std::uint32_t>& order) {
  // order[k]: film index of the particle that goes to engine index k.
  auto& from = reorder_.from;  // engine index now -> new, and back
  auto& to = reorder_.to;
  from.resize(n_);
  to.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) {
    from[k] = static_cast<std::uint32_t>(engine_index(order[k]));
    to[from[k]] = static_cast<std::uint32_t>(k);
  }
  particles_.permute(from);
  if (!bridges_of_i_start_.empty()) {
    // Bridges of held primaries first, each group in film order (the per-primary bridge sums
    // keep their order), for the same reason as the primaries. The bridge array is large (200
    // bytes a bridge): it is read once in its own order and gathered once into a kept buffer.
    const std::size_t nb = bridges_.size();
    if (bperm_.empty()) {
      bperm_.resize(nb);
      binv_.resize(nb);
      for (std::size_t b = 0; b < nb; ++b) bperm_[b] = binv_[b] = static_cast<std::uint32_t>(b);
    }
    std::vector<std::uint8_t> held(nb);  // per film bridge index
    for (std::size_t k = 0; k < nb; ++k) {
      SinterBridge& b = bridges_[k];
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
      held[bperm_[k]] = particles_.local[static_cast<std::size_t>(b.i)];
    }
    std::vector<std::uint32_t> border;  // film bridge index at each new place
    border.reserve(nb);
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t g = 0; g < nb; ++g)
        if ((held[g] != 0) == (pass == 0)) border.push_back(static_cast<std::uint32_t>(g));
    if (border != bperm_) {
      auto& moved = reorder_.bridge;
      moved.resize(nb);
      for (std::size_t k = 0; k < nb; ++k) moved[k] = bridges_[binv_[border[k]]];
      bridges_.swap(moved);
      if (bridge_k_.size() == nb) {
        auto& k_moved = reorder_.stiffness;
        k_moved.resize(nb);
        for (std::size_t k = 0; k < nb; ++k) k_moved[k] = bridge_k_[binv_[border[k]]];
        bridge_k_.swap(k_moved);
      }
      bperm_ = std::move(border);
      for (std::size_t k = 0; k < nb; ++k) binv_[bperm_[k]] = static_cast<std::uint32_t>(k);
    }
    build_bridge_incidence();
  } else {
    for (auto& b : bridges_) {
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
    }
  }
  if (rigid_) {  // the bodies' per-primary index, kept by the bodies (rigid_body.hpp)
    auto& body_of = reorder_.body_of;
    body_of.resize(n_);
    for (std::size_t k = 0; k < n_; ++k) body_of[k] = bodies_.body_of[from[k]];
    bodies_.body_of.swap(body_of);
    for (auto& m : bodies_.member) m = to[m];
  }
  // The last list in the new indices (rows of primaries still held, entries still held: both
  // stay in film order, so the rows stay sorted), for the history carried over at this build.
  if (list_.start.size() == n_ + 1) {
    std::vector<std::uint32_t> start(n_ + 1, 0), nl, slot;
    nl.reserve(list_.partner.size());
    slot.reserve(list_.partner.size());
    for (std::size_t k = 0; k < n_; ++k) {
      const std::uint32_t i = from[k];
      if (particles_.local[k])
        for (std::uint32_t e = list_.start[i]; e < list_.start[i + 1]; ++e)
          if (particles_.local[to[list_.partner[e]]]) {
            nl.push_back(to[list_.partner[e]]);
            slot.push_back(list_.slot[e]);
          }
      start[k + 1] = static_cast<std::uint32_t>(nl.size());
    }
    list_.start = std::move(start);
    list_.partner = std::move(nl);
    list_.slot = std::move(slot);
    list_.transposed_start.assign(n_ + 1, 0);  // rebuilt at the build that follows
    list_.transposed.clear();
  }
  perm_ = order;
  inv_.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) inv_[perm_[k]] = static_cast<std::uint32_t>(k);
}

void Engine::exchange_ghosts(const std::vector<std::vector<std::uint32_t>>& send,
                             const std::vector<std::vector<std::uint32_t>>& recv) {
  const int P = comm_->size();
  constexpr std::size_t bytes = 9 * sizeof(double);
  ghost_out_.resize(P);
  ghost_in_.resize(P);
  for (int r = 0; r < P; ++r) {
    ghost_out_[r].resize(send[r].size() * bytes);
    ghost_in_[r].resize(recv[r].size() * bytes);
    double* p = reinterpret_cast<double*>(ghost_out_[r].data());
    for (std::uint32_t i : send[r]) {
      for (int k = 0; k < 3; ++k) {
        p[k] = particles_.position[i][k];
        p[3 + k] = particles_.velocity[i][k];
        p[6 + k] = particles_.angular_velocity[i][k];
      }
      p += 9;
    }
  }
  comm_->exchange_known(ghost_out_, ghost_in_);
  for (int r = 0; r < P; ++r) {
    const double* p = reinterpret_cast<const double*>(ghost_in_[r].data());
    for (std::uint32_t i : recv[r]) {
      particles_.position[i] = Vec3(p[0], p[1], p[2]);
      particles_.velocity[i] = Vec3(p[3], p[4], p[5]);
      particles_.angular_velocity[i] = Vec3(p[6], p[7], p[8]);
      p += 9;
    }
  }
}

void Engine::setup_cross_forces() {
  const int P = comm_->size(), me = comm_->rank();
  std::vector<int> owner(local_count_, me);  // of each held primary (held ones come first)
  for (int r = 0; r < P; ++r)
    for (std::uint32_t i : ghost_recv_[r]) owner[i] = r;
  cross_pair_send_.assign(P, {});
  cross_pair_recv_.assign(P, {});
  cross_bridge_send_.assign(P, {});
  cross_bridge_recv_.assign(P, {});
  // Pairs: the owner of row i sends the entries whose j is a ghost; the rank holding row i as a
  // ghost receives its whole row (ghost-ghost pairs are not listed). Both walk the rows in film
  // order and each row in film order of j, so the two sequences match entry by entry.
  std::vector<std::uint32_t> slots_sent(P, 0), slots_expected(P, 0);
  const bool bridges = (scene_.effects & effect::bridges) != 0 && !bridges_.empty();
  // The ghosts this rank's pairs and bridges read until the next build: only these need their
  // state every step (the others are refreshed at the build, before the neighbour search).
  std::vector<std::uint8_t> read(local_count_, 0);
  for (std::size_t i = 0; i < local_count_; ++i) {
    if (particles_.owned[i]) {
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k)
        if (!particles_.owned[list_.partner[k]]) {
          cross_pair_send_[owner[list_.partner[k]]].push_back(k);
          slots_sent[owner[list_.partner[k]]] += list_.slot[k] != no_slot;
          read[list_.partner[k]] = 1;
        }
      if (!bridges) continue;
      for (std::uint32_t q = bridges_of_i_start_[i]; q < bridges_of_i_start_[i + 1]; ++q) {
        const SinterBridge& b = bridges_[bridges_of_i_[q]];
        const auto j = static_cast<std::size_t>(b.j);
        if (b.status != BridgeStatus::intact || particles_.owned[j]) continue;
        // Its partner must be held here: it is, unless the bridge outgrew the ghost layer.
        if (!particles_.local[j])
          throw DataError("step " + std::to_string(step_) + ": the bridge between particles " +
                          std::to_string(film_index(i)) + " and " + std::to_string(film_index(j)) +
                          " is longer than the ghost layer (" +
                          std::to_string(decomp_.ghost_width() * 1e9) +
                          " nm; on several ranks a bridge may reach 1.25 times the longest rest "
                          "length plus the skin)");
        cross_bridge_send_[owner[j]].push_back(bridges_of_i_[q]);
        read[j] = 1;
      }
      // A bridge whose first primary is owned elsewhere adds only what that owner sends (a
      // bridge it no longer sends broke there: zero, not a value left from earlier).
      for (std::uint32_t q = bridges_of_j_start_[i]; q < bridges_of_j_start_[i + 1]; ++q)
        if (!particles_.owned[static_cast<std::size_t>(bridges_[bridges_of_j_[q]].i)]) {
          bridge_force_[bridges_of_j_[q]].setZero();
          bridge_torque_j_[bridges_of_j_[q]].setZero();
        }
    } else {
      auto& in = cross_pair_recv_[owner[i]];
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k) {
        in.push_back(k);
        slots_expected[owner[i]] += list_.slot[k] != no_slot;
      }
    }
  }
  // The sender names its bridges (the receiver cannot tell which broke) and the ghosts it reads
  // (by place in the build's ghost list, which both sides hold in the same order); the pair
  // counts check that both sides found the same pairs.
  ghost_step_send_.assign(P, {});
  ghost_step_recv_.assign(P, {});
  std::vector<std::vector<char>> out(P), in;
  for (int r = 0; r < P; ++r) {
    if (r == me) continue;
    Packer pk{out[r]};
    pk.put(static_cast<std::uint32_t>(cross_pair_send_[r].size()));
    pk.put(slots_sent[r]);
    pk.put(static_cast<std::uint32_t>(cross_bridge_send_[r].size()));
    for (std::uint32_t b : cross_bridge_send_[r])
      pk.put(static_cast<std::uint32_t>(bridge_film_index(b)));
    for (std::size_t e = 0; e < ghost_recv_[r].size(); ++e)
      if (read[ghost_recv_[r][e]]) {
        pk.put(static_cast<std::uint32_t>(e));
        ghost_step_recv_[r].push_back(ghost_recv_[r][e]);
      }
  }
  comm_->exchange(out, in);
  for (int r = 0; r < P; ++r) {
    if (r == me) continue;
    Unpacker up{in[r]};
    const auto pairs = up.get<std::uint32_t>(), slots = up.get<std::uint32_t>();
    if (pairs != cross_pair_recv_[r].size() || slots != slots_expected[r])
      throw DataError("step " + std::to_string(step_) + ": internal error: rank " +
                      std::to_string(r) + " lists " + std::to_string(pairs) +
                      " pairs with primaries of rank " + std::to_string(me) + ", which lists " +
                      std::to_string(cross_pair_recv_[r].size()));
    const auto nb = up.get<std::uint32_t>();
    for (std::uint32_t q = 0; q < nb; ++q)
      cross_bridge_recv_[r].push_back(
          static_cast<std::uint32_t>(bridge_engine_index(up.get<std::uint32_t>())));
    while (!up.done()) ghost_step_send_[r].push_back(ghost_send_[r].at(up.get<std::uint32_t>()));
  }
  auto bytes = [&](const std::vector<std::uint32_t>& pairs, std::uint32_t slots,
                   const std::vector<std::uint32_t>& bridge_list) {
    return sizeof(Vec3) * (pairs.size() + slots + 2 * bridge_list.size());
  };
  cross_out_.resize(P);
  cross_in_.resize(P);
  for (int r = 0; r < P; ++r) {
    cross_out_[r].resize(bytes(cross_pair_send_[r], slots_sent[r], cross_bridge_send_[r]));
    cross_in_[r].resize(bytes(cross_pair_recv_[r], slots_expected[r], cross_bridge_recv_[r]));
  }
}

void Engine::exchange_cross_forces() {
  // Per pair its force on the first primary (the second gets minus it) and, for a contact slot,
  // the torque on the second; per bridge the force and the torque on j.
  const int P = comm_->size();
  for (int r = 0; r < P; ++r) {
    Vec3* p = reinterpret_cast<Vec3*>(cross_out_[r].data());
    for (std::uint32_t k : cross_pair_send_[r]) {
      *p++ = list_.pair_force[k];
      if (list_.slot[k] != no_slot) *p++ = list_.torque_on_j[list_.slot[k]];
    }
    for (std::uint32_t b : cross_bridge_send_[r]) {
      *p++ = bridge_force_[b];
      *p++ = bridge_torque_j_[b];
    }
  }
  comm_->exchange_known(cross_out_, cross_in_);
  for (int r = 0; r < P; ++r) {
    const Vec3* p = reinterpret_cast<const Vec3*>(cross_in_[r].data());
    for (std::uint32_t k : cross_pair_recv_[r]) {
      list_.pair_force[k] = *p++;
      if (list_.slot[k] != no_slot) list_.torque_on_j[list_.slot[k]] = *p++;
    }
    for (std::uint32_t b : cross_bridge_recv_[r]) {
      bridge_force_[b] = *p++;
      bridge_torque_j_[b] = *p++;
    }
  }
}

}  // namespace filmdem::dem
