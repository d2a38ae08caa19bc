#pragma once
// The Stork simulator core: a Simbody model of the URDF biped standing on compliant ground, with
// sensors, joint-torque commands, pendulum-ball and push disturbances, and the survival
// evaluation of DESIGN.md. No middleware: stork-sim's main converts these types to IDL messages.
//
// One control tick k (period SimConfig::control_period, 1 ms):
//   const SensorSample& s = sim.Sense();        // sensors at t_k (noise applied)
//   GroundTruthSample gt = sim.Truth();          // exact state + evaluation at t_k
//   sim.ApplyCommand(k, tau, 10);                // or sim.ApplyFallback() when none arrived
//   sim.Step();                                  // integrate [t_k, t_k+1]; tick() becomes k+1
//
// Deterministic: the same config, Reset() and sequence of calls give bit-identical results.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/sim_config.h"
#include "types/robot_types.h"

namespace stork::sim {

/// Survival criteria; values and order match msg::FailureReason (idl/ground_truth.idl).
enum class FailureReason : int {
  kNone = 0,
  kStanceTipped,
  kStanceSlipped,
  kSwingTouchdown,
  kBodyContact,
  kTorsoTilt,
  kComNotRecovered,
};
inline constexpr int kNumCriteria = 6;  ///< every FailureReason except kNone
/// "none", "stance_tipped", ... (static strings).
const char* ToString(FailureReason reason);

/// Outcome of ApplyCommand.
enum class CommandStatus : int {
  kAccepted = 0,        ///< applied (possibly clipped, see CommandResult::clipped_joints)
  kRejectedNonFinite,   ///< a NaN or infinite torque
  kRejectedWrongSize,   ///< n != kNumJoints
  kRejectedOldTick,     ///< older than max_age_ticks, or older than the last accepted command
  kRejectedFutureTick,  ///< a tick the simulator has not reached
  kRejectedDuplicate,   ///< a second command for the same tick after one was applied
};
const char* ToString(CommandStatus status);

struct CommandResult {
  CommandStatus status = CommandStatus::kAccepted;
  int clipped_joints = 0;     ///< joints whose torque was clipped to the URDF effort limit
  const char* message = "";  ///< static human-readable reason
  bool accepted() const { return status == CommandStatus::kAccepted; }
};

enum class BallFrom : int { kFront = 0, kSide = 1 };  ///< values match msg::BallDirection

/// A pendulum ball request. Zero radius / drop height select the config defaults.
struct BallSpec {
  std::uint32_t id = 0;
  double mass = 9.0;         ///< [kg] > 0
  double radius = 0.0;       ///< [m] > 0, or 0 for BallConfig::default_radius
  double drop_height = 0.0;  ///< release height above the impact point [m] in (0, rod_length], 0 = default
  BallFrom from = BallFrom::kFront;  ///< front: moves along -x into the front face; side: along -y into the left face
};

/// A push: a force of constant magnitude and world direction on a body point.
struct PushSpec {
  std::uint32_t id = 0;
  double force = 0.0;      ///< magnitude [N] >= 0
  double duration = 0.1;   ///< [s] > 0; starts at the current tick
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit vector in W (normalised if |d| ~ 1)
  std::string body = "torso";                            ///< URDF link name
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       ///< application point in the body frame [m]
};

enum class DisturbanceKind : int { kBall = 0, kPush = 1 };
enum class DisturbanceState : int { kAccepted = 0, kRejected = 1, kDone = 2 };  ///< = msg::DisturbanceState

/// The simulator's account of one disturbance (mirrors msg::DisturbanceReport).
struct DisturbanceOutcome {
  std::uint32_t id = 0;
  DisturbanceKind kind = DisturbanceKind::kBall;
  DisturbanceState state = DisturbanceState::kRejected;
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();  ///< integral of the force on the robot, in W [N s]
  double impulse_norm = 0.0;       ///< [N s]
  double peak_force = 0.0;         ///< largest force magnitude on the robot (sampled per internal step) [N]
  double contact_duration = 0.0;   ///< time with a non-zero force [s]
  double start_time = 0.0;         ///< request accepted [s]
  double contact_start_time = -1;  ///< first contact (ball) / push start [s], -1 before
  bool done = false;               ///< contact over and the recovery window passed (or robot failed)
  bool survived = false;           ///< verdict at done
  FailureReason failure = FailureReason::kNone;  ///< first failed criterion at done
  std::string message;             ///< rejection reason or verdict (<= 95 characters)
};

/// One survival criterion: current value, worst value so far, limit and first failure.
struct CriterionRecord {
  FailureReason reason = FailureReason::kNone;
  double value = 0.0;   ///< current value [unit of the criterion]
  double worst = 0.0;   ///< largest value while the criterion was armed
  double limit = 0.0;
  bool armed = false;   ///< the criterion applies now (e.g. slip only after lift-off)
  bool failed = false;
  double fail_time = -1.0;  ///< [s]
  double fail_value = 0.0;  ///< value at the first failure [unit of the criterion]
};

/// Final (or current) verdict.
struct Verdict {
  bool alive = true;
  FailureReason failure = FailureReason::kNone;  ///< the first criterion that failed
  double failure_time = -1.0;                    ///< [s]
  std::array<CriterionRecord, kNumCriteria> criteria{};  ///< indexed by int(reason) - 1
  std::string Describe() const;  ///< e.g. "alive" or "failed: torso_tilt at t=1.234 s (0.52 > 0.5)"
};

/// Exact state and evaluation for one tick (mirrors msg::GroundTruth).
struct GroundTruthSample {
  TickStamp stamp;
  FloatingBaseState state;                          ///< base pose/twist (twist in W), joints
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();     ///< in W [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();     ///< in W [m/s]
  Eigen::Vector3d centroidal_angular_momentum = Eigen::Vector3d::Zero();  ///< about the CoM, in W [kg m^2/s]
  std::array<Eigen::Vector3d, kNumFeet> foot_position{};      ///< F origins in W [m]
  std::array<Eigen::Quaterniond, kNumFeet> foot_orientation{
      Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};  ///< F in W
  std::array<double, kNumFeet> foot_normal_force{};  ///< total ground normal force per sole [N]
  double torso_tilt = 0.0;      ///< [rad]
  double stance_slip = 0.0;     ///< [m], 0 before lift-off
  double stance_tilt = 0.0;     ///< [rad], 0 before lift-off
  double com_excursion = 0.0;   ///< horizontal CoM distance from the pre-hit CoM [m], 0 before a hit
  bool one_foot_phase = false;
  int stance_foot = -1;         ///< Foot index once one_foot_phase, else -1
  bool alive = true;
  FailureReason failure = FailureReason::kNone;
  std::uint32_t rejected_commands = 0;
  std::uint32_t clipped_commands = 0;
  std::uint32_t fallback_ticks = 0;  ///< ticks integrated with the damping fallback
};

/// The simulator. Not copyable; construction builds the Simbody system and calls Reset().
class Simulator {
 public:
  /// Throws std::runtime_error (URDF / model problems) or std::invalid_argument.
  explicit Simulator(const SimConfig& config);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Back to tick 0, t = 0: settled double-support stance, no disturbance, counters zeroed,
  /// verdict alive, noise generator reseeded.
  void Reset();

