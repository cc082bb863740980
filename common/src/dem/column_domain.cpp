// A distributed run's ownership, migration and ghost layer (column_domain.hpp); the cross-rank
// forces, the sums and the gather are in column_exchange.cpp. The serial build compiles this
// file too and never constructs it.
#include "column_domain.hpp"

#include <malloc.h>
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
  decomp_ = ColumnDecomposition(d_.film.box, comm_->size(), d_.ghost_width);
  // Without the bridges effect the film's bridges only pass through to the output: rank 0 keeps
  // them (in film indices: the rows are still the film's).
  if (!(d_.scene.effects & effect::bridges)) {
    if (comm_->root()) inert_bridges_ = d_.bridges.state;
    d_.bridges.state = {};
  }
  for (std::size_t i = 0; i < d_.n; ++i) {
    Vec3 p = d_.particles.position[i];
    d_.wrap(p);
    d_.particles.owned[i] = decomp_.owner(p) == comm_->rank();
  }
}

double ColumnDomain::ghost_width(double largest_contact_radius, double cut_extra, double skin,
                                 double longest_bridge) {
  // The ghost layer covers the list range of any owned primary and the longest bridge
  // (stretched by a quarter before it is reported), plus the motion until the next build.
  return std::max(2 * largest_contact_radius + cut_extra + skin, 1.25 * longest_bridge + skin);
}

InitialRows ColumnDomain::initial_rows(const EngineData& d, const Film& film, int ranks, int rank) {
  const ColumnDecomposition decomp(film.box, ranks, d.ghost_width);
  InitialRows held;
  std::vector<int> others;
  for (std::size_t g = 0; g < film.size(); ++g) {
    Vec3 p = film.position[g];
    d.wrap(p);
    const int owner = decomp.owner(p);
    bool ghost = false;
    if (owner != rank) {
      decomp.ghost_ranks(p, owner, others);
      ghost = std::find(others.begin(), others.end(), rank) != others.end();
    }
    if (owner == rank || ghost) {
      held.film_index.push_back(static_cast<std::uint32_t>(g));
      held.owned.push_back(owner == rank ? 1 : 0);
    }
  }
  return held;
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
  relayout();
  // The first build let go of the whole film's rows: give the freed heap back to the system
  // (glibc keeps freed blocks below its mmap threshold, which the first frees raise).
  if (redistributions_ == 1) malloc_trim(0);
  redistribute_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  motion_.held_changed();
}

namespace {
// Per destination rank a message that starts with the number of primaries it carries.
void begin_messages(std::vector<std::vector<char>>& out) {
  for (auto& o : out) {
    o.clear();
    Packer{o}.put(std::uint32_t{0});
  }
}
void count_in(std::vector<char>& message) {
  std::uint32_t k;
  std::memcpy(&k, message.data(), sizeof k);
  ++k;
  std::memcpy(message.data(), &k, sizeof k);
}
std::uint32_t primaries_in(const std::vector<char>& message) {
  if (message.empty()) return 0;
  std::uint32_t k;
  std::memcpy(&k, message.data(), sizeof k);
  return k;
}
}  // namespace

