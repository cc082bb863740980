#pragma once
// Names under which one part of the pipeline leaves data in a film for another to read
// (docs/file-format.md): /observables/<name> time series and /filmdem/<name> extras. Each is
// spelled once, here.
namespace filmdem::key {

// Observables (also columns of dem-run's tables).
inline constexpr const char* wall_lower_position = "wall_lower_position";  // m
inline constexpr const char* wall_upper_position = "wall_upper_position";  // m

// Extras a stage writes for the next stage, a resume or an analyser.
inline constexpr const char* trajectory_segments = "trajectory_segments";
inline constexpr const char* stage_state = "stage_state";
inline constexpr const char* stage_input = "stage_input";
inline constexpr const char* contact_history = "contact_history";

// The engine's exact-continuation state (Engine::checkpoint_state).
inline constexpr const char* engine_state = "engine_state";
// (The particle store's checkpointed arrays are engine_NAME, NAME from ParticleStore::for_each:
// engine_force, engine_torque, engine_position_at_build.)
inline constexpr const char* engine_wall_history = "engine_wall_history";
inline constexpr const char* engine_body = "engine_body";
inline constexpr const char* engine_body_offset = "engine_body_offset";

}  // namespace filmdem::key
