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
#include "filmdem/memory_limit.hpp"
#include "rank_message.hpp"

namespace filmdem::dem {

std::vector<double> ColumnDomain::sums_in_film_order(const std::vector<double>& terms,
                                                     int width) const {
  const auto w = static_cast<std::size_t>(width);
  std::vector<char> mine;
  Packer pk{mine};
  std::size_t t = 0;
  for (std::size_t i = 0; i < d_.n; ++i) {
    if (!d_.particles.owned[i]) continue;
    pk.put(static_cast<std::uint32_t>(d_.film_index(i)));
    for (std::size_t c = 0; c < w; ++c) pk.put(terms[t++]);
  }
  const auto all = comm_->gather(mine);
  std::vector<char> result(w * sizeof(double));
  if (comm_->root()) {
    std::vector<double> by_film(w * d_.film_size, 0.0);
    for (const auto& part : all) {
      Unpacker up{part};
      while (!up.done()) {
        const auto g = up.get<std::uint32_t>();
        for (std::size_t c = 0; c < w; ++c) by_film[w * g + c] = up.get<double>();
      }
    }
    std::vector<double> s(w, 0.0);
    for (std::size_t g = 0; g < d_.film_size; ++g)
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
  std::vector<int> owner(d_.n, me);  // of each held primary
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
  const bool bridges = (d_.scene.effects & effect::bridges) != 0 && !d_.bridges.state.empty();
  // The ghosts this rank's pairs and bridges read until the next build: only these need their
  // state every step (the others are refreshed at the build, before the neighbour search).
  std::vector<std::uint8_t> read(d_.n, 0);
  for (std::size_t i = 0; i < d_.n; ++i) {
    if (d_.particles.owned[i]) {
      for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k)
        if (!d_.particles.owned[d_.list.partner[k]]) {
          cross_pair_send_[owner[d_.list.partner[k]]].push_back(k);
          slots_sent[owner[d_.list.partner[k]]] += d_.list.slot[k] != NeighbourList::no_slot;
          read[d_.list.partner[k]] = 1;
        }
      if (!bridges) continue;
      for (std::uint32_t q = d_.bridges.of_i_start[i]; q < d_.bridges.of_i_start[i + 1]; ++q) {
        const SinterBridge& b = d_.bridges.state[d_.bridges.of_i[q]];
        const auto j = static_cast<std::size_t>(b.j);
        if (b.status != BridgeStatus::intact || d_.particles.owned[j]) continue;
        cross_bridge_send_[owner[j]].push_back(d_.bridges.of_i[q]);
        read[j] = 1;
      }
      // A bridge whose first primary is owned elsewhere adds only what that owner sends (a
      // bridge it no longer sends broke there: zero, not a value left from earlier).
      for (std::uint32_t q = d_.bridges.of_j_start[i]; q < d_.bridges.of_j_start[i + 1]; ++q)
        if (!d_.particles.owned[static_cast<std::size_t>(d_.bridges.state[d_.bridges.of_j[q]].i)]) {
          d_.bridges.force[d_.bridges.of_j[q]].setZero();
          d_.bridges.torque_j[d_.bridges.of_j[q]].setZero();
        }
    } else {
      auto& in = cross_pair_recv_[owner[i]];
      for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k) {
        in.push_back(k);
        slots_expected[owner[i]] += d_.list.slot[k] != NeighbourList::no_slot;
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
      pk.put(static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)));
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
      throw DataError("step " + std::to_string(d_.step) + ": internal error: rank " +
                      std::to_string(r) + " lists " + std::to_string(pairs) +
                      " pairs with primaries of rank " + std::to_string(me) + ", which lists " +
                      std::to_string(cross_pair_recv_[r].size()));
    const auto nb = up.get<std::uint32_t>();
    for (std::uint32_t q = 0; q < nb; ++q)
      cross_bridge_recv_[r].push_back(
          static_cast<std::uint32_t>(d_.maps.bridge_engine_index(up.get<std::uint32_t>())));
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
      *p++ = d_.list.pair_force[k];
      if (d_.list.slot[k] != NeighbourList::no_slot) *p++ = d_.list.torque_on_j[d_.list.slot[k]];
    }
    for (std::uint32_t b : cross_bridge_send_[r]) {
      *p++ = d_.bridges.force[b];
      *p++ = d_.bridges.torque_j[b];
    }
  }
  comm_->exchange_known(cross_out_, cross_in_);
  for (int r = 0; r < P; ++r) {
    const Vec3* p = reinterpret_cast<const Vec3*>(cross_in_[r].data());
    for (std::uint32_t k : cross_pair_recv_[r]) {
      d_.list.pair_force[k] = *p++;
      if (d_.list.slot[k] != NeighbourList::no_slot) d_.list.torque_on_j[d_.list.slot[k]] = *p++;
    }
    for (std::uint32_t b : cross_bridge_recv_[r]) {
      d_.bridges.force[b] = *p++;
      d_.bridges.torque_j[b] = *p++;
    }
  }
}

