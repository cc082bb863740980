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
  // A rank that holds the whole film (the rigid variant's start) owns its column under the equal
  // cuts; one given its rows (film_share.hpp) keeps the owners it was given. Either way each
  // primary has one owner, and the first build's balance counts it once.
  if (d_.maps.film_order)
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

std::vector<InitialRows> ColumnDomain::initial_rows(const EngineData& d,
                                                    const std::vector<Vec3>& positions, int ranks) {
  ColumnDecomposition decomp(d.film.box, ranks, d.ghost_width);
  std::vector<Vec3> wrapped(positions);
  for (Vec3& p : wrapped) d.wrap(p);
  // rebalance() at the first build: every primary weighs 1 (no list yet), integer sums whatever
  // the order, hence the same cuts.
  decomp.balance(
      [&](const auto& add) {
        for (const Vec3& p : wrapped) add(p, 1.0);
      },
      [](std::vector<double>&) {});
  std::vector<InitialRows> held(static_cast<std::size_t>(ranks));
  std::vector<int> others;
  for (std::size_t g = 0; g < wrapped.size(); ++g) {
    const int owner = decomp.owner(wrapped[g]);
    decomp.ghost_ranks(wrapped[g], owner, others);
    auto hold = [&](int r, std::uint8_t owned) {
      held[static_cast<std::size_t>(r)].film_index.push_back(static_cast<std::uint32_t>(g));
      held[static_cast<std::size_t>(r)].owned.push_back(owned);
    };
    hold(owner, 1);
    for (int r : others) hold(r, 0);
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
  decomp_.balance(
      [&](const auto& add) {
        for (std::size_t i = 0; i < d_.n; ++i)
          if (d_.particles.owned[i]) add(d_.particles.position[i], weight * d_.particle_work(i));
      },
      [&](std::vector<double>& h) { comm_->sum(h); });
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
  constexpr std::uint32_t none = 0xffffffffu;    // no row
  std::vector<std::uint32_t> film_of(old_rows);  // film index of every current row (increasing)
  for (std::size_t i = 0; i < old_rows; ++i)
    film_of[i] = static_cast<std::uint32_t>(d_.film_index(i));
  auto old_row_of = [&](std::uint32_t g) {
    return static_cast<std::uint32_t>(IndexMaps::find(film_of, g));  // `none` if not held
  };
  auto detached_range = [&](std::uint32_t g) {
    auto lo = std::lower_bound(d_.bridges.detached.begin(), d_.bridges.detached.end(), g,
                               [](const FilmBridge& b, std::uint32_t x) {
                                 return static_cast<std::uint32_t>(b.bridge.i) < x;
                               });
    auto hi = lo;
    while (hi != d_.bridges.detached.end() && static_cast<std::uint32_t>(hi->bridge.i) == g) ++hi;
    return std::make_pair(lo, hi);
  };
  auto old_bridge = [&](std::uint32_t b) {
    return FilmBridge{static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)),
                      d_.bridge_in_film_indices(b)};
  };
  // Migration: a primary whose centre left the column goes to its new owner with its state, its
  // forces (after a restore the first half kick uses the stored ones), its properties, and the
  // history of the contacts and bridges it is the first primary of (this rank computed those;
  // the others, their first primary's owner computes and keeps).
  const unsigned carried = ParticleStore::bit(ParticleRole::state) |
                           ParticleStore::bit(ParticleRole::output) |
                           ParticleStore::bit(ParticleRole::property);
  std::vector<std::vector<char>> out(P), in;
  begin_messages(out);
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
      for (std::uint32_t q = d_.bridges.of_i_start[i]; q < d_.bridges.of_i_start[i + 1]; ++q)
        pk.put(old_bridge(d_.bridges.of_i[q]));
    for (auto it = dlo; it != dhi; ++it) pk.put(*it);
  }
  comm_->exchange(out, in);
  // Arrivals: into the row that held them as a ghost, else into the rows that come in (put in
  // film order below). Their bridges, and later the ghosts', are the bridges that come in.
  std::size_t arriving = 0;
  for (int r = 0; r < P; ++r) arriving += primaries_in(in[r]);
  const bool walls = (d_.scene.effects & effect::walls) != 0;
  ParticleStore& incoming = incoming_;
  incoming.size_for(0, walls);
  std::vector<std::uint32_t> incoming_film;
  std::vector<FilmBridge> extra;  // bridges that come in (film indices)
  // Per arrival (its row here, or `none` and its place among the incoming) its bridges in extra.
  struct Arrival {
    std::uint32_t row, incoming, first_bridge, end_bridge;
  };
  // take(rank, message, film index, current row or `none`) for every primary received.
  auto each_received = [&](auto&& take) {
    for (int r = 0; r < P; ++r) {
      if (in[r].empty()) continue;
      Unpacker up{in[r]};
      const auto count = up.get<std::uint32_t>();
      for (std::uint32_t c = 0; c < count; ++c) {
        const auto g = up.get<std::uint32_t>();
        take(r, up, g, old_row_of(g));
      }
    }
  };
  std::vector<Arrival> arrivals;
  arrivals.reserve(arriving);
  each_received([&](int, Unpacker& up, std::uint32_t g, std::uint32_t row) {
    Arrival a{row, none, static_cast<std::uint32_t>(extra.size()), 0};
    if (row != none) {
      p.unpack(row, carried, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      p.owned[row] = 1;
    } else {
      a.incoming = static_cast<std::uint32_t>(incoming_film.size());
      incoming.append_row(walls);
      incoming.unpack(a.incoming, carried,
                      [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      incoming.owned[a.incoming] = 1;
      incoming_film.push_back(g);
    }
    const auto nrows = up.get<std::uint32_t>();
    for (std::uint32_t k = 0; k < nrows; ++k) pending_rows_.push_back(up.get<double>());
    const auto nb = up.get<std::uint32_t>();
    for (std::uint32_t k = 0; k < nb; ++k) extra.push_back(up.get<FilmBridge>());
    a.end_bridge = static_cast<std::uint32_t>(extra.size());
    arrivals.push_back(a);
  });
  // Ghosts: every owned primary within the ghost width of another column is sent there with its
  // state, its properties and its bridges (the receiver keeps those whose second primary it
  // owns: their forces are computed here and sent there every step).
  const unsigned ghost_roles = ParticleStore::bit(ParticleRole::property);
  begin_messages(out);
  // Rows sent: a current row, or (with the top bit) an incoming one.
  constexpr std::uint32_t incoming_bit = 0x80000000u;
  std::vector<std::vector<std::uint32_t>> sent(P);
  std::vector<int> ranks;
  auto send_ghost = [&](const ParticleStore& from, std::uint32_t i, std::uint32_t g,
                        std::uint32_t tag, auto&& put_bridges, std::uint32_t nb) {
    decomp_.ghost_ranks(from.position[i], me, ranks);
    for (int r : ranks) {
      sent[r].push_back(tag);
      count_in(out[r]);
      Packer pk{out[r]};
      pk.put(g);
      pk.put(from.position[i]);
      pk.put(from.velocity[i]);
      pk.put(from.angular_velocity[i]);
      from.pack(i, ghost_roles, [&](const auto& v) { pk.put(v); });
      pk.put(nb);
      put_bridges(pk);
    }
  };
  // An arrival's bridges came with it; a primary that stayed has its own in the bridge set.
  std::vector<std::uint32_t> arrival_of_row(old_rows, none);
  for (std::size_t k = 0; k < arrivals.size(); ++k)
    if (arrivals[k].row != none) arrival_of_row[arrivals[k].row] = static_cast<std::uint32_t>(k);
  for (std::size_t i = 0; i < old_rows; ++i) {
    if (!p.owned[i]) continue;
    const auto [dlo, dhi] = detached_range(film_of[i]);
    const std::uint32_t arrival = arrival_of_row[i];
    std::uint32_t nb = static_cast<std::uint32_t>(dhi - dlo);
    if (arrival != none)
      nb = arrivals[arrival].end_bridge - arrivals[arrival].first_bridge;
    else if (bridges)
      nb += d_.bridges.of_i_start[i + 1] - d_.bridges.of_i_start[i];
    send_ghost(
        p, static_cast<std::uint32_t>(i), film_of[i], static_cast<std::uint32_t>(i),
        [&](Packer& pk) {
          if (arrival != none) {
            for (std::uint32_t q = arrivals[arrival].first_bridge; q < arrivals[arrival].end_bridge;
                 ++q)
              pk.put(extra[q]);
            return;
          }
          if (bridges)
            for (std::uint32_t q = d_.bridges.of_i_start[i]; q < d_.bridges.of_i_start[i + 1]; ++q)
              pk.put(old_bridge(d_.bridges.of_i[q]));
          for (auto it = dlo; it != dhi; ++it) pk.put(*it);
        },
        nb);
  }
  for (const Arrival& a : arrivals) {
    if (a.row != none) continue;
    send_ghost(
        incoming, a.incoming, incoming_film[a.incoming], a.incoming | incoming_bit,
        [&](Packer& pk) {
          for (std::uint32_t q = a.first_bridge; q < a.end_bridge; ++q) pk.put(extra[q]);
        },
        a.end_bridge - a.first_bridge);
  }
  comm_->exchange(out, in);
  // Ghosts received: into the row that held them, else among the incoming.
  std::vector<std::uint8_t> ghost_now(old_rows, 0);
  std::vector<FilmBridge> ghost_bridges;  // kept below if their second primary is owned here
  std::vector<std::vector<std::uint32_t>> received(P);
  each_received([&](int r, Unpacker& up, std::uint32_t g, std::uint32_t row) {
    std::uint32_t tag;
    if (row != none) {
      p.position[row] = up.get<Vec3>();
      p.velocity[row] = up.get<Vec3>();
      p.angular_velocity[row] = up.get<Vec3>();
      p.unpack(row, ghost_roles, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      ghost_now[row] = 1;
      tag = row;
    } else {
      const auto k = static_cast<std::uint32_t>(incoming_film.size());
      incoming.append_row(walls);
      incoming_film.push_back(g);
      incoming.position[k] = up.get<Vec3>();
      incoming.velocity[k] = up.get<Vec3>();
      incoming.angular_velocity[k] = up.get<Vec3>();
      incoming.unpack(k, ghost_roles, [&](auto& v) { v = up.get<std::decay_t<decltype(v)>>(); });
      incoming.owned[k] = 0;
      tag = k | incoming_bit;
    }
    received[r].push_back(tag);
    const auto nb = up.get<std::uint32_t>();
    for (std::uint32_t k = 0; k < nb; ++k) ghost_bridges.push_back(up.get<FilmBridge>());
  });
  // The held rows in film order: the current rows still owned or still ghosts, merged with the
  // incoming ones (sorted by film index).
  std::vector<std::uint32_t> incoming_order(incoming_film.size());
  for (std::size_t k = 0; k < incoming_order.size(); ++k)
    incoming_order[k] = static_cast<std::uint32_t>(k);
  std::sort(incoming_order.begin(), incoming_order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return incoming_film[a] < incoming_film[b]; });
  std::vector<std::uint32_t> from, perm;
  from.reserve(old_rows + incoming_film.size());
  perm.reserve(old_rows + incoming_film.size());
  std::vector<std::uint32_t> old_to_new(old_rows, none), incoming_to_new(incoming_film.size());
  {
    std::size_t q = 0;
    for (std::size_t i = 0; i <= old_rows; ++i) {
      const std::uint32_t g = i < old_rows ? film_of[i] : 0xffffffffu;
      for (; q < incoming_order.size() && incoming_film[incoming_order[q]] < g; ++q) {
        incoming_to_new[incoming_order[q]] = static_cast<std::uint32_t>(from.size());
        from.push_back(incoming_order[q] | incoming_bit);
        perm.push_back(incoming_film[incoming_order[q]]);
      }
      if (i == old_rows || !(p.owned[i] || ghost_now[i])) continue;
      old_to_new[i] = static_cast<std::uint32_t>(from.size());
      from.push_back(static_cast<std::uint32_t>(i));
      perm.push_back(g);
    }
  }
  const std::size_t n = from.size();
  const bool same_rows = n == old_rows && incoming_film.empty();
  auto new_row_of = [&](std::uint32_t tag) {
    return tag & incoming_bit ? incoming_to_new[tag & ~incoming_bit] : old_to_new[tag];
  };
  if (!same_rows) {
    p.remap(from, incoming, incoming_bit);
    // The last list in the new rows (rows and entries of primaries still held; both stay in
    // film order, so the rows stay sorted), for the history carried over at this build.
    if (d_.list.start.size() == old_rows + 1) {
      auto &start = scratch_.start, &nl = scratch_.partner, &slot = scratch_.slot;
      start.assign(n + 1, 0);
      nl.clear();
      slot.clear();
      nl.reserve(d_.list.partner.size());
      slot.reserve(d_.list.partner.size());
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t o = from[k];
        if (!(o & incoming_bit))
          for (std::uint32_t e = d_.list.start[o]; e < d_.list.start[o + 1]; ++e) {
            const std::uint32_t j = old_to_new[d_.list.partner[e]];
            if (j == none) continue;
            nl.push_back(j);
            slot.push_back(d_.list.slot[e]);
          }
        start[k + 1] = static_cast<std::uint32_t>(nl.size());
      }
      d_.list.start.swap(start);
      d_.list.partner.swap(nl);
      d_.list.slot.swap(slot);
    }
    d_.list.transposed_start.assign(n + 1, 0);  // rebuilt at the build that follows
    d_.list.transposed.clear();
    d_.maps.set_rows(std::move(perm));
    d_.n = n;
  }
  std::fill(p.local.begin(), p.local.end(), 1);
  ghost_send_.assign(P, {});
  ghost_recv_.assign(P, {});
  for (int r = 0; r < P; ++r) {
    for (std::uint32_t t : sent[r]) ghost_send_[r].push_back(new_row_of(t));
    for (std::uint32_t t : received[r]) ghost_recv_[r].push_back(new_row_of(t));
  }
  // The bridges held here: those of the owned primaries (kept in place, with their stiffness,
  // or come in with an arrival) and those of ghosts with an owned second primary, in film order
  // (the per-primary bridge sums keep the film's order).
  if (bridges) {
    // What comes in: arrivals' bridges, the detached ones of primaries still owned, the ghosts'
    // with an owned partner; sorted by film index, merged with those kept in place.
    std::vector<FilmBridge> detached = std::move(d_.bridges.detached);
    d_.bridges.detached.clear();
    for (const FilmBridge& x : detached) {
      const std::uint32_t row = old_row_of(static_cast<std::uint32_t>(x.bridge.i));
      if (row != none && old_to_new[row] != none && p.owned[old_to_new[row]] &&
          arrival_of_row[row] == none)
        extra.push_back(x);
    }
    for (const FilmBridge& x : ghost_bridges) {
      const std::size_t j = d_.maps.engine_index(static_cast<std::size_t>(x.bridge.j));
      if (j != IndexMaps::npos && p.owned[j]) extra.push_back(x);
    }
    std::sort(extra.begin(), extra.end(),
              [](const FilmBridge& a, const FilmBridge& b) { return a.id < b.id; });
    // Kept in place: the bridges whose first primary stayed owned here (and did not arrive).
    // Into the kept buffers of the last build (swapped below): a build then neither allocates
    // nor page-faults (fresh buffers of this size cost 30 ms a build in page faults here).
    auto& state = scratch_.bridge;
    auto& stiffness = scratch_.stiffness;
    auto& bperm = scratch_.bperm;
    state.clear();
    stiffness.clear();
    bperm.clear();
    const std::size_t old_bridges = d_.bridges.state.size();
    state.reserve(old_bridges + extra.size());
    stiffness.reserve(old_bridges + extra.size());
    bperm.reserve(old_bridges + extra.size());
    auto keep = [&](SinterBridge b, std::size_t i, std::size_t j, std::uint32_t id,
                    const BridgeStiffness* k) {
      if (j == IndexMaps::npos || j == none) {
        // Its partner must be held here: it is, unless the bridge outgrew the ghost layer (a
        // broken one is kept aside in film indices: it only waits for the output).
        if (b.status != BridgeStatus::intact) {
          d_.bridges.detached.push_back({id, b});
          return;
        }
        throw DataError("step " + std::to_string(d_.step) + ": the bridge between particles " +
                        std::to_string(b.i) + " and " + std::to_string(b.j) +
                        " is longer than the ghost layer (" +
                        std::to_string(decomp_.ghost_width() * 1e9) +
                        " nm; on several ranks a bridge may reach 1.25 times the longest rest "
                        "length plus the skin)");
      }
      b.i = static_cast<std::int64_t>(i);
      b.j = static_cast<std::int64_t>(j);
      state.push_back(b);
      stiffness.push_back(k ? *k
                            : bridge_stiffness(d_.scene.bridge, b.bridge_radius, b.rest_length));
      bperm.push_back(id);
    };
    std::size_t e = 0;
    for (std::size_t b = 0; b <= old_bridges; ++b) {
      const std::uint32_t id =
          b < old_bridges ? static_cast<std::uint32_t>(d_.maps.bridge_film_index(b)) : 0xffffffffu;
      for (; e < extra.size() && extra[e].id < id; ++e) {
        const FilmBridge& x = extra[e];
        keep(x.bridge, d_.maps.engine_index(static_cast<std::size_t>(x.bridge.i)),
             d_.maps.engine_index(static_cast<std::size_t>(x.bridge.j)), x.id, nullptr);
      }
      if (b == old_bridges) break;
      const SinterBridge& br = d_.bridges.state[b];
      const auto i = static_cast<std::size_t>(br.i), j = static_cast<std::size_t>(br.j);
      if (i >= old_rows || old_to_new[i] == none || !p.owned[old_to_new[i]] ||
          arrival_of_row[i] != none)
        continue;  // not an owned primary's, or it came in with its arrival
      SinterBridge x = br;
      if (old_to_new[j] == none) {  // partner no longer held: in film indices
        x.i = film_of[i];
        x.j = film_of[j];
      }
      keep(x, old_to_new[i], old_to_new[j], id,
           d_.bridges.stiffness.size() == old_bridges ? &d_.bridges.stiffness[b] : nullptr);
    }
    std::sort(d_.bridges.detached.begin(), d_.bridges.detached.end(),
              [](const FilmBridge& a, const FilmBridge& b) {
                return std::make_pair(a.bridge.i, a.id) < std::make_pair(b.bridge.i, b.id);
              });
    d_.bridges.state.swap(state);
    d_.bridges.stiffness.swap(stiffness);
    d_.maps.bperm.swap(bperm);
    d_.bridges.build_incidence(d_.n);
    d_.bridges.force.assign(d_.bridges.state.size(), Vec3::Zero());
    d_.bridges.torque_i.assign(d_.bridges.state.size(), Vec3::Zero());
    d_.bridges.torque_j.assign(d_.bridges.state.size(), Vec3::Zero());
    d_.bridges.release_excess();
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
