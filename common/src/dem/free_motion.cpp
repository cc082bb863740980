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
      double m = e_.thread_moved_[t];
      for (std::size_t i = lo; i < hi; ++i) {
        if (!p.frozen[i]) {
          p.velocity[i] += 0.5 * dt / p.mass[i] * p.force[i];
          p.angular_velocity[i] += 0.5 * dt / p.inertia[i] * p.torque[i];
        }
        p.position[i] += dt * p.velocity[i];
        m = std::max(m, e_.moved_since_build(i));
      }
      e_.thread_moved_[t] = m;
    });
    return *std::max_element(e_.thread_moved_.begin(), e_.thread_moved_.end());
  }

  void kick(double dt) override {
    ParticleStore& p = e_.particles_;
    e_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) {
      for (std::size_t i = lo; i < hi; ++i) {
        if (p.frozen[i]) continue;
        p.velocity[i] += 0.5 * dt / p.mass[i] * p.force[i];
        p.angular_velocity[i] += 0.5 * dt / p.inertia[i] * p.torque[i];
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
  Engine& e_;
  RigidBodies none_;
};

std::unique_ptr<Motion> make_motion(Engine& engine, bool rigid) {
  if (rigid) return std::make_unique<RigidMotion>(engine);
  return std::make_unique<FreeMotion>(engine);
}

}  // namespace filmdem::dem
