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

ColumnDomain::ColumnDomain(Engine& engine, std::shared_ptr<Communicator> comm)
    : e_(engine), comm_(std::move(comm)) {
  // The ghost layer covers the list range of any owned primary and the longest bridge
  // (stretched by a quarter before it is reported), plus the motion until the next build.
  double rmax = 0, longest = 0;
  for (double r : e_.particles_.contact_radius) rmax = std::max(rmax, r);
  if (e_.scene_.effects & effect::bridges)
    for (const auto& b : e_.bridges_) longest = std::max(longest, b.rest_length);
  const double width =
      std::max(2 * rmax + e_.list_cut_extra_ + e_.scene_.skin, 1.25 * longest + e_.scene_.skin);
  decomp_ = ColumnDecomposition(e_.film_.box, comm_->size(), width);
  for (std::size_t i = 0; i < e_.n_; ++i) {
    Vec3 p = e_.particles_.position[i];
    e_.wrap(p);
    e_.particles_.owned[i] = decomp_.owner(p) == comm_->rank();
  }
}

void ColumnDomain::before_build() {
  redistribute();
  e_.balance_blocks();  // the held set changed
}

const std::uint8_t* ColumnDomain::searched() const {
  return e_.particles_.local.data();
}

void ColumnDomain::balance_search_blocks(int blocks) {
  held_chunks_.make(e_.particles_.local, blocks,
                    [this](std::size_t i) { return e_.particle_work(i); });
}

void ColumnDomain::after_build() {
  if (!pending_rows_.empty()) {  // the history of primaries that arrived from other ranks
    e_.apply_contact_rows(pending_rows_, e_.list_.row_columns());
    pending_rows_.clear();
  }
  setup_cross_forces();
}

void ColumnDomain::refresh_ghosts() {
  // A rigid body's primaries are placed from its state, which every rank integrates.
  if (!e_.motion_->places_held_primaries()) exchange_ghosts(ghost_step_send_, ghost_step_recv_);
}

