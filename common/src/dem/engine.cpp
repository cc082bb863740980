#include "filmdem/dem/engine.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <type_traits>
#include <utility>

#include "column_domain.hpp"
#include "film_share.hpp"
#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/engine_checkpoint_rows.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

namespace {

// Whether the film continues a run exactly (its engine_state belongs to its step), and then the
// positions of its last list build, which the first build of the continuation uses; else the
// film's positions.
std::vector<Vec3> build_positions(const Film& film) {
  EngineContinuation cont;
  const auto st = film.extras.find(key::engine_state);
  const auto at = film.extras.find("engine_position_at_build");
  if (st == film.extras.end() || at == film.extras.end() ||
      !EngineContinuation::read(st->second.values, cont) || cont.step != film.step ||
      at->second.values.size() != 3 * film.size())
    return film.position;
  std::vector<Vec3> p(film.size());
  for (std::size_t g = 0; g < p.size(); ++g)
    p[g] =
        Vec3(at->second.values[3 * g], at->second.values[3 * g + 1], at->second.values[3 * g + 2]);
  return p;
}

}  // namespace

Engine::Engine(const Film& film, const Scene& scene, std::shared_ptr<Communicator> comm) : d_() {
  // What the output takes from the input besides the state, which the engine's arrays hold
  // (and the continuation data, which belongs to the input's step).
  d_.film.box = film.box;
  d_.film.step = film.step;
  d_.film.time = film.time;
  d_.film.observables = film.observables;
  d_.film.provenance = film.provenance;
  for (const auto& [name, x] : film.extras)
    if (name.rfind("engine_", 0) != 0 && name != key::contact_history) d_.film.extras[name] = x;
  d_.scene = scene;
  d_.scene.validate();
  if (d_.scene.aggregate_model != AggregateModel::elastic) d_.scene.effects &= ~effect::bridges;
  const bool rigid = d_.scene.aggregate_model == AggregateModel::rigid;
  const bool bridges = (d_.scene.effects & effect::bridges) != 0;
  const Box& box = d_.film.box;
  if (box.periodic[2]) throw DataError("z must not be periodic: films are open in z");
  // A distributed run of free primaries holds from the start only the primaries of its column
  // and their ghosts: rank 0 alone read the film (the others have its shell, film_share.hpp) and
  // hands each rank its share. The rigid variant's bodies are set up from the whole film, which
  // every rank then has: it starts with every primary and keeps its own at the first list build.
  const bool distributed = comm && comm->size() > 1;
  const bool selective = distributed && !rigid;
  // The adhesion table's classes, the contact radii, the ghost layer and the walls come from the
  // whole film (the same on every rank).
  const FilmFacts facts =
      selective ? share_facts(film, d_.scene, *comm) : film_facts(film, d_.scene);
  d_.film_size = facts.size;
  const bool adhesion = d_.scene.effects & (effect::capillary | effect::solvation);
  table_ = std::make_unique<AdhesionTable>(
      d_.scene.sizes, d_.scene.capillary, d_.scene.solvation, d_.scene.table, facts.classes,
      d_.scene.effects & effect::capillary, d_.scene.effects & effect::solvation);
  d_.list_cut_extra = adhesion ? table_->reach() : d_.scene.sizes.contact_offset;
  FilmShare share;
  if (distributed) {
    double longest = 0;  // the longest bridge: the film's, or the longest that can be created
    if (bridges)
      longest = facts.bridges ? facts.longest_bridge
                              : 2 * d_.scene.bridge.create_factor * facts.largest_radius;
    d_.ghost_width = ColumnDomain::ghost_width(facts.largest_contact_radius, d_.list_cut_extra,
                                               d_.scene.skin, longest);
    if (selective)
      share = scatter_shares(
          film, [&] { return ColumnDomain::initial_rows(d_, build_positions(film), comm->size()); },
          *comm);
  }
  // Row k of the input is the engine's row k: the share, or the whole film.
  const Film& input = selective ? share.rows : film;
  // The per-primary data of the film that the output writes (and the rigid bodies read): rank 0
  // alone writes.
  if (!selective || comm->root()) {
    d_.film.radius = film.radius;
    d_.film.aggregate = film.aggregate;
    d_.film.id = film.id;
    d_.film.orientation = film.orientation;
  }
  d_.n = input.size();
  if (selective) d_.maps.set_rows(share.held.film_index);
  // Every array of the store, zeroed; then what the film and the scene give.
  d_.particles.size_for(d_.n, d_.scene.effects & effect::walls);
  for (std::size_t k = 0; k < d_.n; ++k) {
    d_.particles.position[k] = input.position[k];
    if (!input.velocity.empty()) d_.particles.velocity[k] = input.velocity[k];
    if (!input.angular_velocity.empty())
      d_.particles.angular_velocity[k] = input.angular_velocity[k];
    d_.particles.radius[k] = input.radius[k];
    const double d = 2 * d_.particles.radius[k];
    d_.particles.contact_radius[k] = 0.5 * d_.scene.sizes.contact_diameter(d);
    d_.particles.mass[k] =
        d_.scene.sizes.density * 4.0 / 3.0 * M_PI * std::pow(d_.particles.contact_radius[k], 3);
    d_.particles.kick_per_force[k] = 0.5 * d_.scene.dt / d_.particles.mass[k];
    d_.particles.kick_per_torque[k] = 0.5 * d_.scene.dt / d_.particles.inertia(k);
    d_.particles.size_class[k] = table_->classify(d);
  }
  const int pairs = table_->classes() * (table_->classes() + 1) / 2;
  hertz_coef_.resize(pairs);
  const double d0 = d_.scene.sizes.contact_offset;
  for (int k = 0; k < pairs; ++k)
    hertz_coef_[k] =
        hertz_constant(d_.scene.params<HertzRepulsion>(), table_->contact_force(k), d0);
  drag_ = (d_.scene.effects & effect::drag) ? d_.scene.drag_coefficient : 0.0;
  d_.walls.velocity = d_.scene.wall_upper_velocity;
  if (d_.scene.effects & effect::walls) d_.walls.place(facts.lowest, facts.highest, film, d_.scene);
  d_.step = film.step;
  d_.steps_at_start = d_.step;
  time_ = film.time;
  d_.film_bridges = facts.bridges;
  // Without the effect the film's bridges are kept for the output unchanged (on several ranks
  // by rank 0 alone).
  if (!bridges) {
    if (!distributed || comm->root()) d_.bridges.state = film.bridges;
  } else if (facts.bridges == 0) {
    create_bridges(input, facts.largest_radius, selective ? &share.held : nullptr,
                   selective ? comm.get() : nullptr);
  } else if (!selective) {
    d_.bridges.state = film.bridges;
  } else {
    // Those of the owned primaries, with the partner held (else, in film indices, aside: the
    // first list build refuses an intact one that outgrew the ghost layer), and of the ghosts.
    for (std::size_t q = 0; q < input.bridges.size(); ++q) {
      SinterBridge b = input.bridges[q];
      const std::uint32_t id = share.bridge_id[q];
      const std::size_t i = d_.engine_index(static_cast<std::size_t>(b.i)),
                        j = d_.engine_index(static_cast<std::size_t>(b.j));
      if (i == IndexMaps::npos) continue;
      if (j == IndexMaps::npos) {
        if (share.held.owned[i]) d_.bridges.detached.push_back({id, b});
        continue;
      }
      b.i = static_cast<std::int64_t>(i);
      b.j = static_cast<std::int64_t>(j);
      d_.bridges.state.push_back(b);
      d_.maps.bperm.push_back(id);
    }
    std::sort(d_.bridges.detached.begin(), d_.bridges.detached.end(),
              [](const FilmBridge& a, const FilmBridge& b) {
                return std::make_pair(a.bridge.i, a.id) < std::make_pair(b.bridge.i, b.id);
              });
  }
  if (bridges) d_.bridges.prepare(d_.scene.bridge, d_.n);
  motion_ = make_motion(d_, d_.scene.aggregate_model == AggregateModel::rigid);
  if (selective)
    std::copy(share.held.owned.begin(), share.held.owned.end(), d_.particles.owned.begin());
  else
    std::fill(d_.particles.owned.begin(), d_.particles.owned.end(), 1);
  std::fill(d_.particles.local.begin(), d_.particles.local.end(), 1);
  domain_ = make_domain(d_, *motion_, std::move(comm));
  motion_->attach(*domain_);
  const bool restored = restore(input);
  if (!restored) {
    motion_->start();
    build_neighbours();
  }
  // The input's rows are the engine's until here: the first build kept every rank's rows
  // (ColumnDomain::initial_rows), which the history rows below and the restore rely on.
  if (selective && d_.maps.perm != share.held.film_index)
    throw DataError(
        "the first list build moved primaries between ranks: is the film's continuation data "
        "(/filmdem/engine_*) incomplete? Without it the film starts afresh");
  if (!restored) {
    load_contact_history(input);
    compute_forces();
  }
  motion_->forces_ready();
}

