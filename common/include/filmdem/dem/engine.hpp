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
#include "filmdem/dem/motion.hpp"
#include "filmdem/dem/neighbour_list.hpp"
#include "filmdem/dem/particle_store.hpp"
#include "filmdem/dem/rigid_body.hpp"
#include "filmdem/dem/scene.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film.hpp"

namespace filmdem::dem {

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
  // Makes rank 0's arrays hold every primary's state (positions and velocities; with `full` all
  // that state() and checkpoint_state() write), before it writes a frame, a checkpoint or the
  // output. Collective.
  void gather_to_root(bool full) { domain_->gather_to_root(full); }
  // Rebalance the columns at a list build when the busiest rank has this times the mean load:
  // list work, with `by_time` weighted by feedback on each rank's measured compute time
  // (correct_rank_weights: a slower node or core gets less). Where the columns lie never changes
  // a result.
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
  long step_count() const { return step_; }
  double time() const { return time_; }
  // The time-step limit from the stiffest bridge and contact (2 sqrt(m/k)) and the Rayleigh step.
  double stability_limit() const;
  double rayleigh_step() const;
  // For the protocol and tests.
  void set_wall_velocity(double v) { wall_velocity_ = v; }
  double wall_velocity() const { return wall_velocity_; }
  void set_drag(double c) { drag_ = c; }
  double upper_wall() const { return wall_hi_; }
  double lower_wall() const { return wall_lo_; }
  void set_walls(double lo, double hi) {
    wall_lo_ = lo;
    wall_hi_ = hi;
  }
  // The arrays below are in the engine's order, which in a distributed run puts the primaries
  // held on this rank first (see film_order()); in one process it is the film's order.
  std::vector<Vec3>& positions() { return particles_.position; }
  std::vector<Vec3>& velocities() { return particles_.velocity; }
  std::vector<Vec3>& angular_velocities() { return particles_.angular_velocity; }
  const std::vector<Vec3>& positions() const { return particles_.position; }
  const std::vector<Vec3>& velocities() const { return particles_.velocity; }
  const std::vector<Vec3>& angular_velocities() const { return particles_.angular_velocity; }
  const std::vector<Vec3>& forces() const { return particles_.force; }
  const std::vector<Vec3>& torques() const { return particles_.torque; }
  const std::vector<SinterBridge>& bridge_state() const { return bridges_; }
  // The neighbour list with the loads and contact history of the last force evaluation (tests
  // compare the pair loop with the pair terms' composition through it).
  const NeighbourList& neighbour_list() const { return list_; }
  // A per-particle array of the engine in the film's order (a copy).
  std::vector<Vec3> film_order(const std::vector<Vec3>& a) const;
  // Particle i of the film from here on.
  double mass(std::size_t i) const { return particles_.mass[engine_index(i)]; }
  double inertia(std::size_t i) const { return particles_.inertia[engine_index(i)]; }
  // A frozen particle keeps its velocity and angular velocity (clamped supports, driven parts).
  void freeze(std::size_t i) { particles_.frozen[engine_index(i)] = 1; }
  // A constant external force on particle i (loads in tests and user scenes), N.
  void set_external_force(std::size_t i, const Vec3& f);
  // Elastic energy stored in the intact bridges, J (for energy-conservation checks).
  double bridge_energy() const;
  // Rigid-aggregate variant: the bodies (empty otherwise).
  const RigidBodies& bodies() const { return motion_->bodies(); }