void ColumnDomain::rebalance(double weight) {
  // Each primary weighs its list work times its rank's weight (what a unit of work costs there
  // relative to the others; 1 by work): by time the new columns take equal time, not equal pairs.
  std::vector<double> hx(decomp_.x_bins(), 0.0);
  for (std::size_t i = 0; i < e_.n_; ++i)
    if (e_.particles_.owned[i])
      hx[decomp_.x_bin(e_.particles_.position[i].x())] += weight * e_.particle_work(i);
  comm_->sum(hx);
  decomp_.balance_x(hx);
  const auto yb = static_cast<std::size_t>(decomp_.y_bins());
  std::vector<double> hy(static_cast<std::size_t>(decomp_.px()) * yb, 0.0);
  for (std::size_t i = 0; i < e_.n_; ++i)
    if (e_.particles_.owned[i])
      hy[decomp_.slab(e_.particles_.position[i].x()) * yb +
         decomp_.y_bin(e_.particles_.position[i].y())] += weight * e_.particle_work(i);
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
    for (std::size_t i = 0; i < e_.n_; ++i)
      if (e_.particles_.owned[i]) work += e_.particle_work(i);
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
  const bool bridges = (e_.scene_.effects & effect::bridges) != 0 && !e_.bridges_.empty();
  auto put_bridge = [&](Packer& pk, std::uint32_t b) {
    pk.put(static_cast<std::uint32_t>(e_.bridge_film_index(b)));
    pk.put(e_.bridge_in_film_indices(b));
  };
  for (std::size_t i = 0; i < e_.n_; ++i) {
    if (!e_.particles_.owned[i]) continue;
    const int r = decomp_.owner(e_.particles_.position[i]);
    if (r == me) continue;
    e_.particles_.owned[i] = 0;
    ++migrated_;
    Packer pk{out[r]};
    pk.put(static_cast<std::uint32_t>(e_.film_index(i)));
    e_.particles_.pack(i, migrated, [&](const auto& v) { pk.put(v); });
    std::vector<double> rows;
    if (e_.list_.start.size() == e_.n_ + 1) {
      for (std::uint32_t k = e_.list_.start[i]; k < e_.list_.start[i + 1]; ++k)
        e_.add_contact_row(rows, i, e_.list_.partner[k], e_.list_.slot[k]);
    }
    pk.put(static_cast<std::uint32_t>(rows.size()));
    for (double v : rows) pk.put(v);
    const std::uint32_t nb =
        bridges ? e_.bridges_of_i_start_[i + 1] - e_.bridges_of_i_start_[i] : 0;
    pk.put(nb);
    if (bridges)
      for (std::uint32_t q = e_.bridges_of_i_start_[i]; q < e_.bridges_of_i_start_[i + 1]; ++q)
        put_bridge(pk, e_.bridges_of_i_[q]);
  }
  comm_->exchange(out, in);
  for (int r = 0; r < P; ++r) {
    Unpacker up{in[r]};
    while (!up.done()) {
      const std::size_t i = e_.engine_index(up.get<std::uint32_t>());
      e_.particles_.owned[i] = 1;
      e_.particles_.unpack(i, migrated, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      const auto nrows = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nrows; ++k) pending_rows_.push_back(up.get<double>());
      const auto nb = up.get<std::uint32_t>();
      for (std::uint32_t k = 0; k < nb; ++k) {
        const auto g = up.get<std::uint32_t>();
        e_.set_bridge_from_film_indices(g, up.get<SinterBridge>());
      }
    }
  }
  // Ghosts: every owned primary within the ghost width of another column is sent there.
  ghost_send_.assign(P, {});
  std::vector<int> ranks;
  for (std::size_t i = 0; i < e_.n_; ++i) {
    if (!e_.particles_.owned[i]) continue;
    decomp_.ghost_ranks(e_.particles_.position[i], me, ranks);
    for (int r : ranks) ghost_send_[r].push_back(static_cast<std::uint32_t>(e_.film_index(i)));
  }
  for (int r = 0; r < P; ++r) {
    out[r].resize(ghost_send_[r].size() * sizeof(std::uint32_t));
    if (!ghost_send_[r].empty()) std::memcpy(out[r].data(), ghost_send_[r].data(), out[r].size());
  }
  comm_->exchange(out, in);
  ghost_recv_.assign(P, {});
  e_.particles_.local = e_.particles_.owned;
  for (int r = 0; r < P; ++r) {
    ghost_recv_[r].resize(in[r].size() / sizeof(std::uint32_t));
    if (!in[r].empty()) std::memcpy(ghost_recv_[r].data(), in[r].data(), in[r].size());
    for (std::uint32_t g : ghost_recv_[r]) e_.particles_.local[e_.engine_index(g)] = 1;
  }
  e_.local_count_ = static_cast<std::size_t>(
      std::count(e_.particles_.local.begin(), e_.particles_.local.end(), 1));
  // The held primaries first, each group in film order.
  {
    std::vector<std::uint8_t> held(e_.n_);
    for (std::size_t k = 0; k < e_.n_; ++k) held[e_.film_index(k)] = e_.particles_.local[k];
    std::vector<std::uint32_t> order;
    order.reserve(e_.n_);
    for (std::size_t g = 0; g < e_.n_; ++g)
      if (held[g]) order.push_back(static_cast<std::uint32_t>(g));
    for (std::size_t g = 0; g < e_.n_; ++g)
      if (!held[g]) order.push_back(static_cast<std::uint32_t>(g));
    if (order != e_.perm_) permute_particles(order);
  }
  for (int r = 0; r < P; ++r) {
    for (auto& g : ghost_send_[r]) g = static_cast<std::uint32_t>(e_.engine_index(g));
    for (auto& g : ghost_recv_[r]) g = static_cast<std::uint32_t>(e_.engine_index(g));
  }
  exchange_ghosts(ghost_send_, ghost_recv_);
  redistribute_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  e_.motion_->held_changed();
}

