#pragma once
// How the primaries move: each on its own, or as members of rigid bodies (the paper's "rigid"
// variant, `bridges.model = rigid`). The engine's velocity Verlet step goes through this
// interface and never asks which kind it has.
//   FreeMotion (free_motion.cpp): every owned primary is kicked and drifted by its own force and
//     torque.
//   RigidMotion (common/src/dem/rigid_motion.hpp): the bodies are integrated from the summed
//     loads of their members (rigid_body.hpp) and the members placed on them.
// The calls are a few per step, outside the pair loop.
#include <cstdint>
#include <memory>
#include <vector>

#include "filmdem/dem/rigid_body.hpp"
#include "filmdem/film.hpp"

namespace filmdem::dem {

struct EngineData;
class Domain;

class Motion {
 public:
  virtual ~Motion() = default;
  // The first half of a step (half kick and drift); returns the largest squared displacement of
  // an owned primary since the last list build (this rank). dt is the scene's: a primary's half
  // kick is its store's kick_per_force and kick_per_torque, computed with it.
  virtual double kick_drift(double dt) = 0;
  // The second half, after the forces.
  virtual void kick(double dt) = 0;
  // A new run, not restored: the primaries take the motion they are integrated with (rigid: their
  // body's). After the first forces: whatever the first kick needs from them (rigid: body loads).
  virtual void start() = 0;
  virtual void forces_ready() = 0;
  // The domain whose reductions the motion's sums over ranks use (given once it exists).
  virtual void attach(const Domain& domain) = 0;
  // Per primary the label of the body it belongs to, for the list build to leave out contacts
  // inside a body (they would cancel); null where every primary moves on its own.
  virtual const std::uint32_t* body_of() const = 0;
  // Whether every rank places the primaries it holds itself (so ghosts need no state from their
  // owners between list builds).
  virtual bool places_held_primaries() const = 0;
  // Distributed runs: the held primaries changed (the engine's rows and their film indices).
  virtual void held_changed() = 0;
  // Files: the state a checkpoint continues from (false where the film lacks it), the output's
  // per-primary orientation, the checkpoint's extras.
  virtual bool restore(const Film& film) = 0;
  virtual void write_state(Film& film) const = 0;
  virtual void write_checkpoint(Film& film) const = 0;
  virtual const RigidBodies& bodies() const = 0;  // empty without bodies
};

// RigidMotion with `rigid` (bodies from the film's aggregate labels), FreeMotion otherwise.
std::unique_ptr<Motion> make_motion(EngineData& data, bool rigid);

}  // namespace filmdem::dem