 private:
  // The two kinds of domain read and write the arrays below (domain.hpp).
  friend class SerialDomain;
  friend class ColumnDomain;
  // And the two kinds of motion (motion.hpp).
  friend class FreeMotion;
  friend class RigidMotion;
  template <unsigned E>
  void pair_forces();
  template <std::size_t... I>
  static std::array<void (Engine::*)(), sizeof...(I)> pair_table(std::index_sequence<I...>);
  void dispatch_pair_forces();
  void compute_forces();       // every force and torque at the current state (list assumed fresh)
  template <bool Conventions>  // any of the authors' bridge conventions on
  void bridge_forces();
  void wall_forces();
  void build_neighbours();
  void create_bridges();
  void check_state() const;
  void wrap(Vec3& x) const;  // into the box along the periodic axes
  // Squared, minimum image; once per primary and step, so inline.
  double moved_since_build(std::size_t i) const {
    return squared_displacement(particles_.position[i], particles_.position_at_build[i], film_.box);
  }
  static double squared_displacement(const Vec3& x, const Vec3& at_build, const Box& box) {
    Vec3 d = x - at_build;
    minimum_image(d, box);
    return d.squaredNorm();
  }
  // Every per-particle loop gives thread t first the chunks of its own contiguous block of
  // particles (the blocks balanced by list pairs at each build): what a thread writes in one pass
  // it reads in the next from its own core's cache (docs/performance.md measures the
  // alternative, dynamic scheduling). A thread done with its block takes the chunks left in the
  // others, so that a core shared with another process (make -j) does not stall the pass. Which
  // thread computes a chunk never changes a result.
  void balance_blocks();
  // Every chunk of the owned primaries: body(lo, hi, chunk, thread), once each.
  template <class Body>
  void for_blocks(Body&& body) {
    chunks_.for_each(body);
  }
  bool restore(const Film& film);
  void load_contact_history(const Film& film);
  // ContactHistoryRow rows of `cols` columns (with or without the flag) into the slots of the
  // current list.
  void apply_contact_rows(const std::vector<double>& v, std::size_t cols);
  // Work of particle i's rows per step (the weights of the thread blocks and of the columns).
  double particle_work(std::size_t i) const;
  int block_count() const;
  // Distributed runs keep the primaries held here (owned and ghosts) in the first places of every
  // per-particle array (column_domain.hpp).
  // perm_[k] is the film index at engine index k; inv_ the reverse (both empty in one process).
  std::size_t film_index(std::size_t i) const { return perm_.empty() ? i : perm_[i]; }
  std::size_t engine_index(std::size_t g) const { return inv_.empty() ? g : inv_[g]; }
  // The same for bridges: those of held primaries first, in film order (bperm_, binv_).
  std::size_t bridge_film_index(std::size_t b) const { return bperm_.empty() ? b : bperm_[b]; }
  std::size_t bridge_engine_index(std::size_t g) const { return binv_.empty() ? g : binv_[g]; }
  // What a contact, a bridge and a wall contact carry to a file or another rank, in film indices.
  void add_contact_row(std::vector<double>& rows, std::size_t i, std::size_t j,
                       std::uint32_t slot) const;
  std::vector<double> contact_rows() const;  // rows of the owned primaries' lists, list order
  SinterBridge bridge_in_film_indices(std::size_t b) const;
  void set_bridge_from_film_indices(std::size_t film_bridge, SinterBridge b);
  void build_bridge_incidence();

  Film film_;  // static data and provenance; positions are taken from the arrays below
  Scene scene_;
  std::unique_ptr<AdhesionTable> table_;
  std::size_t n_ = 0;
  ParticleStore particles_;         // every per-particle array
  std::vector<double> hertz_coef_;  // per class pair: -F_nb(d_m) / delta0^1.5
  // The half neighbour list with its contact slots and their history (neighbour_list.hpp).
  static constexpr std::uint32_t no_slot = NeighbourList::no_slot;
  NeighbourList list_{PairTerms::history_size};
  double list_cut_extra_ = 0;  // pair range beyond contact: table reach or contact offset
  // Bridges.
  std::vector<SinterBridge> bridges_;
  std::vector<BridgeStiffness> bridge_k_;
  // The bridges whose first primary is i (bridges_of_i_, from bridges_of_i_start_[i]) and whose
  // second is j (bridges_of_j_), each in increasing bridge index: the per-particle sums' order.
  std::vector<std::uint32_t> bridges_of_i_start_, bridges_of_i_, bridges_of_j_start_, bridges_of_j_;
  std::vector<Vec3> bridge_force_, bridge_torque_i_, bridge_torque_j_;
  // Walls.
  double wall_lo_ = 0, wall_hi_ = 0, wall_velocity_ = 0, drag_ = 0;
  long step_ = 0;
  double time_ = 0;
  long builds_ = 0;
  ThreadBlocks chunks_;               // runs of owned primaries: every per-step pass
  std::vector<double> thread_moved_;  // per thread, scratch of step()
  long long bad_pair_ = -1, bad_slot_ = -1;
  bool restored_ = false;
  std::vector<std::pair<std::size_t, Vec3>> external_;
  // How the primaries move: on their own or as rigid bodies (motion.hpp).
  std::unique_ptr<Motion> motion_;
  // Which primaries are held and owned here, and what the other ranks send (domain.hpp).
  std::unique_ptr<Domain> domain_;
  std::vector<std::uint32_t> perm_, inv_, bperm_, binv_;  // index maps, written by the domain
  std::size_t local_count_ = 0;                           // primaries held (owned or ghost)
  long steps_at_start_ = 0;
};

}  // namespace filmdem::dem
