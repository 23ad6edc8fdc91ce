#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace chute {
// Positions, velocities and forces are Eigen 3-vectors; each quantity is one
// contiguous array of them (structure of arrays at the level of quantities).
using Vec3 = Eigen::Vector3d;
}  // namespace chute