void Engine::load_contact_history(const Film& film) {
  auto hist = film.extras.find(key::contact_history);
  if (hist == film.extras.end() || hist->second.dims.size() != 2) return;
  const auto cols = static_cast<std::size_t>(hist->second.dims[1]);
  const std::size_t width = d_.list.history_width;
  if (cols != ContactHistoryRow::columns(width) &&
      cols != ContactHistoryRow::columns_without_flag(width))
    return;
  d_.apply_contact_rows(hist->second.values, cols);
}

bool Engine::restore(const Film& film) {
  const auto n = static_cast<std::int64_t>(d_.n);  // the input's rows are the engine's
  auto get = [&](const char* name, std::int64_t rows, std::int64_t cols) -> const Film::Extra* {
    auto it = film.extras.find(name);
    if (it == film.extras.end()) return nullptr;
    const auto& x = it->second;
    if (x.dims.size() != 2 || (rows >= 0 && x.dims[0] != rows) || x.dims[1] != cols ||
        x.values.size() != static_cast<std::size_t>(x.dims[0] * x.dims[1]))
      return nullptr;
    return &x;
  };
  auto st = film.extras.find(key::engine_state);
  EngineContinuation cont;
  if (st == film.extras.end() || !EngineContinuation::read(st->second.values, cont)) return false;
  // A film edited after it was written (other step, other size) is started afresh.
  if (static_cast<std::int64_t>(cont.step) != film.step) return false;
  // Every checkpointed array of the store must be there, with a row per primary.
  bool complete = true;
  d_.particles.for_each([&](const auto&, const ParticleField& field) {
    if (field.checkpointed && !get((std::string("engine_") + field.name).c_str(), n, 3))
      complete = false;
  });
  const auto* wx =
      get(key::engine_wall_history, -1, static_cast<std::int64_t>(WallHistoryRow::columns));
  if (!complete) return false;
  if ((d_.scene.effects & effect::walls) && !wx) return false;
  if (!motion_->restore(film)) return false;
  d_.particles.for_each([&](auto& a, const ParticleField& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::vector<Vec3>>) {
      if (!field.checkpointed) return;
      const auto& v = get((std::string("engine_") + field.name).c_str(), n, 3)->values;
      for (std::size_t i = 0; i < d_.n; ++i) a[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
  });
  // The neighbour list exactly as it was last built (positions then were already wrapped), then
  // the film's positions (the engine's arrays held them until here).
  d_.particles.position = d_.particles.position_at_build;
  build_neighbours();
  for (std::size_t k = 0; k < d_.n; ++k) d_.particles.position[k] = film.position[k];
  load_contact_history(film);
  if ((d_.scene.effects & effect::walls) && wx)
    Walls::apply_rows(wx->values, d_.particles, d_.maps);
  // A stage that switches drag on or off: the stored forces carry the old drag term.
  const double old_drag = cont.drag;
  if (old_drag != drag_)
    for (std::size_t i = 0; i < d_.n; ++i) {
      d_.particles.force[i] += (old_drag - drag_) * d_.particles.velocity[i];
      d_.particles.torque[i] += (old_drag - drag_) * d_.particles.contact_radius[i] *
                                d_.particles.contact_radius[i] * d_.particles.angular_velocity[i];
    }
  if (d_.scene.effects & effect::walls) {
    d_.walls.lower = cont.wall_lower;
    d_.walls.upper = cont.wall_upper;
  }
  restored_ = true;
  return true;
}

Engine::~Engine() = default;

const ParticleStore& Engine::output() const {
  const ParticleStore* g = domain_->gathered();
  return g ? *g : d_.particles;
}

void Engine::balance_blocks() {
  domain_->balance_search_blocks(d_.balance_chunks());
}

void Engine::build_neighbours() {
  const Box& box = d_.film.box;
  for (std::size_t i = 0; i < d_.n; ++i) d_.wrap(d_.particles.position[i]);
  domain_->before_build();
  double rmax = 0;
  for (double r : d_.particles.contact_radius) rmax = std::max(rmax, r);
  const double cut = 2 * rmax + d_.list_cut_extra + d_.scene.skin;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k] && box.edges[k] < 2 * cut)
      throw DataError("the periodic box (" + length_text(box.edges[k]) + " along " +
                      std::string(1, "xyz"[k]) +
                      ") is narrower than twice the interaction range (" + length_text(cut) +
                      ": the largest contact diameter, adhesion reach and skin)");
  // Entries (j << 1) | near, near: closer than contact + skin, so the pair may touch before the
  // next rebuild (each particle moves less than half the skin until then).
  const CellList cells(d_.particles.position, box, cut, domain_->searched(),
                       d_.particles.contact_radius.data());
  if (d_.chunks.empty()) balance_blocks();  // the first build
  const std::uint32_t* body = motion_->body_of();
  // Ghosts' rows too: they index the pairs whose forces their owners send.
  d_.list.build(
      d_.n, domain_->search_blocks(),
      [&](std::size_t i, std::vector<std::uint32_t>& buf) FILMDEM_CPU_CLONES {
        // Locals, not loaded again after each push_back (CellList::visit_pairs_of says why).
        const std::uint32_t* const body_of = body;
        const std::uint8_t* const owned = d_.particles.owned.data();
        const double* const contact_radius = d_.particles.contact_radius.data();
        const double rci = contact_radius[i], cut_extra = d_.list_cut_extra, skin = d_.scene.skin;
        const bool owned_i = owned[i];
        cells.visit_in_range_of(i, rci, cut_extra, skin, [&](std::uint32_t j, double r2) {
          // Within a rigid body contacts are internal forces: they would cancel, so they are left
          // out.
          if (body_of && body_of[i] == body_of[j]) return;
          if (!owned_i && !owned[j]) return;  // two ghosts: their owners compute the pair
          const double near = rci + contact_radius[j] + skin;
          buf.push_back(static_cast<std::uint32_t>(j << 1) | (r2 < near * near ? 1u : 0u));
        });
      });
  d_.particles.position_at_build = d_.particles.position;
  ++builds_;
  balance_blocks();
  domain_->after_build();
}

