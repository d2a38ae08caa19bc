#pragma once
// Physical-value checks on a parsed URDF, shared by dyn::LoadUrdfModel (the controllers' model)
// and sim::BuildSimbodyRobot (the simulator's), so every process refuses the same robot files.
// urdfdom itself accepts negative masses, indefinite inertias and inverted joint limits.

#include <string>

#include <urdf_model/model.h>

namespace stork::dyn {

/// Throws std::runtime_error "WHO: URDF 'PATH': link 'L': ..." (or "joint 'J': ...") on the first
/// non-physical value: an inertial with a mass that is not finite and > 0, or a rotational inertia
/// about the CoM that is not finite, symmetric positive definite and triangle-satisfying
/// (Ixx + Iyy >= Izz and its permutations, to 1e-9 relative); a joint limit with lower > upper, or
/// an effort or velocity limit that is negative or not finite.
void CheckUrdfPhysical(const urdf::ModelInterface& model, const std::string& path, const char* who);

}  // namespace stork::dyn
