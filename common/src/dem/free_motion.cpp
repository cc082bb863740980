// Primaries that move on their own (motion.hpp), and the choice of motion.
#include <algorithm>

#include "filmdem/dem/engine.hpp"
#include "filmdem/dem/motion.hpp"
#include "rigid_motion.hpp"

namespace filmdem::dem {

// Declared here only; a friend of the engine, like RigidMotion.
class FreeMotion final : public Motion {
 public:
  explicit FreeMotion(Engine& engine) : e_(engine) {}

  double kick_drift(double dt) override {
    ParticleStore& p = e_.particles_;
    std::fill(e_.thread_moved_.begin(), e_.thread_moved_.end(), 0.0);
    // The displacement since the last build is measured in the drift pass, which reads the
    // position anyway. Owned primaries only: ghosts get their new state from their owners.
    e_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int t) {
      const Arrays a(p);
      const Vec3* const at_build = p.position_at_build.data();
      const Box box = e_.film_.box;
      double m = e_.thread_moved_[t];
      for (std::size_t i = lo; i < hi; ++i) {
        if (!a.frozen[i]) {
          a.velocity[i] += 0.5 * dt / a.mass[i] * a.force[i];
          a.spin[i] += 0.5 * dt / a.inertia[i] * a.torque[i];
        }
        a.position[i] += dt * a.velocity[i];
        m = std::max(m, Engine::squared_displacement(a.position[i], at_build[i], box));
      }
      e_.thread_moved_[t] = m;
    });
    return *std::max_element(e_.thread_moved_.begin(), e_.thread_moved_.end());
  }

  void kick(double dt) override {
    ParticleStore& p = e_.particles_;
    e_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
      const Arrays a(p);
      for (std::size_t i = lo; i < hi; ++i) {
        if (a.frozen[i]) continue;
        a.velocity[i] += 0.5 * dt / a.mass[i] * a.force[i];
        a.spin[i] += 0.5 * dt / a.inertia[i] * a.torque[i];
      }
    });
  }

  void start() override {}
  void forces_ready() override {}
  const std::uint32_t* body_of() const override { return nullptr; }
  bool places_held_primaries() const override { return false; }
  void held_changed() override {}
  void reorder(const std::vector<std::uint32_t>&, const std::vector<std::uint32_t>&) override {}
  bool restore(const Film&) override { return true; }
  void write_state(Film&) const override {}
  void write_checkpoint(Film&) const override {}
  const RigidBodies& bodies() const override { return none_; }

 private:
  // The arrays a pass reads and writes, as locals: loaded once per block, not once per primary
  // through the engine.
  struct Arrays {
    explicit Arrays(ParticleStore& p)
        : position(p.position.data()),
          velocity(p.velocity.data()),
          spin(p.angular_velocity.data()),
          force(p.force.data()),
          torque(p.torque.data()),
          mass(p.mass.data()),
          inertia(p.inertia.data()),
          frozen(p.frozen.data()) {}
    Vec3 *position, *velocity, *spin;
    const Vec3 *force, *torque;
    const double *mass, *inertia;
    const std::uint8_t* frozen;
  };
  Engine& e_;
  RigidBodies none_;
};

std::unique_ptr<Motion> make_motion(Engine& engine, bool rigid) {
  if (rigid) return std::make_unique<RigidMotion>(engine);
  return std::make_unique<FreeMotion>(engine);
}

}  // namespace filmdem::dem
