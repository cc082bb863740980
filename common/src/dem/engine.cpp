#include "filmdem/dem/engine.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <type_traits>
#include <utility>

#include "filmdem/dem/engine_checkpoint_rows.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/memory_limit.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

Engine::Engine(const Film& film, const Scene& scene, std::shared_ptr<Communicator> comm)
    : film_(film), scene_(scene) {
  scene_.validate();
  if (scene_.aggregate_model != AggregateModel::elastic) scene_.effects &= ~effect::bridges;
  n_ = film.size();
  if (n_ == 0) throw DataError("the film has no particles");
  const Box& box = film_.box;
  if (box.periodic[2]) throw DataError("z must not be periodic: films are open in z");
  // Every array of the store, zeroed; then what the film and the scene give.
  particles_.size_for(n_, scene_.effects & effect::walls);
  particles_.position = film.position;
  if (!film.velocity.empty()) particles_.velocity = film.velocity;
  if (!film.angular_velocity.empty()) particles_.angular_velocity = film.angular_velocity;
  particles_.radius = film.radius;
  std::vector<double> diameters(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const double d = 2 * particles_.radius[i];
    if (scene_.sizes.core_diameter(d) <= 0)
      throw DataError("particle " + std::to_string(i) + ": diameter " + length_text(d) +
                      " is below the core offset " + length_text(scene_.sizes.core_offset) +
                      " (the model is valid for TiO2 primaries of 5-20 nm)");
    particles_.contact_radius[i] = 0.5 * scene_.sizes.contact_diameter(d);
    particles_.mass[i] =
        scene_.sizes.density * 4.0 / 3.0 * M_PI * std::pow(particles_.contact_radius[i], 3);
    particles_.inertia[i] =
        0.4 * particles_.mass[i] * particles_.contact_radius[i] * particles_.contact_radius[i];
    diameters[i] = d;
  }
  const bool adhesion = scene_.effects & (effect::capillary | effect::solvation);
  table_ = std::make_unique<AdhesionTable>(
      scene_.sizes, scene_.capillary, scene_.solvation, scene_.table, diameters,
      scene_.effects & effect::capillary, scene_.effects & effect::solvation);
  for (std::size_t i = 0; i < n_; ++i)
    particles_.size_class[i] = table_->classify(2 * particles_.radius[i]);
  const int pairs = table_->classes() * (table_->classes() + 1) / 2;
  hertz_coef_.resize(pairs);
  const double d0 = scene_.sizes.contact_offset;
  for (int k = 0; k < pairs; ++k)
    hertz_coef_[k] = hertz_constant(scene_.params<HertzRepulsion>(), table_->contact_force(k), d0);
  list_cut_extra_ = adhesion ? table_->reach() : scene_.sizes.contact_offset;
  drag_ = (scene_.effects & effect::drag) ? scene_.drag_coefficient : 0.0;
  wall_velocity_ = scene_.wall_upper_velocity;
  if (scene_.effects & effect::walls) {
    if (scene_.wall_lower == 0 && scene_.wall_upper == 0) {
      double lo = 1e300, hi = -1e300;
      for (std::size_t i = 0; i < n_; ++i) {
        lo = std::min(lo, particles_.position[i].z() - particles_.contact_radius[i]);
        hi = std::max(hi, particles_.position[i].z() + particles_.contact_radius[i]);
      }
      wall_lo_ = lo - scene_.wall_gap_margin;
      wall_hi_ = hi + scene_.wall_gap_margin;
    } else {
      wall_lo_ = scene_.wall_lower;
      wall_hi_ = scene_.wall_upper;
    }
    // Walls carried in the film by an earlier stage win over the defaults.
    auto lo = film.observables.find(key::wall_lower_position),
         hi = film.observables.find(key::wall_upper_position);
    // (A stage without walls records both at 0: those are not walls.)
    if (scene_.wall_lower == 0 && scene_.wall_upper == 0 && lo != film.observables.end() &&
        hi != film.observables.end() && !lo->second.value.empty() && !hi->second.value.empty() &&
        hi->second.value.back() > lo->second.value.back()) {
      wall_lo_ = lo->second.value.back();
      wall_hi_ = hi->second.value.back();
    }
  }
  step_ = film.step;
  steps_at_start_ = step_;
  time_ = film.time;
  if (scene_.effects & effect::bridges) {
    bridges_ = film.bridges;
    if (bridges_.empty()) create_bridges();
    bridge_k_.resize(bridges_.size());
    for (std::size_t b = 0; b < bridges_.size(); ++b)
      bridge_k_[b] =
          bridge_stiffness(scene_.bridge, bridges_[b].bridge_radius, bridges_[b].rest_length);
    build_bridge_incidence();
    bridge_force_.assign(bridges_.size(), Vec3::Zero());
    bridge_torque_i_.assign(bridges_.size(), Vec3::Zero());
    bridge_torque_j_.assign(bridges_.size(), Vec3::Zero());
  } else {
    bridges_ = film.bridges;  // kept in the output unchanged
  }
  motion_ = make_motion(*this, scene_.aggregate_model == AggregateModel::rigid);
  std::fill(particles_.owned.begin(), particles_.owned.end(), 1);
  std::fill(particles_.local.begin(), particles_.local.end(), 1);
  local_count_ = n_;
  domain_ = make_domain(*this, std::move(comm));
  if (!restore(film)) {
    motion_->start();
    build_neighbours();
    load_contact_history(film);
    compute_forces();
  }
  motion_->forces_ready();
  // The engine's arrays hold the dynamic state; film_ keeps only what state() does not rebuild.
  film_.position = {};
  film_.velocity = {};
  film_.angular_velocity = {};
  film_.bridges = {};
  // The continuation data belongs to the input's step; the output writes its own.
  for (auto it = film_.extras.begin(); it != film_.extras.end();)
    if (it->first.rfind("engine_", 0) == 0 || it->first == key::contact_history)
      it = film_.extras.erase(it);
    else
      ++it;
}

