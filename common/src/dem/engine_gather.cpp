// What a contact and a bridge carry in film indices (files, migration), the gather of a
// distributed run's state on rank 0, and its report.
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

void Engine::add_contact_row(std::vector<double>& rows, std::size_t i, std::size_t j,
                             std::uint32_t slot) const {
  if (!list_.has_history(slot)) return;
  ContactHistoryRow{film_index(i), film_index(j), list_.slip[slot], list_.in_contact[slot] != 0}
      .append_to(rows);
}

std::vector<double> Engine::contact_rows() const {
  std::vector<double> rows;
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i])
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k)
        add_contact_row(rows, i, list_.partner[k], list_.slot[k]);
  return rows;
}

SinterBridge Engine::bridge_in_film_indices(std::size_t b) const {
  SinterBridge x = bridges_[b];
  x.i = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.j)));
  return x;
}

void Engine::set_bridge_from_film_indices(std::size_t film_bridge, SinterBridge x) {
  x.i = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.j)));
  bridges_[bridge_engine_index(film_bridge)] = x;
}

void Engine::gather_to_root(bool full) {
  if (!comm_) return;
  // Message: [contact rows][bridges] (full only), then the owned primaries: their positions and
  // velocities (a frame), or (full) their state and per-step outputs.
  std::vector<char> mine;
  Packer pk{mine};
  const unsigned gathered =
      ParticleStore::bit(ParticleRole::state) | ParticleStore::bit(ParticleRole::output);
  if (full) {
    const std::vector<double> rows = contact_rows();
    pk.put(static_cast<std::uint64_t>(rows.size()));
    for (double v : rows) pk.put(v);
    std::uint32_t nb = 0;
    for (const auto& b : bridges_) nb += particles_.owned[static_cast<std::size_t>(b.i)];
    pk.put(nb);
    for (std::size_t b = 0; b < bridges_.size(); ++b)
      if (particles_.owned[static_cast<std::size_t>(bridges_[b].i)]) {
        pk.put(static_cast<std::uint32_t>(bridge_film_index(b)));
        pk.put(bridge_in_film_indices(b));
      }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (!particles_.owned[i]) continue;
    pk.put(static_cast<std::uint32_t>(film_index(i)));
    if (full) {
      particles_.pack(i, gathered, [&](const auto& v) { pk.put(v); });
    } else {
      pk.put(particles_.position[i]);
      pk.put(particles_.velocity[i]);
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
        set_bridge_from_film_indices(g, up.get<SinterBridge>());
      }
    } else if (r == 0) {
      continue;
    }
    while (!up.done()) {
      const std::size_t i = engine_index(up.get<std::uint32_t>());
      if (full) {
        particles_.unpack(i, gathered, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      } else {
        particles_.position[i] = up.get<Vec3>();
        particles_.velocity[i] = up.get<Vec3>();
      }
    }
  }
  if (!full) return;
  // Contact rows sorted by (i, j), as one process writes them.
  constexpr std::size_t cols = ContactHistoryRow::columns;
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

std::string Engine::parallel_report() const {
  if (!comm_) return {};
  double ghosts = 0, owned = 0, cross_bridges = 0, cross_pairs = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    owned += particles_.owned[i];
    ghosts += particles_.local[i] && !particles_.owned[i];
  }
  for (const auto& b : bridges_)
    if (b.status == BridgeStatus::intact && particles_.owned[static_cast<std::size_t>(b.i)] &&
        !particles_.owned[static_cast<std::size_t>(b.j)])
      cross_bridges += 1;
  double pairs = 0, bridges = 0;  // computed here
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i]) {
      pairs += list_.start[i + 1] - list_.start[i];
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k)
        cross_pairs += !particles_.owned[list_.partner[k]];
    }
  for (const auto& b : bridges_)
    bridges += b.status == BridgeStatus::intact && particles_.owned[static_cast<std::size_t>(b.i)];
  const double steps = static_cast<double>(std::max(1L, step_ - steps_at_start_));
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