void ColumnDomain::permute_particles(const std::vector<std::uint32_t>& order) {
  // order[k]: film index of the particle that goes to engine index k.
  auto& from = reorder_.from;  // engine index now -> new, and back
  auto& to = reorder_.to;
  from.resize(e_.n_);
  to.resize(e_.n_);
  for (std::size_t k = 0; k < e_.n_; ++k) {
    from[k] = static_cast<std::uint32_t>(e_.engine_index(order[k]));
    to[from[k]] = static_cast<std::uint32_t>(k);
  }
  e_.particles_.permute(from);
  if (!e_.bridges_of_i_start_.empty()) {
    // Bridges of held primaries first, each group in film order (the per-primary bridge sums
    // keep their order), for the same reason as the primaries. The bridge array is large (200
    // bytes a bridge): it is read once in its own order and gathered once into a kept buffer.
    const std::size_t nb = e_.bridges_.size();
    if (e_.bperm_.empty()) {
      e_.bperm_.resize(nb);
      e_.binv_.resize(nb);
      for (std::size_t b = 0; b < nb; ++b)
        e_.bperm_[b] = e_.binv_[b] = static_cast<std::uint32_t>(b);
    }
    std::vector<std::uint8_t> held(nb);  // per film bridge index
    for (std::size_t k = 0; k < nb; ++k) {
      SinterBridge& b = e_.bridges_[k];
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
      held[e_.bperm_[k]] = e_.particles_.local[static_cast<std::size_t>(b.i)];
    }
    std::vector<std::uint32_t> border;  // film bridge index at each new place
    border.reserve(nb);
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t g = 0; g < nb; ++g)
        if ((held[g] != 0) == (pass == 0)) border.push_back(static_cast<std::uint32_t>(g));
    if (border != e_.bperm_) {
      auto& moved = reorder_.bridge;
      moved.resize(nb);
      for (std::size_t k = 0; k < nb; ++k) moved[k] = e_.bridges_[e_.binv_[border[k]]];
      e_.bridges_.swap(moved);
      if (e_.bridge_k_.size() == nb) {
        auto& k_moved = reorder_.stiffness;
        k_moved.resize(nb);
        for (std::size_t k = 0; k < nb; ++k) k_moved[k] = e_.bridge_k_[e_.binv_[border[k]]];
        e_.bridge_k_.swap(k_moved);
      }
      e_.bperm_ = std::move(border);
      for (std::size_t k = 0; k < nb; ++k) e_.binv_[e_.bperm_[k]] = static_cast<std::uint32_t>(k);
    }
    e_.build_bridge_incidence();
  } else {
    for (auto& b : e_.bridges_) {
      b.i = to[static_cast<std::size_t>(b.i)];
      b.j = to[static_cast<std::size_t>(b.j)];
    }
  }
  e_.motion_->reorder(from, to);  // the bodies' per-primary index

  // The last list in the new indices (rows of primaries still held, entries still held: both
  // stay in film order, so the rows stay sorted), for the history carried over at this build.
  if (e_.list_.start.size() == e_.n_ + 1) {
    std::vector<std::uint32_t> start(e_.n_ + 1, 0), nl, slot;
    nl.reserve(e_.list_.partner.size());
    slot.reserve(e_.list_.partner.size());
    for (std::size_t k = 0; k < e_.n_; ++k) {
      const std::uint32_t i = from[k];
      if (e_.particles_.local[k])
        for (std::uint32_t e = e_.list_.start[i]; e < e_.list_.start[i + 1]; ++e)
          if (e_.particles_.local[to[e_.list_.partner[e]]]) {
            nl.push_back(to[e_.list_.partner[e]]);
            slot.push_back(e_.list_.slot[e]);
          }
      start[k + 1] = static_cast<std::uint32_t>(nl.size());
    }
    e_.list_.start = std::move(start);
    e_.list_.partner = std::move(nl);
    e_.list_.slot = std::move(slot);
    e_.list_.transposed_start.assign(e_.n_ + 1, 0);  // rebuilt at the build that follows
    e_.list_.transposed.clear();
  }
  e_.perm_ = order;
  e_.inv_.resize(e_.n_);
  for (std::size_t k = 0; k < e_.n_; ++k) e_.inv_[e_.perm_[k]] = static_cast<std::uint32_t>(k);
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
        p[k] = e_.particles_.position[i][k];
        p[3 + k] = e_.particles_.velocity[i][k];
        p[6 + k] = e_.particles_.angular_velocity[i][k];
      }
      p += 9;
    }
  }
  comm_->exchange_known(ghost_out_, ghost_in_);
  for (int r = 0; r < P; ++r) {
    const double* p = reinterpret_cast<const double*>(ghost_in_[r].data());
    for (std::uint32_t i : recv[r]) {
      e_.particles_.position[i] = Vec3(p[0], p[1], p[2]);
      e_.particles_.velocity[i] = Vec3(p[3], p[4], p[5]);
      e_.particles_.angular_velocity[i] = Vec3(p[6], p[7], p[8]);
      p += 9;
    }
  }
}

}  // namespace filmdem::dem
