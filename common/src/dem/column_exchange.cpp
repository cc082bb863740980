// A distributed run's cross-rank forces, its sums in film order, the gather of its state on rank
// 0, and its report (column_domain.hpp).
#include <algorithm>
#include <cstring>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "column_domain.hpp"
#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"
#include "rank_message.hpp"

namespace filmdem::dem {

std::vector<double> ColumnDomain::sums_in_film_order(const std::vector<double>& terms,
                                                     int width) const {
  const auto w = static_cast<std::size_t>(width);
  std::vector<char> mine;
  Packer pk{mine};
  std::size_t t = 0;
  for (std::size_t i = 0; i < e_.n_; ++i) {
    if (!e_.particles_.owned[i]) continue;
    pk.put(static_cast<std::uint32_t>(e_.film_index(i)));
    for (std::size_t c = 0; c < w; ++c) pk.put(terms[t++]);
  }
  const auto all = comm_->gather(mine);
  std::vector<char> result(w * sizeof(double));
  if (comm_->root()) {
    std::vector<double> by_film(w * e_.n_, 0.0);
    for (const auto& part : all) {
      Unpacker up{part};
      while (!up.done()) {
        const auto g = up.get<std::uint32_t>();
        for (std::size_t c = 0; c < w; ++c) by_film[w * g + c] = up.get<double>();
      }
    }
    std::vector<double> s(w, 0.0);
    for (std::size_t g = 0; g < e_.n_; ++g)
      for (std::size_t c = 0; c < w; ++c) s[c] += by_film[w * g + c];
    std::memcpy(result.data(), s.data(), result.size());
  }
  comm_->broadcast(result);
  std::vector<double> s(w);
  std::memcpy(s.data(), result.data(), result.size());
  return s;
}

void ColumnDomain::setup_cross_forces() {
  const int P = comm_->size(), me = comm_->rank();
  std::vector<int> owner(e_.local_count_, me);  // of each held primary (held ones come first)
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
  const bool bridges = (e_.scene_.effects & effect::bridges) != 0 && !e_.bridges_.empty();
  // The ghosts this rank's pairs and bridges read until the next build: only these need their
  // state every step (the others are refreshed at the build, before the neighbour search).
  std::vector<std::uint8_t> read(e_.local_count_, 0);
  for (std::size_t i = 0; i < e_.local_count_; ++i) {
    if (e_.particles_.owned[i]) {
      for (std::uint32_t k = e_.list_.start[i]; k < e_.list_.start[i + 1]; ++k)
        if (!e_.particles_.owned[e_.list_.partner[k]]) {
          cross_pair_send_[owner[e_.list_.partner[k]]].push_back(k);
          slots_sent[owner[e_.list_.partner[k]]] += e_.list_.slot[k] != NeighbourList::no_slot;
          read[e_.list_.partner[k]] = 1;
        }
      if (!bridges) continue;
      for (std::uint32_t q = e_.bridges_of_i_start_[i]; q < e_.bridges_of_i_start_[i + 1]; ++q) {
        const SinterBridge& b = e_.bridges_[e_.bridges_of_i_[q]];
        const auto j = static_cast<std::size_t>(b.j);
        if (b.status != BridgeStatus::intact || e_.particles_.owned[j]) continue;
        // Its partner must be held here: it is, unless the bridge outgrew the ghost layer.
        if (!e_.particles_.local[j])
          throw DataError("step " + std::to_string(e_.step_) + ": the bridge between particles " +
                          std::to_string(e_.film_index(i)) + " and " +
                          std::to_string(e_.film_index(j)) + " is longer than the ghost layer (" +
                          std::to_string(decomp_.ghost_width() * 1e9) +
                          " nm; on several ranks a bridge may reach 1.25 times the longest rest "
                          "length plus the skin)");
        cross_bridge_send_[owner[j]].push_back(e_.bridges_of_i_[q]);
        read[j] = 1;
      }
      // A bridge whose first primary is owned elsewhere adds only what that owner sends (a
      // bridge it no longer sends broke there: zero, not a value left from earlier).
      for (std::uint32_t q = e_.bridges_of_j_start_[i]; q < e_.bridges_of_j_start_[i + 1]; ++q)
        if (!e_.particles_.owned[static_cast<std::size_t>(e_.bridges_[e_.bridges_of_j_[q]].i)]) {
          e_.bridge_force_[e_.bridges_of_j_[q]].setZero();
          e_.bridge_torque_j_[e_.bridges_of_j_[q]].setZero();
        }
    } else {
      auto& in = cross_pair_recv_[owner[i]];
      for (std::uint32_t k = e_.list_.start[i]; k < e_.list_.start[i + 1]; ++k) {
        in.push_back(k);
        slots_expected[owner[i]] += e_.list_.slot[k] != NeighbourList::no_slot;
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
      pk.put(static_cast<std::uint32_t>(e_.bridge_film_index(b)));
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
      throw DataError("step " + std::to_string(e_.step_) + ": internal error: rank " +
                      std::to_string(r) + " lists " + std::to_string(pairs) +
                      " pairs with primaries of rank " + std::to_string(me) + ", which lists " +
                      std::to_string(cross_pair_recv_[r].size()));
    const auto nb = up.get<std::uint32_t>();
    for (std::uint32_t q = 0; q < nb; ++q)
      cross_bridge_recv_[r].push_back(
          static_cast<std::uint32_t>(e_.bridge_engine_index(up.get<std::uint32_t>())));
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

void ColumnDomain::exchange_forces() {
  // Per pair its force on the first primary (the second gets minus it) and, for a contact slot,
  // the torque on the second; per bridge the force and the torque on j.
  const int P = comm_->size();
  for (int r = 0; r < P; ++r) {
    Vec3* p = reinterpret_cast<Vec3*>(cross_out_[r].data());
    for (std::uint32_t k : cross_pair_send_[r]) {
      *p++ = e_.list_.pair_force[k];
      if (e_.list_.slot[k] != NeighbourList::no_slot) *p++ = e_.list_.torque_on_j[e_.list_.slot[k]];
    }
    for (std::uint32_t b : cross_bridge_send_[r]) {
      *p++ = e_.bridge_force_[b];
      *p++ = e_.bridge_torque_j_[b];
    }
  }
  comm_->exchange_known(cross_out_, cross_in_);
  for (int r = 0; r < P; ++r) {
    const Vec3* p = reinterpret_cast<const Vec3*>(cross_in_[r].data());
    for (std::uint32_t k : cross_pair_recv_[r]) {
      e_.list_.pair_force[k] = *p++;
      if (e_.list_.slot[k] != NeighbourList::no_slot) e_.list_.torque_on_j[e_.list_.slot[k]] = *p++;
    }
    for (std::uint32_t b : cross_bridge_recv_[r]) {
      e_.bridge_force_[b] = *p++;
      e_.bridge_torque_j_[b] = *p++;
    }
  }
}

void ColumnDomain::gather_to_root(bool full) {
  // Message: [contact rows][bridges] (full only), then the owned primaries: their positions and
  // velocities (a frame), or (full) their state and per-step outputs.
  std::vector<char> mine;
  Packer pk{mine};
  const unsigned gathered =
      ParticleStore::bit(ParticleRole::state) | ParticleStore::bit(ParticleRole::output);
  if (full) {
    const std::vector<double> rows = e_.contact_rows();
    pk.put(static_cast<std::uint64_t>(rows.size()));
    for (double v : rows) pk.put(v);
    std::uint32_t nb = 0;
    for (const auto& b : e_.bridges_) nb += e_.particles_.owned[static_cast<std::size_t>(b.i)];
    pk.put(nb);
    for (std::size_t b = 0; b < e_.bridges_.size(); ++b)
      if (e_.particles_.owned[static_cast<std::size_t>(e_.bridges_[b].i)]) {
        pk.put(static_cast<std::uint32_t>(e_.bridge_film_index(b)));
        pk.put(e_.bridge_in_film_indices(b));
      }
  }
  for (std::size_t i = 0; i < e_.n_; ++i) {
    if (!e_.particles_.owned[i]) continue;
    pk.put(static_cast<std::uint32_t>(e_.film_index(i)));
    if (full) {
      e_.particles_.pack(i, gathered, [&](const auto& v) { pk.put(v); });
    } else {
      pk.put(e_.particles_.position[i]);
      pk.put(e_.particles_.velocity[i]);
    }
  }
  const auto all = comm_->gather(mine);
  if (!comm_->root()) return;
  std::vector<double> rows;
  for (int r = 0; r < comm_->size(); ++r) {
    Unpacker up{all[r]};
    if (full) {
      const auto m = up.get<std::uint64_t>();
      for (std::uint64_t k = 0; k < m; ++k) rows.push_back(up.get<double>());
      if (r == 0) continue;  // rank 0's own state is in place
      const auto nb = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nb; ++k) {
        const auto g = up.get<std::uint32_t>();
        e_.set_bridge_from_film_indices(g, up.get<SinterBridge>());
      }
    } else if (r == 0) {
      continue;
    }
    while (!up.done()) {
      const std::size_t i = e_.engine_index(up.get<std::uint32_t>());
      if (full) {
        e_.particles_.unpack(i, gathered,
                             [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      } else {
        e_.particles_.position[i] = up.get<Vec3>();
        e_.particles_.velocity[i] = up.get<Vec3>();
      }
    }
  }
  if (!full) return;
  // Contact rows sorted by (i, j), as one process writes them.
  const std::size_t cols = e_.list_.row_columns();
  const std::size_t nrows = rows.size() / cols;
  std::vector<std::size_t> order(nrows);
  for (std::size_t k = 0; k < nrows; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::make_pair(rows[cols * a], rows[cols * a + 1]) <
           std::make_pair(rows[cols * b], rows[cols * b + 1]);
  });
  gathered_rows_.resize(rows.size());
  for (std::size_t k = 0; k < nrows; ++k)
    std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(cols * order[k]), cols,
                gathered_rows_.begin() + static_cast<std::ptrdiff_t>(cols * k));
}

std::string ColumnDomain::report() const {
  double ghosts = 0, owned = 0, cross_bridges = 0, cross_pairs = 0;
  for (std::size_t i = 0; i < e_.n_; ++i) {
    owned += e_.particles_.owned[i];
    ghosts += e_.particles_.local[i] && !e_.particles_.owned[i];
  }
  for (const auto& b : e_.bridges_)
    if (b.status == BridgeStatus::intact && e_.particles_.owned[static_cast<std::size_t>(b.i)] &&
        !e_.particles_.owned[static_cast<std::size_t>(b.j)])
      cross_bridges += 1;
  double pairs = 0, bridges = 0;  // computed here
  for (std::size_t i = 0; i < e_.n_; ++i)
    if (e_.particles_.owned[i]) {
      pairs += e_.list_.start[i + 1] - e_.list_.start[i];
      for (std::uint32_t k = e_.list_.start[i]; k < e_.list_.start[i + 1]; ++k)
        cross_pairs += !e_.particles_.owned[e_.list_.partner[k]];
    }
  for (const auto& b : e_.bridges_)
    bridges +=
        b.status == BridgeStatus::intact && e_.particles_.owned[static_cast<std::size_t>(b.i)];
  const double steps = static_cast<double>(std::max(1L, e_.step_ - e_.steps_at_start_));
  std::vector<double> v = {ghosts,
                           owned,
                           cross_bridges,
                           cross_pairs,
                           comm_->bytes_exchanged() / steps,
                           static_cast<double>(migrated_),
                           redistribute_seconds_,
                           comm_->seconds_waiting()};
  comm_->sum(v);
  auto range = [&](double x) {
    std::ostringstream r;
    r.precision(3);
    r << -comm_->max(-x) << "-" << comm_->max(x);
    return r.str();
  };
  const std::string owned_range = range(owned), pair_range = range(pairs),
                    bridge_range = range(bridges);
  const int P = comm_->size();
  std::ostringstream o;
  o.precision(3);
  o << P << " ranks (" << decomp_.px() << " x " << decomp_.py() << " columns, ghost layer "
    << decomp_.ghost_width() * 1e9 << " nm): per rank " << owned_range << " owned primaries, "
    << pair_range << " pairs and " << bridge_range << " bridges computed, " << v[0] / v[1]
    << " ghosts per owned, " << v[3] << " pairs and " << v[2] << " bridges across ranks, " << v[5]
    << " migrations, exchange " << v[4] / P / 1e3
    << " kB per step and rank; work imbalance (busiest / mean) "
    << (redistributions_ > 1 ? imbalance_sum_ / static_cast<double>(redistributions_ - 1) : 1.0)
    << " mean, " << std::max(1.0, imbalance_max_) << " max over " << redistributions_ - 1
    << " builds, " << rebalances_ << " rebalances (threshold " << rebalance_threshold_;
  if (rebalance_by_time_ && !weight_.empty())
    o << ", by time: rank weights " << *std::min_element(weight_.begin(), weight_.end()) << "-"
      << *std::max_element(weight_.begin(), weight_.end());
  o << "); per rank " << 1e3 * v[6] / P / static_cast<double>(std::max(1L, redistributions_))
    << " ms per build in "
    << "redistribution, " << v[7] / P << " s waiting for other ranks";
  return o.str();
}

}  // namespace filmdem::dem