void Engine::check_state() const {
  for (std::size_t i = 0; i < d_.n; ++i)
    if (d_.particles.owned[i] &&
        (!d_.particles.position[i].allFinite() || !d_.particles.velocity[i].allFinite() ||
         !d_.particles.angular_velocity[i].allFinite()))
      throw DataError("step " + std::to_string(d_.step) + ": particle " +
                      std::to_string(d_.film_index(i)) +
                      " has a non-finite position or velocity (unstable: reduce dt?)");
  for (std::size_t i = 0; i < d_.n; ++i)
    if (d_.particles.owned[i] && d_.particles.velocity[i].norm() > d_.scene.max_speed)
      throw DataError("step " + std::to_string(d_.step) + ": particle " +
                      std::to_string(d_.film_index(i)) + " moves at " +
                      std::to_string(d_.particles.velocity[i].norm()) +
                      " m/s, beyond max-speed (unstable: reduce dt?)");
  for (std::size_t i = 0; i < d_.n; ++i)
    for (std::uint32_t k = d_.list.start[i]; k < d_.list.start[i + 1]; ++k) {
      if (d_.list.slot[k] == no_slot || !d_.list.in_contact[d_.list.slot[k]] ||
          !d_.particles.owned[i])
        continue;
      const std::uint32_t j = d_.list.partner[k];
      Vec3 d = d_.particles.position[i] - d_.particles.position[j];
      minimum_image(d, d_.film.box);
      const double overlap =
          d_.particles.contact_radius[i] + d_.particles.contact_radius[j] - d.norm();
      const double limit = d_.scene.max_overlap *
                           std::min(d_.particles.contact_radius[i], d_.particles.contact_radius[j]);
      if (overlap > limit)
        throw OverlapError("step " + std::to_string(d_.step) + ": particles " +
                           std::to_string(d_.film_index(i)) + " and " +
                           std::to_string(d_.film_index(j)) + " overlap by " +
                           std::to_string(overlap * 1e9) + " nm, beyond max-overlap " +
                           std::to_string(limit * 1e9) + " nm (unstable?)");
    }
}