  /// Sensor readings at the current tick (noise applied; joint_torque = torques of the last tick).
  const SensorSample& Sense() const;
  /// Exact state and survival evaluation at the current tick.
  const GroundTruthSample& Truth() const;

  /// Joint torques for the current tick [N m], message order. Rejected commands (see
  /// CommandStatus) are counted, never integrated, and the tick falls back to joint damping.
  /// Accepted torques are clipped to the URDF effort limits (counted). One command per tick: a
  /// second one for the same tick is rejected (kRejectedDuplicate), the first stays.
  /// Allocation-free (a test checks it).
  CommandResult ApplyCommand(std::uint64_t tick, const double* torque, std::size_t n);
  CommandResult ApplyCommand(const TorqueCommand& command);
  /// No command arrived for this tick: joint damping -fallback_damping * qd (counted).
  void ApplyFallback();

  /// Integrates one control period with the torques applied for this tick (the fallback if none
  /// was), updates sensors, ground truth, evaluation and disturbances; tick() advances by one.
  /// Throws std::runtime_error if the integrator fails or the state becomes non-finite; the
  /// simulator must then be Reset(). Commands never carry NaN into the integration.
  void Step();

  std::uint64_t tick() const;
  double time() const;  ///< [s] = tick * control_period
  /// Internal integrator steps taken since the last Reset() (cost diagnostics).
  std::uint64_t integrator_steps() const;
  const SimConfig& config() const;

  /// Starts a pendulum ball now (released from rest; hits about sqrt(L/g) pi/2 s later).
  /// Returns kAccepted, or kRejected with the reason (invalid spec, a disturbance still active).
  DisturbanceOutcome StartBall(const BallSpec& spec);
  /// Starts a push at the current tick. Returns kAccepted or kRejected with the reason.
  DisturbanceOutcome StartPush(const PushSpec& spec);
  /// The disturbance in progress or the last one (state kAccepted while running, kDone after).
  const std::optional<DisturbanceOutcome>& CurrentDisturbance() const;
  /// Each finished disturbance once (state kDone), for publication; nullopt otherwise.
  std::optional<DisturbanceOutcome> TakeFinishedDisturbance();

  /// Survival verdict so far: every criterion and the first one that failed.
  const Verdict& verdict() const;

  /// URDF effort limits in message order [N m].
  const JointVector& effort_limits() const;
  /// The torques set for the current tick [N m]: after an accepted ApplyCommand the command's, as
  /// clipped to the effort limits; else the fallback damping (after ApplyFallback or Step).
  const JointVector& applied_torque() const;
  /// Position of the pendulum ball centre in W [m] (parked far away when no ball is active).
  Eigen::Vector3d BallPosition() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Validates a request without a simulator: empty optional if valid, else the reason. Used by
/// StartBall/StartPush and by stork-disturb for its exit code 2. `rod_length` bounds drop_height.
std::optional<std::string> CheckBallSpec(const BallSpec& spec, double rod_length);
std::optional<std::string> CheckPushSpec(const PushSpec& spec);

}  // namespace stork::sim
