#pragma once
// The in-process closed loop: simulator core -> estimator core -> planner core -> WBC core, one
// call each per 1 ms tick, in exactly the order of the DDS lockstep pipeline:
//   SensorData k -> RobotState k -> SwingPlan k -> JointCommand k, applied at tick k.
// The controller half of the tick is ControllerStack (controller_stack.h). A ball or a push on
// the torso disturbs the run; hooks let the golden recording see (and round-trip) each tick.
// No middleware; deterministic (same options, same command stream).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controller_stack.h"
#include "estimator.h"
#include "sim/safe_mode.h"
#include "sim/simulator.h"
#include "swing_plan_sampling.h"
#include "swing_planner.h"
#include "whole_body_controller.h"

namespace stork::loop {

/// A constant-force push on the torso (sim::PushSpec), applied at the point `height` above the
/// ground on the torso frame's vertical (as the ball), along -x (front) or -y (side).
struct PushOptions {
  double force = 100.0;    ///< [N]
  double duration = 0.1;   ///< [s]
  double time = 6.0;       ///< push start [s]
  double height = 0.8;     ///< application point height above the ground at push start [m]
  sim::BallFrom from = sim::BallFrom::kFront;
};

/// A stall of the controllers' CPU (as the development VM's vCPU stalls, docs/realtime.md): for
/// `ticks` ticks from `time` the estimator, planner and WBC do not run and see none of those ticks'
/// sensor samples. The simulator meanwhile does what stork-sim does in realtime mode: it holds the
/// last command for up to `hold_ticks` ticks (realtime_max_age_ticks), then applies the safe mode
/// (sim/safe_mode.h, LoopOptions::safe_mode; damping on the sensed joint rates, where stork-sim
/// uses the true ones) until the controllers run again. commands() holds the torques given to the
/// simulator (which clips them to the URDF limits); the CSV trace, sensor_hook and tick_hook
/// skip gap ticks (the controllers ran on none).
struct CommandGap {
  double time = 0.0;   ///< first tick of the gap [s]
  int ticks = 0;       ///< length [ticks]
  int hold_ticks = sim::kDefaultCommandHoldTicks;  ///< ticks of zero-order hold before the safe mode [ticks]
};

/// A command gap that cannot be run (ValidateCommandGaps).
struct CommandGapError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// The tick a gap starts on: time / period, rounded.
std::uint64_t CommandGapFirstTick(const CommandGap& gap, double period);

/// Throws CommandGapError unless every gap has a finite time, ticks >= 1 and hold_ticks >= 0,
/// starts on tick 1 or later (the hold needs a command before it) and at least one controller
/// tick after the previous gap ends, and ends inside a run of `duration` [s] at `period` [s].
void ValidateCommandGaps(const std::vector<CommandGap>& gaps, double period, double duration);

struct LoopOptions {
  std::string config_dir = "deploy/config";  ///< sim.yaml, estimator.yaml, planner.yaml, wbc.yaml
  wbc::Scheme scheme = wbc::Scheme::kTpmpc;
  bool kalman_filter = false;   ///< false: perfect state (ground truth through the estimator)
  bool ball = false;            ///< release a ball at hit_time
  double ball_mass = 9.0;       ///< [kg]
  sim::BallFrom ball_from = sim::BallFrom::kFront;
  double hit_time = 6.0;        ///< ball release time [s] (it hits about 0.5 s later)
  double duration = 10.0;       ///< simulated time [s]
  std::optional<PushOptions> push;  ///< a push instead of (or besides) the ball
  std::vector<CommandGap> command_gaps;  ///< controller stalls (ValidateCommandGaps)
  sim::SafeMode safe_mode = sim::SafeMode::kFeedforwardHold;  ///< during command gaps
  /// feedforward_hold: ticks over which its PD gains rise (stork-sim: safe_mode_ramp_ticks) [ticks]
  int safe_mode_ramp_ticks = sim::kDefaultSafeModeRampTicks;
  bool stop_on_failure = true;  ///< end the run at the first failed survival criterion
  std::string csv_path;         ///< per-tick traces if not empty
  /// Overrides applied after loading the files (for sweeps and tests).
  std::optional<wbc::WbcConfig> wbc_config;
  std::optional<planner::PlannerConfig> planner_config;
  /// Called each tick (not in command gaps) on a copy of the simulator's SensorSample before the
  /// estimator sees it (the golden recording passes it through its CDR serialisation here).
  /// Empty: no copy.
  std::function<void(SensorSample&)> sensor_hook;
  /// Called each tick (not in command gaps) with the sample the estimator saw and the WBC output,
  /// before the simulator applies out.command.
  std::function<void(std::uint64_t tick, const SensorSample&, const wbc::WbcOutput&)> tick_hook;
};

/// Recovery after a hit (docs/experiments.md, "Recovery time"): the CoM counts as settled from
/// the first time after which, to the end of the run, its horizontal speed stays below
/// kRecoverySpeed and its horizontal distance to the settled position stays below
/// kRecoveryDistance; the settled position is the mean horizontal CoM over the last
/// kRecoverySettleWindow of the run. Independent of where the CoM settles (friction and the
/// stance foot's small slip leave it a few cm from its pre-hit position after a large hit).
inline constexpr double kRecoverySpeed = 0.05;        ///< [m/s]
inline constexpr double kRecoveryDistance = 0.005;    ///< [m]
inline constexpr double kRecoverySettleWindow = 0.5;  ///< [s]

struct RecoverySample {
  double t = 0.0;                                   ///< [s]
  Eigen::Vector2d com = Eigen::Vector2d::Zero();    ///< horizontal CoM in W [m]
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();  ///< [m/s]
};

/// Time from `contact_time` until the CoM settled (as above) over `samples` (the ticks from contact
/// to the end of the run, in time order). -1 when the run ends less than kRecoverySettleWindow after
/// contact or the CoM is not settled at its end.
double RecoveryTime(const std::vector<RecoverySample>& samples, double contact_time);

struct LoopSummary {
  bool survived = false;        ///< alive at the end (and the ball, if any, survived)
  std::string failure = "none";  ///< first failed survival criterion
  double failure_time = -1.0;   ///< [s]
  std::string failure_detail;   ///< the simulator's message when it stopped with an error
  double one_foot_time = -1.0;  ///< first tick of the simulator's one-foot phase [s]
  double hold_time = 0.0;       ///< time in the one-foot phase [s]
  double max_com_error_hold = 0.0;  ///< max |CoM target - CoM| over the hold, 1 s after it starts [m]
  double max_com_error_hold_xy = 0.0;  ///< ... horizontal part [m]
  double max_com_error_hold_z = 0.0;   ///< ... vertical part [m]
  double impulse = 0.0;         ///< ball or push impulse delivered [N s]
  double peak_force = 0.0;      ///< [N]
  double contact_time = -1.0;   ///< ball contact start [s]
  double max_com_excursion = 0.0;  ///< horizontal CoM distance from the pre-hit CoM [m]
  /// From contact until the CoM has settled for good (RecoveryTime); -1 if it did not [s].
  double recovery_time = -1.0;
  double simulated = 0.0;       ///< [s]
  double wall = 0.0;            ///< [s]
  double rtf = 0.0;             ///< simulated / wall
  double wbc_us_p50 = 0, wbc_us_p99 = 0, wbc_us_p999 = 0, wbc_us_max = 0;
  double mpc_us_p50 = 0, mpc_us_p99 = 0, mpc_us_max = 0;
  std::uint64_t safe_ticks = 0;      ///< WBC ticks in safe mode
  std::uint64_t gap_ticks = 0;       ///< ticks of command gaps (LoopOptions::command_gaps)
  std::uint64_t level1_failures = 0;
  std::uint64_t rejected_commands = 0;
  std::uint64_t clipped_commands = 0;
  std::string ToJson() const;
};

class InProcessLoop {
 public:
  explicit InProcessLoop(const LoopOptions& options);
  ~InProcessLoop();

  /// Runs from the double-support start for options.duration.
  LoopSummary Run();
  /// The command stream of the last Run (one torque vector per tick), for determinism tests.
  const std::vector<JointVector>& commands() const { return commands_; }
  void set_record_commands(bool on) { record_commands_ = on; }
  const sim::Simulator& simulator() const { return *sim_; }
  const sim::SimConfig& sim_config() const { return sim_config_; }

 private:
  LoopOptions options_;
  sim::SimConfig sim_config_;
  std::unique_ptr<sim::Simulator> sim_;
  std::unique_ptr<ControllerStack> stack_;
  bool record_commands_ = false;
  std::vector<JointVector> commands_;
};

/// The swing reference at `lookahead` seconds into a plan: stork_wbc_core's (swing_plan_sampling.h).
using wbc::SampleSwingPlan;

/// Largest ball mass in [lo, hi] that `survives(mass)` accepts, by bisection to `tolerance`;
/// assumes monotonic survival. Returns lo - 1 if lo is not survived.
double BisectMass(double lo, double hi, double tolerance, const std::function<bool(double)>& survives);

}  // namespace stork::loop