void Engine::load_contact_history(const Film& film) {
  auto hist = film.extras.find(key::contact_history);
  if (hist == film.extras.end() || hist->second.dims.size() != 2) return;
  const auto cols = static_cast<std::size_t>(hist->second.dims[1]);
  const std::size_t width = list_.history_width;
  if (cols != ContactHistoryRow::columns(width) &&
      cols != ContactHistoryRow::columns_without_flag(width))
    return;
  apply_contact_rows(hist->second.values, cols);
}

void Engine::apply_contact_rows(const std::vector<double>& v, std::size_t cols) {
  for (std::size_t r = 0; r + cols <= v.size(); r += cols) {
    const ContactHistoryRow row = ContactHistoryRow::read(&v[r], list_.history_width, cols);
    if (row.i >= n_ || row.j >= n_) continue;
    const std::size_t i = engine_index(row.i), j = engine_index(row.j);
    const std::uint32_t slot = list_.slot_of(i, static_cast<std::uint32_t>(j));
    if (slot == no_slot) continue;  // not listed or too far apart to touch: no history to keep
    list_.set_from_row(slot, row);
  }
}

bool Engine::restore(const Film& film) {
  const auto n = static_cast<std::int64_t>(n_);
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
  particles_.for_each([&](const auto&, const ParticleField& field) {
    if (field.checkpointed && !get((std::string("engine_") + field.name).c_str(), n, 3))
      complete = false;
  });
  const auto* wx =
      get(key::engine_wall_history, -1, static_cast<std::int64_t>(WallHistoryRow::columns));
  if (!complete) return false;
  if ((scene_.effects & effect::walls) && !wx) return false;
  if (!motion_->restore(film)) return false;
  std::vector<Vec3> now = std::move(particles_.position);
  particles_.position.resize(n_);
  particles_.for_each([&](auto& a, const ParticleField& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::vector<Vec3>>) {
      if (!field.checkpointed) return;
      const auto& v = get((std::string("engine_") + field.name).c_str(), n, 3)->values;
      for (std::size_t i = 0; i < n_; ++i) a[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
  });
  // The neighbour list exactly as it was last built (positions then were already wrapped).
  particles_.position = particles_.position_at_build;
  build_neighbours();
  for (std::size_t k = 0; k < n_; ++k) particles_.position[k] = now[film_index(k)];
  load_contact_history(film);
  if ((scene_.effects & effect::walls) && wx) {
    const auto& v = wx->values;
    constexpr std::size_t cols = WallHistoryRow::columns;
    for (std::size_t r = 0; r + cols <= v.size(); r += cols) {
      const WallHistoryRow row = WallHistoryRow::read(&v[r]);
      if (row.i >= n_) continue;
      const std::size_t i = engine_index(row.i);
      (row.side == 0 ? particles_.wall_history_lower[i] : particles_.wall_history_upper[i]) =
          row.history;
      (row.side == 0 ? particles_.wall_force_lower[i] : particles_.wall_force_upper[i]) =
          row.normal_force;
    }
  }
  // A stage that switches drag on or off: the stored forces carry the old drag term.
  const double old_drag = cont.drag;
  if (old_drag != drag_)
    for (std::size_t i = 0; i < n_; ++i) {
      particles_.force[i] += (old_drag - drag_) * particles_.velocity[i];
      particles_.torque[i] += (old_drag - drag_) * particles_.contact_radius[i] *
                              particles_.contact_radius[i] * particles_.angular_velocity[i];
    }
  if (scene_.effects & effect::walls) {
    wall_lo_ = cont.wall_lower;
    wall_hi_ = cont.wall_upper;
  }
  restored_ = true;
  return true;
}

Engine::~Engine() = default;

void Engine::wrap(Vec3& x) const {
  const Box& box = film_.box;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k]) {
      const double L = box.edges[k], o = box.offset[k];
      if (x[k] < o || x[k] >= o + L) x[k] -= L * std::floor((x[k] - o) / L);
    }
}

