#pragma once
// The DEM engine: velocity Verlet for translation and rotation of spheres, a half neighbour list
// with skin (rebuilt on displacement, contact history carried over), periodic x and y, and the
// pair loop instantiated for the scene's set of pair effects. Forces are deterministic whatever
// the thread count: every pair and bridge writes its own slot, and each particle then sums its
// slots in a fixed order.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "filmdem/dem/communicator.hpp"
#include "filmdem/dem/contact_history.hpp"
#include "filmdem/dem/domain.hpp"
#include "filmdem/dem/engine_data.hpp"
#include "filmdem/dem/motion.hpp"
#include "filmdem/dem/neighbour_list.hpp"
#include "filmdem/dem/particle_store.hpp"
#include "filmdem/dem/rigid_body.hpp"
#include "filmdem/dem/scene.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film.hpp"

namespace filmdem::dem {

struct InitialRows;

// A run stopped because two particles overlap beyond max-overlap (often: a load the film cannot
// carry, or an unstable time step).
struct OverlapError : DataError {
  using DataError::DataError;
};

struct Observables {
  long step = 0;
  double time = 0;
  double kinetic_energy = 0;                // translational + rotational, J
  double coordination = 0;                  // mean number of overlapping contacts per particle
  double wall_lower = 0, wall_upper = 0;    // wall heights, m
  double force_lower = 0, force_upper = 0;  // sum of normal wall forces, N
  double pressure_lower = 0, pressure_upper = 0;  // force / (L_x L_y), Pa
  double film_height = 0;                         // highest primary top (nominal radius), m
  double porosity_walls = 0;                      // 1 - V_p / (A gap)
  double porosity_film = 0;  // 1 - V_p / (A (film top - film bottom)), nominal radii
  long bridges_intact = 0, bridges_broken_normal = 0, bridges_broken_tangential = 0;
};

class Engine {
 public:
  // Bridges are created from aggregate labels if the scene has them and the film has none.
  // A film written by checkpoint_state() (same step) is continued exactly: forces, neighbour
  // list, wall and contact history are restored instead of recomputed, so a run split at any
  // step gives the bits of an unsplit one.
  //
  // With a communicator of several ranks the film is shared among them (domain.hpp and
  // common/src/dem/column_domain.hpp): a run gives the same trajectory whatever the number of
  // ranks (the rigid variant to round-off: its body loads are summed over ranks).
  Engine(const Film& film, const Scene& scene, std::shared_ptr<Communicator> comm = nullptr);
  ~Engine();
  // Distributed runs (all trivially true / no-ops in one process).
  bool is_root() const { return domain_->is_root(); }
  bool distributed() const { return domain_->distributed(); }
  bool any_rank(bool flag) const { return domain_->max(flag ? 1.0 : 0.0) > 0; }
  // Gathers every primary's state on rank 0 (positions and velocities; with `full` all that
  // state() and checkpoint_state() write) into output(), before it writes a frame, a checkpoint
  // or the output. Collective.
  void gather_to_root(bool full) { domain_->gather_to_root(full); }
  // Rebalance the columns at a list build when the busiest rank has this times the mean load:
  // list work, with `by_time` weighted by feedback on each rank's measured compute time
  // (correct_rank_weights: a slower node or core gets less). Where the columns lie never changes
  // a result.
  // Thread blocks of at least this many held primaries (engine_data.hpp); results do not
  // depend on it, the speed does.
  void set_min_primaries_per_block(std::size_t n) {
    d_.min_primaries_per_block = n;  // the next step re-cuts the blocks
  }
  void set_rebalance_threshold(double t, bool by_time = false) {
    domain_->set_rebalance_threshold(t, by_time);
  }
  // One line on the decomposition: ranks, columns, ghosts, imbalance, rebalances, exchange volume.
  // Collective; empty in one process.
  std::string parallel_report() const { return domain_->report(); }
  void step();
  void run(long steps);
  Observables observe() const;
  Film state() const;  // the current state as a film (for output)
  // state() plus what an exact continuation needs (engine_* extras, see docs/file-format.md).
  Film checkpoint_state() const;
  bool restored() const { return restored_; }
  long neighbour_builds() const { return builds_; }  // for benchmarks
  long step_count() const { return d_.step; }
  double time() const { return time_; }
  // The time-step limit from the stiffest intact bridge and contact (2 sqrt(m/k)) and the
  // Rayleigh step (collective).
  double stability_limit() const;
  double rayleigh_step() const;
  // For the protocol and tests.
  void set_wall_velocity(double v) { d_.walls.velocity = v; }
  double wall_velocity() const { return d_.walls.velocity; }
  void set_drag(double c) { drag_ = c; }
  double upper_wall() const { return d_.walls.upper; }
  double lower_wall() const { return d_.walls.lower; }
  void set_walls(double lo, double hi) {
    d_.walls.lower = lo;
    d_.walls.upper = hi;
  }
  // The arrays below are in the engine's order: in one process the film's; in a distributed run
  // the primaries held on this rank only, in film order.
  std::vector<Vec3>& positions() { return d_.particles.position; }
  std::vector<Vec3>& velocities() { return d_.particles.velocity; }
  std::vector<Vec3>& angular_velocities() { return d_.particles.angular_velocity; }
  const std::vector<Vec3>& positions() const { return d_.particles.position; }
  const std::vector<Vec3>& velocities() const { return d_.particles.velocity; }
  const std::vector<Vec3>& angular_velocities() const { return d_.particles.angular_velocity; }
  const std::vector<Vec3>& forces() const { return d_.particles.force; }
  const std::vector<Vec3>& torques() const { return d_.particles.torque; }
  const std::vector<SinterBridge>& bridge_state() const { return d_.bridges.state; }
  // The neighbour list with the loads and contact history of the last force evaluation (tests
  // compare the pair loop with the pair terms' composition through it).
  const NeighbourList& neighbour_list() const { return d_.list; }
  // Every primary in film order, for output: the engine's own arrays in one process, rank 0's
  // gathered film (after gather_to_root()) in a distributed run.
  const ParticleStore& output() const;
  // Particle i of the film from here on (a distributed run: held on this rank).
  double mass(std::size_t i) const { return d_.particles.mass[d_.engine_index(i)]; }
  double inertia(std::size_t i) const { return d_.particles.inertia(d_.engine_index(i)); }
  // A frozen particle keeps its velocity and angular velocity (clamped supports, driven parts).
  // (Set before the first step: on several ranks it travels with the primary from there.)
  void freeze(std::size_t i) {
    const std::size_t k = d_.engine_index(i);
    if (k < d_.n) d_.particles.frozen[k] = 1;
  }
  // A constant external force on particle i (loads in tests and user scenes), N.
  void set_external_force(std::size_t i, const Vec3& f);
  // Elastic energy stored in the intact bridges, J (for energy-conservation checks; collective).
  double bridge_energy() const;
  // Rigid-aggregate variant: the bodies (empty otherwise).
  const RigidBodies& bodies() const { return motion_->bodies(); }

