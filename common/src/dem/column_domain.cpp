// A distributed run's ownership, migration and ghost layer (column_domain.hpp); the cross-rank
// forces, the sums and the gather are in column_exchange.cpp. The serial build compiles this
// file too and never constructs it.
#include "column_domain.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "filmdem/dem/engine.hpp"
#include "filmdem/error.hpp"
#include "rank_message.hpp"

namespace filmdem::dem {

ColumnDomain::ColumnDomain(EngineData& data, Motion& motion, std::shared_ptr<Communicator> comm)
    : d_(data), motion_(motion), comm_(std::move(comm)) {
  // The ghost layer covers the list range of any owned primary and the longest bridge
  // (stretched by a quarter before it is reported), plus the motion until the next build.
  double rmax = 0, longest = 0;
  for (double r : d_.particles.contact_radius) rmax = std::max(rmax, r);
  if (d_.scene.effects & effect::bridges)
    for (const auto& b : d_.bridges.state) longest = std::max(longest, b.rest_length);
  const double width =
      std::max(2 * rmax + d_.list_cut_extra + d_.scene.skin, 1.25 * longest + d_.scene.skin);
  decomp_ = ColumnDecomposition(d_.film.box, comm_->size(), width);
  for (std::size_t i = 0; i < d_.n; ++i) {
    Vec3 p = d_.particles.position[i];
    d_.wrap(p);
    d_.particles.owned[i] = decomp_.owner(p) == comm_->rank();
  }
}

void ColumnDomain::before_build() {
  redistribute();
  balance_search_blocks(d_.balance_chunks());  // the held set changed
}

const std::uint8_t* ColumnDomain::searched() const {
  return d_.particles.local.data();
}

void ColumnDomain::balance_search_blocks(int blocks) {
  held_chunks_.make(d_.particles.local, blocks,
                    [this](std::size_t i) { return d_.particle_work(i); });
}

void ColumnDomain::after_build() {
  if (!pending_rows_.empty()) {  // the history of primaries that arrived from other ranks
    d_.apply_contact_rows(pending_rows_, d_.list.row_columns());
    pending_rows_.clear();
  }
  setup_cross_forces();
}

void ColumnDomain::refresh_ghosts() {
  // A rigid body's primaries are placed from its state, which every rank integrates.
  if (!motion_.places_held_primaries()) exchange_ghosts(ghost_step_send_, ghost_step_recv_);
}

void ColumnDomain::rebalance(double weight) {
  // Each primary weighs its list work times its rank's weight (what a unit of work costs there
  // relative to the others; 1 by work): by time the new columns take equal time, not equal pairs.
  std::vector<double> hx(decomp_.x_bins(), 0.0);
  for (std::size_t i = 0; i < d_.n; ++i)
    if (d_.particles.owned[i])
      hx[decomp_.x_bin(d_.particles.position[i].x())] += weight * d_.particle_work(i);
  comm_->sum(hx);
  decomp_.balance_x(hx);
  const auto yb = static_cast<std::size_t>(decomp_.y_bins());
  std::vector<double> hy(static_cast<std::size_t>(decomp_.px()) * yb, 0.0);
  for (std::size_t i = 0; i < d_.n; ++i)
    if (d_.particles.owned[i])
      hy[decomp_.slab(d_.particles.position[i].x()) * yb +
         decomp_.y_bin(d_.particles.position[i].y())] += weight * d_.particle_work(i);
  comm_->sum(hy);
  decomp_.balance_y(hy);
}

void ColumnDomain::redistribute() {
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
    for (std::size_t i = 0; i < d_.n; ++i)
      if (d_.particles.owned[i]) work += d_.particle_work(i);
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
  const bool bridges = (d_.scene.effects & effect::bridges) != 0 && !d_.bridges.state.empty();
  auto put_bridge = [&](Packer& pk, std::uint32_t b) {
    pk.put(static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)));
    pk.put(d_.bridge_in_film_indices(b));
  };
  for (std::size_t i = 0; i < d_.n; ++i) {
    if (!d_.particles.owned[i]) continue;
    const int r = decomp_.owner(d_.particles.position[i]);
    if (r == me) continue;
    d_.particles.owned[i] = 0;
    ++migrated_;
    Packer pk{out[r]};
    pk.put(static_cast<std::uint32_t>(d_.film_index(i)));
    d_.particles.pack(i, migrated, [&](const auto& v) { pk.put(v); });
    std::vector<double> rows;
    if (d_.list.start.size() == d_.n + 1) {
      for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k)
        d_.add_contact_row(rows, i, d_.list.partner[k], d_.list.slot[k]);
    }
    pk.put(static_cast<std::uint32_t>(rows.size()));
    for (double v : rows) pk.put(v);
    const std::uint32_t nb = bridges ? d_.bridges.of_i_start[i + 1] - d_.bridges.of_i_start[i] : 0;
    pk.put(nb);
    if (bridges)
      for (std::uint32_t q = d_.bridges.of_i_start[i]; q < d_.bridges.of_i_start[i + 1]; ++q)
        put_bridge(pk, d_.bridges.of_i[q]);
  }
  comm_->exchange(out, in);
  for (int r = 0; r < P; ++r) {
    Unpacker up{in[r]};
    while (!up.done()) {
      const std::size_t i = d_.engine_index(up.get<std::uint32_t>());
      d_.particles.owned[i] = 1;
      d_.particles.unpack(i, migrated, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      const auto nrows = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nrows; ++k) pending_rows_.push_back(up.get<double>());
      const auto nb = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nb; ++k) {
        const auto g = up.get<std::uint32_t>();
        d_.set_bridge_from_film_indices(g, up.get<SinterBridge>());
      }
    }
  }
  // Ghosts: every owned primary within the ghost width of another column is sent there.
  ghost_send_.assign(P, {});
  std::vector<int> ranks;
  for (std::size_t i = 0; i < d_.n; ++i) {
    if (!d_.particles.owned[i]) continue;
    decomp_.ghost_ranks(d_.particles.position[i], me, ranks);
    for (int r : ranks) ghost_send_[r].push_back(static_cast<std::uint32_t>(d_.film_index(i)));
  }
  for (int r = 0; r < P; ++r) {
    out[r].resize(ghost_send_[r].size() * sizeof(std::uint32_t));
    if (!ghost_send_[r].empty()) std::memcpy(out[r].data(), ghost_send_[r].data(), out[r].size());
  }
  comm_->exchange(out, in);
  ghost_recv_.assign(P, {});
  d_.particles.local = d_.particles.owned;
  for (int r = 0; r < P; ++r) {
    ghost_recv_[r].resize(in[r].size() / sizeof(std::uint32_t));
    if (!in[r].empty()) std::memcpy(ghost_recv_[r].data(), in[r].data(), in[r].size());
    for (std::uint32_t g : ghost_recv_[r]) d_.particles.local[d_.engine_index(g)] = 1;
  }
  d_.local_count =
      static_cast<std::size_t>(std::count(d_.particles.local.begin(), d_.particles.local.end(), 1));
  // The held primaries first, each group in film order.
  {
    std::vector<std::uint8_t> held(d_.n);
    for (std::size_t k = 0; k < d_.n; ++k) held[d_.film_index(k)] = d_.particles.local[k];
    std::vector<std::uint32_t> order;
    order.reserve(d_.n);
    for (std::size_t g = 0; g < d_.n; ++g)
      if (held[g]) order.push_back(static_cast<std::uint32_t>(g));
    for (std::size_t g = 0; g < d_.n; ++g)
      if (!held[g]) order.push_back(static_cast<std::uint32_t>(g));
    if (order != d_.maps.perm) permute_particles(order);
  }
  for (int r = 0; r < P; ++r) {
    for (auto& g : ghost_send_[r]) g = static_cast<std::uint32_t>(d_.engine_index(g));
    for (auto& g : ghost_recv_[r]) g = static_cast<std::uint32_t>(d_.engine_index(g));
  }
  exchange_ghosts(ghost_send_, ghost_recv_);
  redistribute_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  motion_.held_changed();
}