std::vector<Vec3> Engine::film_order(const std::vector<Vec3>& a) const {
  if (perm_.empty()) return a;
  std::vector<Vec3> out(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) out[perm_[k]] = a[k];
  return out;
}

double Engine::particle_work(std::size_t i) const {
  // Pairs and bridges evaluated (4 each: on the development machine a pair and a bridge cost
  // about the same, 4 times a term of the sums), pairs and bridges summed, integration.
  if (list_.start.size() != n_ + 1 || list_.transposed_start.size() != n_ + 1) return 1.0;
  double w = 4.0 * (list_.start[i + 1] - list_.start[i]) +
             (list_.transposed_start[i + 1] - list_.transposed_start[i]) + 8.0;
  if (bridges_of_i_start_.size() == n_ + 1 && (scene_.effects & effect::bridges))
    w += 4.0 * (bridges_of_i_start_[i + 1] - bridges_of_i_start_[i]) +
         (bridges_of_j_start_[i + 1] - bridges_of_j_start_[i]);
  return w;
}

int Engine::block_count() const {
  return local_count_ >= 512 ? std::max(1, omp_get_max_threads()) : 1;
}

void Engine::balance_blocks() {
  const int nb = block_count();
  const auto work = [this](std::size_t i) { return particle_work(i); };
  chunks_.make(particles_.owned, nb, work);
  domain_->balance_search_blocks(nb);
  thread_moved_.assign(static_cast<std::size_t>(nb), 0.0);
}

void Engine::build_neighbours() {
  const Box& box = film_.box;
  for (std::size_t i = 0; i < n_; ++i) wrap(particles_.position[i]);
  domain_->before_build();
  double rmax = 0;
  for (double r : particles_.contact_radius) rmax = std::max(rmax, r);
  const double cut = 2 * rmax + list_cut_extra_ + scene_.skin;
  for (int k = 0; k < 2; ++k)
    if (box.periodic[k] && box.edges[k] < 2 * cut)
      throw DataError("the periodic box (" + length_text(box.edges[k]) + " along " +
                      std::string(1, "xyz"[k]) +
                      ") is narrower than twice the interaction range (" + length_text(cut) +
                      ": the largest contact diameter, adhesion reach and skin)");
  // Entries (j << 1) | near, near: closer than contact + skin, so the pair may touch before the
  // next rebuild (each particle moves less than half the skin until then).
  const CellList cells(particles_.position, box, cut, domain_->searched());
  if (chunks_.empty()) balance_blocks();  // the first build
  const std::uint32_t* body = motion_->body_of();
  // Ghosts' rows too: they index the pairs whose forces their owners send.
  list_.build(n_, domain_->search_blocks(), [&](std::size_t i, std::vector<std::uint32_t>& buf) {
    // Locals, not loaded again after each push_back (CellList::visit_pairs_of says why).
    const std::uint32_t* const body_of = body;
    const std::uint8_t* const owned = particles_.owned.data();
    const double* const contact_radius = particles_.contact_radius.data();
    const double cut_extra = list_cut_extra_, skin = scene_.skin;
    cells.visit_pairs_of(i, [&](std::size_t, std::size_t j, const Vec3& d) {
      // Within a rigid body contacts are internal forces: they would cancel, so they are left
      // out.
      if (body_of && body_of[i] == body_of[j]) return;
      if (!owned[i] && !owned[j]) return;  // two ghosts: their owners compute the pair
      const double contact = contact_radius[i] + contact_radius[j];
      const double range = contact + cut_extra + skin, near = contact + skin;
      const double r2 = d.squaredNorm();
      if (r2 < range * range)
        buf.push_back(static_cast<std::uint32_t>(j << 1) | (r2 < near * near ? 1u : 0u));
    });
  });
  particles_.position_at_build = particles_.position;
  ++builds_;
  balance_blocks();
  domain_->after_build();
}

