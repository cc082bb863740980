#pragma once
// Where the engine's primaries live: in one process, or shared among the ranks of a distributed
// run. Everything that differs between the two is behind this interface, called by the engine at
// fixed points of a list build, a step and an output; the engine never asks which kind it has.
//   SerialDomain (domain.cpp): one process; every primary owned, nothing exchanged, reductions
//     are the values themselves.
//   ColumnDomain (common/src/dem/column_domain.hpp): the film cut into columns over the ranks of
//     a Communicator; ownership, migration with history, the ghost layer (halo), cross-rank
//     forces, load balance and the gather on rank 0.
// The calls are a few per step, outside the pair loop: one process pays a virtual call for each.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "filmdem/bridge_history.hpp"

namespace filmdem::dem {

class Communicator;
struct EngineData;
class Motion;
class ThreadBlocks;
struct ParticleStore;

class Domain {
 public:
  virtual ~Domain() = default;
  virtual bool is_root() const = 0;
  virtual bool distributed() const = 0;
  // Reductions over the ranks: the same bits on every rank.
  virtual double max(double x) const = 0;
  virtual void sum(std::vector<double>& values) const = 0;  // element-wise, in place
  // `terms` holds `width` values for each owned particle in engine order; the column sums over
  // all particles taken in film order (the order of one process), the same on every rank.
  virtual std::vector<double> sums_in_film_order(const std::vector<double>& terms,
                                                 int width) const = 0;

  // A list build: before the search (hand primaries that left to their owners with their
  // history, set up the ghosts, reorder), the mask of the primaries searched (null: all), the
  // blocks the search runs in, and after the list is built (history that arrived, the pairs
  // whose forces cross ranks).
  virtual void before_build() = 0;
  virtual const std::uint8_t* searched() const = 0;
  virtual const ThreadBlocks& search_blocks() const = 0;
  virtual void balance_search_blocks(int blocks) = 0;
  virtual void after_build() = 0;

  // Every step between builds: the ghosts' new state from their owners; after the force
  // evaluation, the forces computed here for primaries owned elsewhere and back.
  virtual void refresh_ghosts() = 0;
  virtual void exchange_forces() = 0;

  // Output: gather every primary's state on rank 0 (`full`: all that a checkpoint writes); the
  // contact history rows a file gets (rank 0, after a full gather).
  virtual void gather_to_root(bool full) = 0;
  virtual std::vector<double> contact_history_rows() const = 0;
  // Rank 0 of a distributed run, after gather_to_root(): the film's primaries in film order (the
  // state and output arrays) and its bridges in film indices; null elsewhere and in one process
  // (whose own arrays are in film order).
  virtual const ParticleStore* gathered() const = 0;
  virtual const std::vector<SinterBridge>* gathered_bridges() const = 0;

  // Distributed runs: rebalance the columns at a build when the busiest rank has this times the
  // mean load (`by_time`: weighted by each rank's measured compute time); a line on the
  // decomposition (empty in one process).
  virtual void set_rebalance_threshold(double threshold, bool by_time) = 0;
  virtual std::string report() const = 0;
};

// ColumnDomain for a communicator of several ranks, SerialDomain otherwise. Called by the engine
// once its particles, bridges and bodies are set up.
// One process's domain, or with a communicator of several ranks the columns (column_domain.hpp).
std::unique_ptr<Domain> make_domain(EngineData& data, Motion& motion,
                                    std::shared_ptr<Communicator> comm);

}  // namespace filmdem::dem