void ColumnDomain::permute_particles(const std::vector<std::uint32_t>& order) {
  // order[k]: film index of the particle that goes to engine index k.
  auto& from = reorder_.from;  // engine index now -> new, and back
  auto& to = reorder_.to;
  from.resize(d_.n);
  to.resize(d_.n);
  for (std::size_t k = 0; k < d_.n; ++k) {
    from[k] = static_cast<std::uint32_t>(d_.engine_index(order[k]));
    to[from[k]] = static_cast<std::uint32_t>(k);
  }
  d_.particles.permute(from);
  if (!d_.bridges.of_i_start.empty()) {
    // Bridges of held primaries first, each group in film order (the per-primary bridge sums
    // keep their order), for the same reason as the primaries. The bridge array is large (200
    // bytes a bridge): it is read once in its own order and gathered once into a kept buffer.
    const std::size_t nb = d_.bridges.state.size();
    if (d_.maps.bperm.empty()) {
      d_.maps.bperm.resize(nb);
      d_.maps.binv.resize(nb);
      for (std::size_t b = 0; b < nb; ++b)
        d_.maps.bperm[b] = d_.maps.binv[b] = static_cast<std::uint32_t>(b);
    }
    std::vector<std::uint8_t> held(nb);  // per film bridge index
    for (std::size_t k = 0; k < nb; ++k) {
      SinterBridge& b = d_.bridges.state[k];
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
      held[d_.maps.bperm[k]] = d_.particles.local[static_cast<std::size_t>(b.i)];
    }
    std::vector<std::uint32_t> border;  // film bridge index at each new place
    border.reserve(nb);
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t g = 0; g < nb; ++g)
        if ((held[g] != 0) == (pass == 0)) border.push_back(static_cast<std::uint32_t>(g));
    if (border != d_.maps.bperm) {
      auto& moved = reorder_.bridge;
      moved.resize(nb);
      for (std::size_t k = 0; k < nb; ++k) moved[k] = d_.bridges.state[d_.maps.binv[border[k]]];
      d_.bridges.state.swap(moved);
      if (d_.bridges.stiffness.size() == nb) {
        auto& k_moved = reorder_.stiffness;
        k_moved.resize(nb);
        for (std::size_t k = 0; k < nb; ++k)
          k_moved[k] = d_.bridges.stiffness[d_.maps.binv[border[k]]];
        d_.bridges.stiffness.swap(k_moved);
      }
      d_.maps.bperm = std::move(border);
      for (std::size_t k = 0; k < nb; ++k)
        d_.maps.binv[d_.maps.bperm[k]] = static_cast<std::uint32_t>(k);
    }
    d_.bridges.build_incidence(d_.n);
  } else {
    for (auto& b : d_.bridges.state) {
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
    }
  }
  motion_.reorder(from, to);  // the bodies' per-primary index

  // The last list in the new indices (rows of primaries still held, entries still held: both
  // stay in film order, so the rows stay sorted), for the history carried over at this build.
  if (d_.list.start.size() == d_.n + 1) {
    std::vector<std::uint32_t> start(d_.n + 1, 0), nl, slot;
    nl.reserve(d_.list.partner.size());
    slot.reserve(d_.list.partner.size());
    for (std::size_t k = 0; k < d_.n; ++k) {
      const std::uint32_t i = from[k];
      if (d_.particles.local[k])
        for (std::uint32_t e = d_.list.start[i]; e < d_.list.start[i + 1]; ++e)
          if (d_.particles.local[to[d_.list.partner[e]]]) {
            nl.push_back(to[d_.list.partner[e]]);
            slot.push_back(d_.list.slot[e]);
          }
      start[k + 1] = static_cast<std::uint32_t>(nl.size());
    }
    d_.list.start = std::move(start);
    d_.list.partner = std::move(nl);
    d_.list.slot = std::move(slot);
    d_.list.transposed_start.assign(d_.n + 1, 0);  // rebuilt at the build that follows
    d_.list.transposed.clear();
  }
  d_.maps.perm = order;
  d_.maps.inv.resize(d_.n);
  for (std::size_t k = 0; k < d_.n; ++k)
    d_.maps.inv[d_.maps.perm[k]] = static_cast<std::uint32_t>(k);
}

void ColumnDomain::exchange_ghosts(const std::vector<std::vector<std::uint32_t>>& send,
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
        p[k] = d_.particles.position[i][k];
        p[3 + k] = d_.particles.velocity[i][k];
        p[6 + k] = d_.particles.angular_velocity[i][k];
      }
      p += 9;
    }
  }
  comm_->exchange_known(ghost_out_, ghost_in_);
  for (int r = 0; r < P; ++r) {
    const double* p = reinterpret_cast<const double*>(ghost_in_[r].data());
    for (std::uint32_t i : recv[r]) {
      d_.particles.position[i] = Vec3(p[0], p[1], p[2]);
      d_.particles.velocity[i] = Vec3(p[3], p[4], p[5]);
      d_.particles.angular_velocity[i] = Vec3(p[6], p[7], p[8]);
      p += 9;
    }
  }
}

}  // namespace filmdem::dem