void Engine::check_state() const {
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i] &&
        (!particles_.position[i].allFinite() || !particles_.velocity[i].allFinite() ||
         !particles_.angular_velocity[i].allFinite()))
      throw DataError("step " + std::to_string(step_) + ": particle " +
                      std::to_string(film_index(i)) +
                      " has a non-finite position or velocity (unstable: reduce dt?)");
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i] && particles_.velocity[i].norm() > scene_.max_speed)
      throw DataError("step " + std::to_string(step_) + ": particle " +
                      std::to_string(film_index(i)) + " moves at " +
                      std::to_string(particles_.velocity[i].norm()) +
                      " m/s, beyond max-speed (unstable: reduce dt?)");
  for (std::size_t i = 0; i < n_; ++i)
    for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k) {
      if (list_.slot[k] == no_slot || !list_.in_contact[list_.slot[k]] || !particles_.owned[i])
        continue;
      const std::uint32_t j = list_.partner[k];
      Vec3 d = particles_.position[i] - particles_.position[j];
      minimum_image(d, film_.box);
      const double overlap = particles_.contact_radius[i] + particles_.contact_radius[j] - d.norm();
      const double limit =
          scene_.max_overlap * std::min(particles_.contact_radius[i], particles_.contact_radius[j]);
      if (overlap > limit)
        throw OverlapError("step " + std::to_string(step_) + ": particles " +
                           std::to_string(film_index(i)) + " and " + std::to_string(film_index(j)) +
                           " overlap by " + std::to_string(overlap * 1e9) +
                           " nm, beyond max-overlap " + std::to_string(limit * 1e9) +
                           " nm (unstable?)");
    }
}

void Engine::step() {
  const double dt = scene_.dt;
  if (chunks_.blocks() != block_count())
    balance_blocks();  // the thread count changed since the last build
  const double moved = domain_->max(motion_->kick_drift(dt));
  wall_hi_ += dt * wall_velocity_;
  time_ += dt;
  ++step_;
  if (4 * moved > scene_.skin * scene_.skin)
    build_neighbours();
  else
    domain_->refresh_ghosts();
  compute_forces();
  motion_->kick(dt);
  if (step_ % 1000 == 0) check_state();
}

void Engine::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
  check_state();
}

double Engine::rayleigh_step() const {
  // Rayleigh step with the bridge material's shear modulus (model notes sec. 5).
  const double G = scene_.bridge.shear_modulus(), nu = scene_.bridge.poisson_ratio;
  double rmin = 1e300;
  for (double r : particles_.contact_radius) rmin = std::min(rmin, r);
  return M_PI * rmin * std::sqrt(scene_.sizes.density / G) / (0.1631 * nu + 0.8766);
}

double Engine::stability_limit() const {
  double limit = 1e300;
  // Bridges: axial spring on the reduced mass, and the rotational springs on the moment of inertia.
  for (std::size_t b = 0; b < bridges_.size(); ++b) {
    const auto i = static_cast<std::size_t>(bridges_[b].i),
               j = static_cast<std::size_t>(bridges_[b].j);
    const double m =
        particles_.mass[i] * particles_.mass[j] / (particles_.mass[i] + particles_.mass[j]);
    const double I = std::min(particles_.inertia[i], particles_.inertia[j]);
    const auto& k = bridge_k_.empty() ? bridge_stiffness(scene_.bridge, bridges_[b].bridge_radius,
                                                         bridges_[b].rest_length)
                                      : bridge_k_[b];
    const double l = 0.5 * bridges_[b].rest_length;
    limit = std::min({limit, 2 * std::sqrt(m / k.normal),
                      2 * std::sqrt(I / (k.bend + k.shear * l * l)), 2 * std::sqrt(I / k.twist)});
  }
  // Contacts: the Hertz tangent stiffness at the nominal overlap of the stiffest class pair.
  double mmin = 1e300;
  for (double m : particles_.mass) mmin = std::min(mmin, m);
  const double d0 = scene_.sizes.contact_offset;
  for (double c : hertz_coef_)
    limit = std::min(limit, 2 * std::sqrt(0.5 * mmin / (1.5 * std::fabs(c) * std::sqrt(d0))));
  return limit;
}

}  // namespace filmdem::dem