 private:
  // The bridges of a chunk of rows, computed by the pair loop's thread after the chunk's pairs
  // (one parallel region for both; null without bridges).
  using BridgeBlock = void (Engine::*)(std::size_t, std::size_t);
  template <unsigned E>
  void pair_forces(BridgeBlock bridges);
  template <std::size_t... I>
  static std::array<void (Engine::*)(BridgeBlock), sizeof...(I)> pair_table(
      std::index_sequence<I...>);
  void dispatch_pair_forces(BridgeBlock bridges);
  void compute_forces();  // every force and torque at the current state (list assumed fresh)
  // The bridges whose i lies in [lo, hi): our law, and the law under the authors' conventions.
  void bridge_block(std::size_t lo, std::size_t hi);
  void bridge_block_conventions(std::size_t lo, std::size_t hi);
  void build_neighbours();
  // Bridges from the aggregate labels of `input` (row k: the engine's row k), between primaries
  // closer than create_factor x the sum of their radii (rmax: the whole film's largest radius);
  // with `held` (a distributed run's first rows) only those of the owned primaries, numbered as
  // in the whole film over the ranks of `comm`.
  void create_bridges(const Film& input, double rmax, const InitialRows* held,
                      const Communicator* comm);
  void check_state() const;
  // Every per-particle loop gives thread t first the chunks of its own contiguous block of
  // particles (the blocks balanced by list pairs at each build): what a thread writes in one pass
  // it reads in the next from its own core's cache (docs/performance.md measures the
  // alternative, dynamic scheduling). A thread done with its block takes the chunks left in the
  // others, so that a core shared with another process (make -j) does not stall the pass. Which
  // thread computes a chunk never changes a result. The domain's search blocks follow.
  void balance_blocks();
  bool restore(const Film& film);
  void load_contact_history(const Film& film);

  // What the parts share (engine_data.hpp): film, scene, particle store, neighbour list,
  // bridges, walls, index maps, blocks.
  EngineData d_;
  std::unique_ptr<AdhesionTable> table_;
  std::vector<double> hertz_coef_;  // per class pair: -F_nb(d_m) / delta0^1.5
  static constexpr std::uint32_t no_slot = NeighbourList::no_slot;
  double drag_ = 0;
  double time_ = 0;
  long builds_ = 0;
  long long bad_pair_ = -1, bad_slot_ = -1;
  bool restored_ = false;
  std::vector<std::pair<std::size_t, Vec3>> external_;
  // How the primaries move: on their own or as rigid bodies (motion.hpp).
  std::unique_ptr<Motion> motion_;
  // Which primaries are held and owned here, and what the other ranks send (domain.hpp).
  std::unique_ptr<Domain> domain_;
};

}  // namespace filmdem::dem
