#pragma once
// What the engine's parts share: the film's fixed data and the scene, every per-particle array,
// the neighbour list, the bridge set, the walls, the index maps of a distributed run and the
// blocks the passes run in. The engine, its domain (one process, or columns of ranks: domain.hpp)
// and its motion (free or rigid: motion.hpp) read and write these through this struct, by its
// public members and the few operations below; none reaches into another's private state.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "filmdem/bridge_history.hpp"
#include "filmdem/dem/contact_history.hpp"
#include "filmdem/dem/engine_checkpoint_rows.hpp"
#include "filmdem/dem/neighbour_list.hpp"
#include "filmdem/dem/pair_terms.hpp"
#include "filmdem/dem/particle_store.hpp"
#include "filmdem/dem/scene.hpp"
#include "filmdem/dem/sinter_bridge.hpp"
#include "filmdem/dem/thread_blocks.hpp"
#include "filmdem/film.hpp"

namespace filmdem::dem {

// A bridge in film indices with its index in the film's bridge list (what the messages of a
// distributed run carry).
struct FilmBridge {
  std::uint32_t id;
  SinterBridge bridge;
};

// The sinter bridges with what their loop needs: each bridge's state (in a file
// /connectivity/sinter_bridge_state), its stiffness, the incidence lists the per-particle sums
// walk, and each bridge's force and torques of the last evaluation.
struct BridgeSet {
  std::vector<SinterBridge> state;
  std::vector<BridgeStiffness> stiffness;
  // The bridges whose first primary is i (of_i, from of_i_start[i]) and whose second is j (of_j),
  // each in increasing bridge index: the per-particle sums' order.
  std::vector<std::uint32_t> of_i_start, of_i, of_j_start, of_j;
  std::vector<Vec3> force, torque_i, torque_j;
  // Distributed runs: broken bridges of primaries owned here whose partner is not held here, in
  // film indices by (first primary, id); they take no part in a step and wait for the output.
  std::vector<FilmBridge> detached;

  // Stiffness, incidence and load arrays for the bridges in `state`, among n primaries.
  void prepare(const SinterBridgeParams& params, std::size_t n);
  void build_incidence(std::size_t n);
  // Arrays whose capacity far exceeds their size let go of it (a distributed run's first build,
  // from the whole film's bridges to the rank's).
  void release_excess();
  // Elastic energy stored in the intact bridges whose first primary is owned here, J.
  double energy(const std::vector<std::uint8_t>& owned) const;
};

// Where each primary and bridge sits in the engine's arrays. One process keeps the film's order
// (the maps empty); a distributed run holds only the primaries held on the rank (owned and
// ghosts) and their bridges, each in film order, so that the maps are sorted and a film index is
// found by bisection: no rank keeps a table the size of the whole film.
struct IndexMaps {
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  // perm[k]: the film index at engine index k (increasing); bperm the same for bridges. Both are
  // used once `film_order` is false (a distributed run's rows: it may hold none).
  std::vector<std::uint32_t> perm, bperm;
  bool film_order = true;

  void set_rows(std::vector<std::uint32_t> films) {
    perm = std::move(films);
    film_order = false;
  }
  std::size_t film_index(std::size_t i) const { return film_order ? i : perm[i]; }
  // The engine index of film index g, npos where g is not held here.
  std::size_t engine_index(std::size_t g) const { return film_order ? g : find(perm, g); }
  std::size_t bridge_film_index(std::size_t b) const { return film_order ? b : bperm[b]; }
  std::size_t bridge_engine_index(std::size_t g) const { return film_order ? g : find(bperm, g); }
  static std::size_t find(const std::vector<std::uint32_t>& sorted, std::size_t g) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), g);
    return it != sorted.end() && *it == g ? static_cast<std::size_t>(it - sorted.begin()) : npos;
  }
};

// The two walls below and above the film (wall_contact.hpp): their heights and the upper one's
// velocity. The per-primary wall history lives in the particle store (it migrates with the
// primary); its checkpoint rows are written and read here.
struct Walls {
  double lower = 0, upper = 0;  // m
  double velocity = 0;          // of the upper wall, m/s