void ColumnDomain::gather_to_root(bool full) {
  // Every rank sends blocks of a few MB, each of segments [kind][count][items]. With `full`: its
  // contact history rows, then its bridges (of its owned primaries), then its owned primaries'
  // state and per-step outputs; else its owned primaries' positions and velocities (a frame).
  // Rank 0 takes them rank by rank into its output store, in film order: no rank builds its
  // whole message.
  enum Kind : std::uint8_t { contact_rows, bridges, primaries, done };
  constexpr std::size_t block_bytes = std::size_t{1} << 20;
  const unsigned gathered =
      ParticleStore::bit(ParticleRole::state) | ParticleStore::bit(ParticleRole::output);
  std::vector<double> rows;
  if (full) rows = d_.contact_rows();
  int kind = full ? contact_rows : primaries;
  std::size_t next_row = 0, next_bridge = 0, next_detached = 0, next_primary = 0;
  auto next_block = [&](std::vector<char>& block) {
    block.clear();
    // A block ends at the first item past block_bytes: room for that, not the doubling of a
    // growing vector (twice the block on every rank).
    block.reserve(block_bytes + 4096);
    Packer pk{block};
    while (kind != done && block.size() < block_bytes) {
      pk.put(static_cast<std::uint8_t>(kind));
      const std::size_t count_at = block.size();
      std::uint32_t count = 0;
      pk.put(count);
      if (kind == contact_rows) {
        for (; next_row < rows.size() && block.size() < block_bytes; ++next_row, ++count)
          pk.put(rows[next_row]);
        if (next_row == rows.size()) kind = bridges;
      } else if (kind == bridges) {
        for (; next_bridge < d_.bridges.state.size() && block.size() < block_bytes; ++next_bridge)
          if (d_.particles.owned[static_cast<std::size_t>(d_.bridges.state[next_bridge].i)]) {
            pk.put(FilmBridge{static_cast<std::uint32_t>(d_.maps.bridge_film_index(next_bridge)),
                              d_.bridge_in_film_indices(next_bridge)});
            ++count;
          }
        if (next_bridge == d_.bridges.state.size())
          for (; next_detached < d_.bridges.detached.size() && block.size() < block_bytes;
               ++next_detached, ++count)
            pk.put(d_.bridges.detached[next_detached]);
        if (next_bridge == d_.bridges.state.size() && next_detached == d_.bridges.detached.size())
          kind = primaries;
      } else {
        for (; next_primary < d_.n && block.size() < block_bytes; ++next_primary) {
          const std::size_t i = next_primary;
          if (!d_.particles.owned[i]) continue;
          ++count;
          pk.put(static_cast<std::uint32_t>(d_.film_index(i)));
          if (full) {
            d_.particles.pack(i, gathered, [&](const auto& v) { pk.put(v); });
          } else {
            pk.put(d_.particles.position[i]);
            pk.put(d_.particles.velocity[i]);
          }
        }
        if (next_primary == d_.n) kind = done;
      }
      std::memcpy(block.data() + count_at, &count, sizeof count);
    }
    return !block.empty();
  };
  ParticleStore& out = gathered_;
  std::vector<double> all_rows;
  if (comm_->root()) {
    if (out.position.size() != d_.film_size)
      out.size_roles(d_.film_size, (d_.scene.effects & effect::walls) != 0, gathered);
    if (full) {
      if (d_.scene.effects & effect::bridges)
        gathered_bridges_.assign(d_.film_bridges, SinterBridge{});
      else
        gathered_bridges_ = inert_bridges_;
    }
  }
  comm_->gather_blocks(next_block, [&](int, const std::vector<char>& block) {
    Unpacker up{block};
    while (!up.done()) {
      const auto segment = up.get<std::uint8_t>();
      const auto count = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < count; ++k) {
        if (segment == contact_rows) {
          all_rows.push_back(up.get<double>());
        } else if (segment == bridges) {
          const auto x = up.get<FilmBridge>();
          gathered_bridges_.at(x.id) = x.bridge;
        } else {
          const auto g = up.get<std::uint32_t>();
          if (full) {
            out.unpack(g, gathered, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
          } else {
            out.position[g] = up.get<Vec3>();
            out.velocity[g] = up.get<Vec3>();
          }
        }
      }
    }
  });
  rows = std::move(all_rows);
  if (!full || !comm_->root()) return;
  // Contact rows sorted by (i, j), as one process writes them.
  const std::size_t cols = d_.list.row_columns();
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
  for (std::size_t i = 0; i < d_.n; ++i) {
    owned += d_.particles.owned[i];
    ghosts += d_.particles.local[i] && !d_.particles.owned[i];
  }
  for (const auto& b : d_.bridges.state)
    if (b.status == BridgeStatus::intact && d_.particles.owned[static_cast<std::size_t>(b.i)] &&
        !d_.particles.owned[static_cast<std::size_t>(b.j)])
      cross_bridges += 1;
  double pairs = 0, bridges = 0;  // computed here
  for (std::size_t i = 0; i < d_.n; ++i)
    if (d_.particles.owned[i]) {
      pairs += d_.list.start[i + 1] - d_.list.start[i];
      for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k)
        cross_pairs += !d_.particles.owned[d_.list.partner[k]];
    }
  for (const auto& b : d_.bridges.state)
    bridges +=
        b.status == BridgeStatus::intact && d_.particles.owned[static_cast<std::size_t>(b.i)];
  const double steps = static_cast<double>(std::max(1L, d_.step - d_.steps_at_start));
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
                    bridge_range = range(bridges), held_range = range(owned + ghosts),
                    resident_range = range(resident_memory() / 1e6),
                    peak_range = range(peak_resident_memory() / 1e6);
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
    << "redistribution, " << v[7] / P << " s waiting for other ranks; per rank " << held_range
    << " primaries held, resident memory " << resident_range << " MB (peak " << peak_range
    << " MB)";
  return o.str();
}

}  // namespace filmdem::dem