void ColumnDomain::relayout() {
  const int P = comm_->size(), me = comm_->rank();
  ParticleStore& p = d_.particles;
  const bool bridges = (d_.scene.effects & effect::bridges) != 0 && d_.film_bridges > 0;
  const std::size_t old_rows = d_.n;
  // Film index of every row: the held rows (sorted), then those that arrive below.
  std::vector<std::uint32_t> film_of(old_rows);
  for (std::size_t i = 0; i < old_rows; ++i)
    film_of[i] = static_cast<std::uint32_t>(d_.film_index(i));
  // The bridges of the primaries owned here after the migration, in film indices: this rank
  // computes them and keeps their state (broken ones whose partner is not held here included).
  std::vector<FilmBridge> kept;
  // Migration: a primary whose centre left the column goes to its new owner with its state, its
  // forces, its properties, and the history of the contacts and bridges it is the first primary of
  // (this rank computed those; the others, their first primary's owner computes and keeps). (The
  // per-step outputs too: after a restore the first half kick uses the stored forces.)
  const unsigned carried = ParticleStore::bit(ParticleRole::state) |
                           ParticleStore::bit(ParticleRole::output) |
                           ParticleStore::bit(ParticleRole::property);
  std::vector<std::vector<char>> out(P), in;
  begin_messages(out);
  auto detached_range = [&](std::uint32_t g) {
    auto lo = std::lower_bound(d_.bridges.detached.begin(), d_.bridges.detached.end(), g,
                               [](const FilmBridge& b, std::uint32_t x) {
                                 return static_cast<std::uint32_t>(b.bridge.i) < x;
                               });
    auto hi = lo;
    while (hi != d_.bridges.detached.end() && static_cast<std::uint32_t>(hi->bridge.i) == g) ++hi;
    return std::make_pair(lo, hi);
  };
  for (std::size_t i = 0; i < old_rows; ++i) {
    if (!p.owned[i]) continue;
    const int r = decomp_.owner(p.position[i]);
    if (r == me) continue;
    p.owned[i] = 0;
    ++migrated_;
    count_in(out[r]);
    Packer pk{out[r]};
    pk.put(film_of[i]);
    p.pack(i, carried, [&](const auto& v) { pk.put(v); });
    std::vector<double> rows;
    if (d_.list.start.size() == old_rows + 1) {
      for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k)
        d_.add_contact_row(rows, i, d_.list.partner[k], d_.list.slot[k]);
    }
    pk.put(static_cast<std::uint32_t>(rows.size()));
    for (double v : rows) pk.put(v);
    const auto [dlo, dhi] = detached_range(film_of[i]);
    const std::uint32_t nb =
        (bridges ? d_.bridges.of_i_start[i + 1] - d_.bridges.of_i_start[i] : 0) +
        static_cast<std::uint32_t>(dhi - dlo);
    pk.put(nb);
    if (bridges)
      for (std::uint32_t q = d_.bridges.of_i_start[i]; q < d_.bridges.of_i_start[i + 1]; ++q) {
        const std::uint32_t b = d_.bridges.of_i[q];
        pk.put(FilmBridge{static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)),
                          d_.bridge_in_film_indices(b)});
      }
    for (auto it = dlo; it != dhi; ++it) pk.put(FilmBridge{it->id, it->bridge});
  }
  // The bridges that stay: those of the primaries still owned here.
  if (bridges)
    for (std::size_t b = 0; b < d_.bridges.state.size(); ++b)
      if (p.owned[static_cast<std::size_t>(d_.bridges.state[b].i)])
        kept.push_back({static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)),
                        d_.bridge_in_film_indices(b)});
  for (const auto& x : d_.bridges.detached) {
    const std::size_t i = d_.engine_index(static_cast<std::size_t>(x.bridge.i));
    if (i < old_rows && p.owned[i]) kept.push_back({x.id, x.bridge});
  }
  comm_->exchange(out, in);
  // Arrivals: rows after the current ones (put in film order below).
  std::size_t arriving = 0;
  for (int r = 0; r < P; ++r) arriving += primaries_in(in[r]);
  p.grow(old_rows + arriving);
  film_of.resize(old_rows + arriving);
  {
    std::size_t row = old_rows;
    for (int r = 0; r < P; ++r) {
      if (in[r].empty()) continue;
      Unpacker up{in[r]};
      const auto count = up.get<std::uint32_t>();
      for (std::uint32_t c = 0; c < count; ++c, ++row) {
        film_of[row] = up.get<std::uint32_t>();
        p.unpack(row, carried, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
        p.owned[row] = 1;
        const auto nrows = up.get<std::uint32_t>();
        for (std::uint32_t k = 0; k < nrows; ++k) pending_rows_.push_back(up.get<double>());
        const auto nb = up.get<std::uint32_t>();
        for (std::uint32_t k = 0; k < nb; ++k) kept.push_back(up.get<FilmBridge>());
      }
    }
  }
  const std::size_t with_arrivals = old_rows + arriving;
  // Ghosts: every owned primary within the ghost width of another column is sent there with its
  // state, its properties and its bridges (the receiver keeps those whose second primary it
  // owns: their forces are computed here and sent there every step).
  std::vector<std::uint32_t> kept_by_i(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) kept_by_i[k] = static_cast<std::uint32_t>(k);
  std::sort(kept_by_i.begin(), kept_by_i.end(), [&](std::uint32_t a, std::uint32_t b) {
    return std::make_pair(kept[a].bridge.i, kept[a].id) <
           std::make_pair(kept[b].bridge.i, kept[b].id);
  });
  const unsigned ghost_roles = ParticleStore::bit(ParticleRole::property);
  begin_messages(out);
  std::vector<std::vector<std::uint32_t>> ghost_rows_sent(P);
  std::vector<int> ranks;
  for (std::size_t i = 0; i < with_arrivals; ++i) {
    if (!p.owned[i]) continue;
    decomp_.ghost_ranks(p.position[i], me, ranks);
    if (ranks.empty()) continue;
    const auto g = static_cast<std::int64_t>(film_of[i]);
    const auto lo =
        std::lower_bound(kept_by_i.begin(), kept_by_i.end(), g,
                         [&](std::uint32_t k, std::int64_t x) { return kept[k].bridge.i < x; });
    auto hi = lo;
    while (hi != kept_by_i.end() && kept[*hi].bridge.i == g) ++hi;
    for (int r : ranks) {
      ghost_rows_sent[r].push_back(static_cast<std::uint32_t>(i));
      count_in(out[r]);
      Packer pk{out[r]};
      pk.put(film_of[i]);
      pk.put(p.position[i]);
      pk.put(p.velocity[i]);
      pk.put(p.angular_velocity[i]);
      p.pack(i, ghost_roles, [&](const auto& v) { pk.put(v); });
      pk.put(static_cast<std::uint32_t>(hi - lo));
      for (auto it = lo; it != hi; ++it) pk.put(kept[*it]);
    }
  }
  comm_->exchange(out, in);
  std::size_t ghosts = 0;
  for (int r = 0; r < P; ++r) ghosts += primaries_in(in[r]);
  p.grow(with_arrivals + ghosts);
  film_of.resize(with_arrivals + ghosts);
  // Film indices owned here, to keep the ghosts' bridges whose second primary is one of them.
  std::vector<std::uint32_t> owned_films;
  for (std::size_t i = 0; i < with_arrivals; ++i)
    if (p.owned[i]) owned_films.push_back(film_of[i]);
  std::sort(owned_films.begin(), owned_films.end());
  std::vector<FilmBridge> ghost_bridges;
  std::vector<std::vector<std::uint32_t>> ghost_rows_received(P);
  {
    std::size_t row = with_arrivals;
    for (int r = 0; r < P; ++r) {
      if (in[r].empty()) continue;
      Unpacker up{in[r]};
      const auto count = up.get<std::uint32_t>();
      for (std::uint32_t c = 0; c < count; ++c, ++row) {
        ghost_rows_received[r].push_back(static_cast<std::uint32_t>(row));
        film_of[row] = up.get<std::uint32_t>();
        p.position[row] = up.get<Vec3>();
        p.velocity[row] = up.get<Vec3>();
        p.angular_velocity[row] = up.get<Vec3>();
        p.unpack(row, ghost_roles, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
        p.owned[row] = 0;
        const auto nb = up.get<std::uint32_t>();
        for (std::uint32_t k = 0; k < nb; ++k) {
          const auto x = up.get<FilmBridge>();
          if (IndexMaps::find(owned_films, static_cast<std::size_t>(x.bridge.j)) != IndexMaps::npos)
            ghost_bridges.push_back(x);
        }
      }
    }
  }
  // The held rows: the owned ones and the ghosts just received (a row held before as a ghost is
  // replaced by the one its owner sent), in film order.
  std::vector<std::uint32_t> from;
  from.reserve(owned_films.size() + ghosts);
  for (std::size_t i = 0; i < with_arrivals; ++i)
    if (p.owned[i]) from.push_back(static_cast<std::uint32_t>(i));
  for (std::size_t i = with_arrivals; i < with_arrivals + ghosts; ++i)
    from.push_back(static_cast<std::uint32_t>(i));
  std::sort(from.begin(), from.end(),
            [&](std::uint32_t a, std::uint32_t b) { return film_of[a] < film_of[b]; });
  std::vector<std::uint32_t> perm(from.size());
  std::vector<std::uint32_t> new_row(with_arrivals + ghosts, ParticleStore::fresh);
  for (std::size_t k = 0; k < from.size(); ++k) {
    perm[k] = film_of[from[k]];
    new_row[from[k]] = static_cast<std::uint32_t>(k);
  }
  p.remap(from);
  const std::size_t n = from.size();
  std::fill(p.local.begin(), p.local.end(), 1);
  // The last list in the new rows, matched by film index (rows and entries of primaries still
  // held; both stay in film order, so the rows stay sorted), for the history carried over at
  // this build.
  if (d_.list.start.size() == old_rows + 1) {
    const std::vector<std::uint32_t> old_films(
        film_of.begin(), film_of.begin() + static_cast<std::ptrdiff_t>(old_rows));
    std::vector<std::uint32_t> start(n + 1, 0), nl, slot;
    nl.reserve(d_.list.partner.size());
    slot.reserve(d_.list.partner.size());
    std::vector<std::uint32_t> old_to_new(old_rows);
    for (std::size_t i = 0; i < old_rows; ++i)
      old_to_new[i] = static_cast<std::uint32_t>(IndexMaps::find(perm, old_films[i]));
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t o = IndexMaps::find(old_films, perm[k]);
      if (o != IndexMaps::npos)
        for (std::uint32_t e = d_.list.start[o]; e < d_.list.start[o + 1]; ++e) {
          const std::uint32_t j = old_to_new[d_.list.partner[e]];
          if (j == ParticleStore::fresh) continue;
          nl.push_back(j);
          slot.push_back(d_.list.slot[e]);
        }
      start[k + 1] = static_cast<std::uint32_t>(nl.size());
    }
    d_.list.start = std::move(start);
    d_.list.partner = std::move(nl);
    d_.list.slot = std::move(slot);
    d_.list.transposed_start.assign(n + 1, 0);  // rebuilt at the build that follows
    d_.list.transposed.clear();
  }
  d_.maps.set_rows(std::move(perm));
  d_.n = n;
  ghost_send_.assign(P, {});
  ghost_recv_.assign(P, {});
  for (int r = 0; r < P; ++r) {
    for (std::uint32_t i : ghost_rows_sent[r]) ghost_send_[r].push_back(new_row[i]);
    for (std::uint32_t i : ghost_rows_received[r]) ghost_recv_[r].push_back(new_row[i]);
  }
  // The bridges held here: those of the owned primaries and those of ghosts with an owned second
  // primary, in film order (the per-primary bridge sums keep the film's order).
  if (bridges) {
    std::vector<FilmBridge> all = std::move(kept);
    all.insert(all.end(), ghost_bridges.begin(), ghost_bridges.end());
    std::sort(all.begin(), all.end(),
              [](const FilmBridge& a, const FilmBridge& b) { return a.id < b.id; });
    d_.bridges.state.clear();
    d_.bridges.detached.clear();
    d_.maps.bperm.clear();
    for (const FilmBridge& x : all) {
      const std::size_t i = d_.engine_index(static_cast<std::size_t>(x.bridge.i)),
                        j = d_.engine_index(static_cast<std::size_t>(x.bridge.j));
      if (j == IndexMaps::npos) {
        // Its partner must be held here: it is, unless the bridge outgrew the ghost layer (a
        // broken one is kept aside in film indices: it only waits for the output).
        if (x.bridge.status != BridgeStatus::intact) {
          d_.bridges.detached.push_back({x.id, x.bridge});
          continue;
        }
        throw DataError("step " + std::to_string(d_.step) + ": the bridge between particles " +
                        std::to_string(x.bridge.i) + " and " + std::to_string(x.bridge.j) +
                        " is longer than the ghost layer (" +
                        std::to_string(decomp_.ghost_width() * 1e9) +
                        " nm; on several ranks a bridge may reach 1.25 times the longest rest "
                        "length plus the skin)");
      }
      SinterBridge b = x.bridge;
      b.i = static_cast<std::int64_t>(i);
      b.j = static_cast<std::int64_t>(j);
      d_.bridges.state.push_back(b);
      d_.maps.bperm.push_back(x.id);
    }
    std::sort(d_.bridges.detached.begin(), d_.bridges.detached.end(),
              [](const FilmBridge& a, const FilmBridge& b) {
                return std::make_pair(a.bridge.i, a.id) < std::make_pair(b.bridge.i, b.id);
              });
    d_.bridges.prepare(d_.scene.bridge, n);
    d_.bridges.release_excess();
    if (d_.maps.bperm.capacity() > 2 * d_.maps.bperm.size() + 4096) d_.maps.bperm.shrink_to_fit();
  }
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