  // The scene's heights, else a margin below the film's lowest contact-sphere bottom and above
  // its highest top (the whole film's: film_share.hpp); heights an earlier stage recorded in the
  // film's observables win over the margins.
  void place(double lowest, double highest, const Film& film, const Scene& scene);

  // The primaries touching a wall, or with history left from touching it, as WallHistoryRow rows
  // in film order.
  // (`p` in the order of `maps`, a store in film order with empty maps.)
  static std::vector<double> rows(const ParticleStore& p, const IndexMaps& maps);
  // Rows of `v` into the store (rows of primaries not held here are skipped).
  static void apply_rows(const std::vector<double>& v, ParticleStore& p, const IndexMaps& maps);
};

struct EngineData {
  Film film;  // static data and provenance; positions are taken from the particle store
  Scene scene;
  std::size_t film_size = 0;     // primaries in the film
  std::size_t film_bridges = 0;  // sinter bridges in the film
  // Rows of the per-particle arrays: the primaries held here (owned or ghost); the whole film in
  // one process.
  std::size_t n = 0;
  double ghost_width = 0;   // distributed runs: the ghost layer's width, m
  ParticleStore particles;  // every per-particle array
  NeighbourList list{PairTerms::history_size};
  double list_cut_extra = 0;  // pair range beyond contact: table reach or contact offset
  BridgeSet bridges;
  Walls walls;
  IndexMaps maps;
  long step = 0, steps_at_start = 0;
  // Runs of owned primaries: every per-step pass. Thread t takes the chunks of its own block
  // first (balanced by list pairs at each build), then those left in the others.
  ThreadBlocks chunks;
  std::vector<double> thread_moved;  // per thread, scratch of the drift pass

  std::size_t film_index(std::size_t i) const { return maps.film_index(i); }
  std::size_t engine_index(std::size_t g) const { return maps.engine_index(g); }
  // Every chunk of the owned primaries: body(lo, hi, chunk, thread), once each.
  template <class Body>
  void for_blocks(Body&& body) const {
    chunks.for_each(body);
  }
  // Into the box along the periodic axes.
  void wrap(Vec3& x) const;
  // Squared minimum-image displacement of primary i since the last list build.
  double moved_since_build(std::size_t i) const {
    return squared_displacement(particles.position[i], particles.position_at_build[i],
                                PeriodicImage(film.box));
  }
  static double squared_displacement(const Vec3& x, const Vec3& at_build,
                                     const PeriodicImage& box) {
    Vec3 d = x - at_build;
    minimum_image(d, box);
    return d.squaredNorm();
  }
  // Work of primary i's rows per step (the weights of the thread blocks and of the columns).
  double particle_work(std::size_t i) const;
  // Blocks of the per-step passes: one per thread, but at least min_primaries_per_block held
  // primaries in each (fewer blocks on a small film: there the passes' start and join cost more
  // than a second thread saves, docs/performance.md "Small films and threads").
  int block_count() const;
  std::size_t min_primaries_per_block = 2048;
  // The per-step chunks balanced anew (after a build, or when the held set changed); returns
  // the block count, which the domain's search blocks follow.
  int balance_chunks();

  // Contact history (contact_history.hpp) in film indices: one pair's row if its slot keeps
  // any, every owned primary's rows in list order, and rows of `cols` columns (with or without
  // the flag) put into the slots of the current list.
  void add_contact_row(std::vector<double>& rows, std::size_t i, std::size_t j,
                       std::uint32_t slot) const;
  std::vector<double> contact_rows() const;
  void apply_contact_rows(const std::vector<double>& v, std::size_t cols);
  // A bridge in film indices, and back.
  SinterBridge bridge_in_film_indices(std::size_t b) const;
  void set_bridge_from_film_indices(std::size_t film_bridge, SinterBridge b);
};

}  // namespace filmdem::dem