void Engine::step() {
  const double dt = d_.scene.dt;
  if (d_.chunks.blocks() != d_.block_count())
    balance_blocks();  // the thread count changed since the last build
  const double moved = domain_->max(motion_->kick_drift(dt));
  d_.walls.upper += dt * d_.walls.velocity;
  time_ += dt;
  ++d_.step;
  if (4 * moved > d_.scene.skin * d_.scene.skin)
    build_neighbours();
  else
    domain_->refresh_ghosts();
  compute_forces();
  motion_->kick(dt);
  if (d_.step % 1000 == 0) check_state();
}

void Engine::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
  check_state();
}

double Engine::rayleigh_step() const {
  // Rayleigh step with the bridge material's shear modulus (model notes sec. 5).
  const double G = d_.scene.bridge.shear_modulus(), nu = d_.scene.bridge.poisson_ratio;
  double rmin = 1e300;
  for (double r : d_.particles.contact_radius) rmin = std::min(rmin, r);
  rmin = -domain_->max(-rmin);  // over the ranks' primaries
  return M_PI * rmin * std::sqrt(d_.scene.sizes.density / G) / (0.1631 * nu + 0.8766);
}

double Engine::stability_limit() const {
  double limit = 1e300;
  // Bridges: axial spring on the reduced mass, and the rotational springs on the moment of inertia.
  for (std::size_t b = 0; b < d_.bridges.state.size(); ++b) {
    if (d_.bridges.state[b].status != BridgeStatus::intact) continue;
    const auto i = static_cast<std::size_t>(d_.bridges.state[b].i),
               j = static_cast<std::size_t>(d_.bridges.state[b].j);
    const double m =
        d_.particles.mass[i] * d_.particles.mass[j] / (d_.particles.mass[i] + d_.particles.mass[j]);
    const double I = std::min(d_.particles.inertia(i), d_.particles.inertia(j));
    const auto& k = d_.bridges.stiffness.empty()
                        ? bridge_stiffness(d_.scene.bridge, d_.bridges.state[b].bridge_radius,
                                           d_.bridges.state[b].rest_length)
                        : d_.bridges.stiffness[b];
    const double l = 0.5 * d_.bridges.state[b].rest_length;
    limit = std::min({limit, 2 * std::sqrt(m / k.normal),
                      2 * std::sqrt(I / (k.bend + k.shear * l * l)), 2 * std::sqrt(I / k.twist)});
  }
  // Contacts: the Hertz tangent stiffness at the nominal overlap of the stiffest class pair.
  double mmin = 1e300;
  for (double m : d_.particles.mass) mmin = std::min(mmin, m);
  const double d0 = d_.scene.sizes.contact_offset;
  for (double c : hertz_coef_)
    limit = std::min(limit, 2 * std::sqrt(0.5 * mmin / (1.5 * std::fabs(c) * std::sqrt(d0))));
  return -domain_->max(-limit);  // over the ranks' primaries and bridges
}

}  // namespace filmdem::dem
