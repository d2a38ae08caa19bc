#pragma once
// The core of stork-planner, one call per RobotState: robot state -> three particles -> phase and
// references -> TP-MPC (in the hold) or a hold plan (before it). No middleware; the same object
// runs in the DDS process and in the in-process loop. Step() makes no heap allocation.

#include <array>

#include <Eigen/Core>

#include "hold_reference.h"
#include "model/model.h"
#include "particle_state.h"
#include "planner_config.h"
#include "tpmpc.h"
#include "types/robot_types.h"

namespace stork::planner {

/// What the planner reads from a RobotState.
struct PlannerInput {
  FloatingBaseState state;
  std::array<bool, kNumFeet> foot_contact{{true, true}};   ///< indexed by Foot
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  ///< measured whole-body CoM in W [m]
};

class SwingPlanner {
 public:
  /// Loads the URDF of `config` (and, with model_from_urdf, the model parameters from it) and
  /// builds the TP-MPC. Throws std::runtime_error / std::invalid_argument on a bad model or config.
  explicit SwingPlanner(const PlannerConfig& config);
  SwingPlanner(const SwingPlanner&) = delete;
  SwingPlanner& operator=(const SwingPlanner&) = delete;

  /// One tick. The result's status is kInvalidInput (and the plan the previous one, shifted) when
  /// the input is not finite.
  const SwingPlanResult& Step(const PlannerInput& input);

  StancePhase phase() const { return reference_.phase(); }
  const ParticleState& particles() const { return particles_; }
  const TpmpcReference& reference() const { return reference_.reference(); }
  const TpmpcPlanner& tpmpc() const { return tpmpc_; }
  const PlannerConfig& config() const { return config_; }

 private:
  static PlannerConfig Resolve(PlannerConfig config, const dyn::Model& model);

  dyn::Model model_;
  PlannerConfig config_;
  ParticleKinematics kinematics_;
  TpmpcPlanner tpmpc_;
  HoldReference reference_;
  ParticleState particles_;
};

}  // namespace stork::planner
