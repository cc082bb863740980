// Primaries that move on their own (motion.hpp), and the choice of motion.
#include <algorithm>

#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/engine.hpp"
#include "filmdem/dem/motion.hpp"
#include "rigid_motion.hpp"

namespace filmdem::dem {

// Declared here only (RigidMotion: rigid_motion.hpp).
class FreeMotion final : public Motion {
 public:
  explicit FreeMotion(EngineData& data) : d_(data) {}

  double kick_drift(double dt) override {
    ParticleStore& p = d_.particles;
    std::fill(d_.thread_moved.begin(), d_.thread_moved.end(), 0.0);
    // The displacement since the last build is measured in the drift pass, which reads the
    // position anyway. Owned primaries only: ghosts get their new state from their owners.
    d_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int t) FILMDEM_CPU_CLONES {
      const Arrays a(p);
      const Vec3* const at_build = p.position_at_build.data();
      const PeriodicImage box(d_.film.box);
      double m = d_.thread_moved[t];
      for (std::size_t i = lo; i < hi; ++i) {
        a.half_kick(i);
        a.position[i] += dt * a.velocity[i];
        m = std::max(m, EngineData::squared_displacement(a.position[i], at_build[i], box));
      }
      d_.thread_moved[t] = m;
    });
    return *std::max_element(d_.thread_moved.begin(), d_.thread_moved.end());
  }

  void kick(double) override {
    ParticleStore& p = d_.particles;
    d_.for_blocks([&](std::size_t lo, std::size_t hi, std::size_t, int) FILMDEM_CPU_CLONES {
      const Arrays a(p);
      for (std::size_t i = lo; i < hi; ++i) {
        a.half_kick(i);
      }
    });
  }

  void start() override {}
  void forces_ready() override {}
  void attach(const Domain&) override {}
  const std::uint32_t* body_of() const override { return nullptr; }
  bool places_held_primaries() const override { return false; }
  void held_changed() override {}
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
          kick_per_force(p.kick_per_force.data()),
          kick_per_torque(p.kick_per_torque.data()),
          frozen(p.frozen.data()) {}
    // Half a step of the velocities by the force and torque (a frozen primary keeps its own).
    void half_kick(std::size_t i) const {
      if (frozen[i]) return;
      velocity[i] += kick_per_force[i] * force[i];
      spin[i] += kick_per_torque[i] * torque[i];
    }
    Vec3 *position, *velocity, *spin;
    const Vec3 *force, *torque;
    const double *kick_per_force, *kick_per_torque;
    const std::uint8_t* frozen;
  };
  EngineData& d_;
  RigidBodies none_;
};

std::unique_ptr<Motion> make_motion(EngineData& data, bool rigid) {
  if (rigid) return std::make_unique<RigidMotion>(data);
  return std::make_unique<FreeMotion>(data);
}

}  // namespace filmdem::dem
