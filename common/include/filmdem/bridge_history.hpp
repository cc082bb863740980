#pragma once
// Per-bridge state of an elastic sinter bridge: exactly what a file or checkpoint stores.
#include <Eigen/Core>
#include <cstdint>

namespace filmdem {

enum class BridgeStatus : std::int8_t { intact = 0, broken_normal = 1, broken_tangential = 2 };

struct SinterBridge {
  std::int64_t i = 0, j = 0;   // particle indices (0-based, into the film's arrays)
  double rest_length = 0.0;    // L0, centre distance at creation, m
  double bridge_radius = 0.0;  // R_B, m
  // Stored (incremental) loads, in the global frame; force acts on i, j receives the opposite.
  Eigen::Vector3d normal_force = Eigen::Vector3d::Zero();  // N
  Eigen::Vector3d shear_force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d twist_moment = Eigen::Vector3d::Zero();  // N m
  Eigen::Vector3d bend_moment = Eigen::Vector3d::Zero();   // N m
  BridgeStatus status = BridgeStatus::intact;
  double break_time = 0.0;                                   // s (broken bridges only)
  Eigen::Vector3d break_position = Eigen::Vector3d::Zero();  // bridge midpoint at failure, m
  double break_sigma = 0.0, break_tau = 0.0;                 // rim stresses at failure, Pa
};

}  // namespace filmdem
