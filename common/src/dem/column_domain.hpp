#pragma once
// A distributed run's part of the engine (see domain.hpp). The film is divided into columns (see
// column_decomposition.hpp): every rank holds only the primaries it owns and its ghosts (the
// primaries of other columns within the ghost width), in the rows of the engine's arrays, in film
// order; it integrates the owned ones and computes each pair and bridge once, on the owner of its
// first primary (which keeps its history and sends the other primary's force and torque to that
// one's owner), and receives from their owners the state of the ghosts its lists read every step
// (of every ghost, with its properties and bridges, at a list build). Primaries move between
// ranks at list builds with their state, properties, and contact, bridge and wall history. Each
// owned primary's force is summed in the same order as in one process: a run gives the same
// trajectory whatever the number of ranks (the rigid variant to round-off: its body loads are
// summed over ranks). Rank 0 assembles the film for output in a store of its own.
//
// The engine's index maps (perm, bperm: sorted film indices of the rows and bridges) are written
// here only.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "filmdem/dem/column_decomposition.hpp"
#include "filmdem/dem/communicator.hpp"
#include "filmdem/dem/domain.hpp"
#include "filmdem/dem/particle_store.hpp"
#include "filmdem/dem/sinter_bridge.hpp"
#include "filmdem/dem/thread_blocks.hpp"

namespace filmdem::dem {

// The primaries a rank holds at the start of a run (film indices, increasing) and which of them
// it owns: those of its column and their ghosts under the cuts of the first list build.
struct InitialRows {
  std::vector<std::uint32_t> film_index;
  std::vector<std::uint8_t> owned;
};

class ColumnDomain final : public Domain {
 public:
  // The ghost layer's width from the whole film's largest contact radius, the pair range beyond
  // contact, the skin and the longest bridge.
  static double ghost_width(double largest_contact_radius, double cut_extra, double skin,
                            double longest_bridge);
  // Every rank's, from the whole film's positions at its first list build (rank 0 hands them
  // out: film_share.hpp). The cuts are those that build makes (its balance of the equal columns
  // by primary count, before any list exists), so that it moves no primary: the rows each rank
  // was given are the rows it keeps, with their history.
  static std::vector<InitialRows> initial_rows(const EngineData& d,
                                               const std::vector<Vec3>& positions, int ranks);
  // Assigns each primary to the column its centre lies in.
  // The domain of the engine's data; it tells the motion when the held primaries change.
  ColumnDomain(EngineData& data, Motion& motion, std::shared_ptr<Communicator> comm);

  bool is_root() const override { return comm_->root(); }
  bool distributed() const override { return true; }
  double max(double x) const override { return comm_->max(x); }
  void sum(std::vector<double>& values) const override { comm_->sum(values); }
  std::vector<double> sums_in_film_order(const std::vector<double>& terms,
                                         int width) const override;
  void before_build() override;
  const std::uint8_t* searched() const override;
  const ThreadBlocks& search_blocks() const override { return held_chunks_; }
  void balance_search_blocks(int blocks) override;
  void after_build() override;
  void refresh_ghosts() override;
  void exchange_forces() override;
  void gather_to_root(bool full) override;
  std::vector<double> contact_history_rows() const override { return gathered_rows_; }
  const ParticleStore* gathered() const override { return comm_->root() ? &gathered_ : nullptr; }
  const std::vector<SinterBridge>* gathered_bridges() const override {
    return comm_->root() ? &gathered_bridges_ : nullptr;
  }
  void set_rebalance_threshold(double threshold, bool by_time) override {
    rebalance_threshold_ = threshold;
    rebalance_by_time_ = by_time;
  }
  std::string report() const override;

 private:
  // At a list build: rebalance if needed, hand primaries that left the column to their new
  // owners with their history, and set up the ghosts (column_domain.cpp).
  void redistribute();
  void rebalance(double weight);
  // Migration, the new ghost layer and the held rows and bridges in film order (the arrays hold
  // the held primaries only).
  void relayout();
  // The owners' x, v, w to the ranks holding them as ghosts: all of them at a build, every step
  // those the lists read.
  void exchange_ghosts(const std::vector<std::vector<std::uint32_t>>& send,
                       const std::vector<std::vector<std::uint32_t>>& recv);
  // A pair across ranks is computed by the owner of its first primary (a bridge: of its i), which
  // sends the force and the other primary's torque to that one's owner: set up at each build,
  // exchanged every step between the force evaluation and the sums (column_exchange.cpp).
  void setup_cross_forces();

  EngineData& d_;
  Motion& motion_;
  std::shared_ptr<Communicator> comm_;
  ColumnDecomposition decomp_;
  ThreadBlocks held_chunks_;  // runs of held primaries: the neighbour search
  // Per rank: every ghost (sent at each build, for the neighbour search) and the ghosts the
  // receiver's lists read between builds (sent every step: about a tenth of them here).
  std::vector<std::vector<std::uint32_t>> ghost_send_, ghost_recv_;
  std::vector<std::vector<std::uint32_t>> ghost_step_send_, ghost_step_recv_;
  std::vector<std::vector<char>> ghost_out_, ghost_in_;
  // Per rank: list entries and bridges whose forces go there / come from there, in the order
  // both ranks agree on (film order of the first primary, then of the second; bridges: as sent).
  std::vector<std::vector<std::uint32_t>> cross_pair_send_, cross_pair_recv_;
  std::vector<std::vector<std::uint32_t>> cross_bridge_send_, cross_bridge_recv_;
  std::vector<std::vector<char>> cross_out_, cross_in_;
  std::vector<double> pending_rows_;   // contact history rows of primaries that arrived
  std::vector<double> gathered_rows_;  // rank 0: every rank's contact history rows, sorted
  // Rank 0: the film gathered for output (state and output arrays in film order) and its
  // bridges; the bridges of a scene without the bridges effect, which no step changes.
  ParticleStore gathered_;
  ParticleStore incoming_;  // a build's primaries that were not held here: arrivals, new ghosts
  // A build's targets for the bridge set and the carried list, kept from the last build.
  struct Scratch {
    std::vector<SinterBridge> bridge;
    std::vector<BridgeStiffness> stiffness;
    std::vector<std::uint32_t> bperm, start, partner, slot;
  } scratch_;
  std::vector<SinterBridge> gathered_bridges_, inert_bridges_;
  double rebalance_threshold_ = 1.1;
  bool rebalance_by_time_ = false;
  long redistributions_ = 0, rebalances_ = 0, migrated_ = 0;
  double imbalance_sum_ = 0, imbalance_max_ = 0;
  double redistribute_seconds_ = 0;  // spent in redistribute() (the per-build O(N) passes)
  // Load balance by time: the clock and waiting at the last build, this rank's compute time in the
  // current window, and per rank the weight of a unit of work (1: as fast as the others).
  double clock_at_build_ = 0, wait_at_build_ = 0, window_busy_ = 0;
  std::vector<double> weight_;
};

}  // namespace filmdem::dem
