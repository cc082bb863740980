#pragma once
// Rigid aggregates (motion.hpp, rigid_body.hpp): the bodies built from the film's aggregate
// labels, their integration (velocity Verlet for the centre of mass, kicks of the angular momentum
// around the symplectic free-rotation splitting), and the primaries placed on their bodies. In a
// distributed run each rank sums its owned primaries' loads, the partial loads are summed over
// the ranks, and every rank integrates every body from the same total and places the primaries
// it holds.
#include <cstdint>
#include <vector>

#include "filmdem/dem/motion.hpp"
#include "filmdem/dem/rigid_body.hpp"

namespace filmdem::dem {

class RigidMotion final : public Motion {
 public:
  static constexpr std::uint32_t absent = 0xffffffffu;
  explicit RigidMotion(EngineData& data);  // the bodies from the engine's primaries

  double kick_drift(double dt) override;
  void kick(double dt) override;
  void start() override { place_members(false); }
  void forces_ready() override { body_loads(); }
  void attach(const Domain& domain) override { domain_ = &domain; }
  const std::uint32_t* body_of() const override { return bodies_.body_of.data(); }
  bool places_held_primaries() const override { return true; }
  void held_changed() override;
  bool restore(const Film& film) override;
  void write_state(Film& film) const override;
  void write_checkpoint(Film& film) const override;
  const RigidBodies& bodies() const override { return bodies_; }

 private:
  void body_kick(double dt);
  void body_loads();                   // body forces and torques from the primaries'
  void place_members(bool positions);  // primaries' positions (optionally) and velocities

  EngineData& d_;
  const Domain* domain_ = nullptr;  // the sums of the body loads over the ranks
  RigidBodies bodies_;
  std::vector<Vec3> body_force_, body_torque_;
  std::vector<std::uint32_t> local_bodies_;  // bodies with a primary held on this rank
  // Per film primary its body and its place in the members' list (bodies_ holds the engine's
  // rows: in a distributed run those held here, a member not held is `absent`). Kept for the
  // whole film on every rank (8 bytes a primary; the offsets, 24, too): the rigid variant's
  // bodies span the columns.
  std::vector<std::uint32_t> body_of_film_, member_place_of_film_;
};

}  // namespace filmdem::dem
