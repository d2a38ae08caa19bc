#pragma once
// Survival evaluation of DESIGN.md, computed every tick from ground-truth quantities. Pure logic:
// the simulator fills a SurvivalInput, the monitor keeps the one-foot phase, the pre-hit CoM and
// every criterion, and names the first one that failed.

#include <array>

#include <Eigen/Core>

#include "sim/sim_config.h"
#include "sim/simulator.h"

namespace stork::sim {

/// Ground-truth quantities of one tick used by the evaluation.
struct SurvivalInput {
  double time = 0.0;                                  ///< [s]
  std::array<double, kNumFeet> normal_force{};        ///< ground normal force per sole [N]
  std::array<Eigen::Vector3d, kNumFeet> sole_position{};  ///< sole centre in W [m]
  std::array<double, kNumFeet> sole_tilt{};           ///< angle of each sole normal to W z [rad]
  double torso_tilt = 0.0;                            ///< [rad]
  double lowest_body_point = 1.0;                     ///< lowest point of non-foot geometry, z [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< [m]
};

class SurvivalMonitor {
 public:
  explicit SurvivalMonitor(const SurvivalConfig& config);
  void Reset();
  /// A hit (ball contact or push) starts now: the CoM now is the pre-hit CoM; the recovery
  /// window runs from now. A later hit restarts the window but keeps the first pre-hit CoM.
  void MarkHit(double time, const Eigen::Vector3d& com);
  /// Evaluates one tick.
  void Update(const SurvivalInput& in);

  const Verdict& verdict() const { return verdict_; }
  bool one_foot_phase() const { return stance_foot_ >= 0; }
  int stance_foot() const { return stance_foot_; }
  double stance_slip() const;
  double stance_tilt() const;
  double com_excursion() const;
  /// True once the recovery window of the last hit has passed.
  bool recovery_window_over(double time) const;

 private:
  void Check(FailureReason reason, bool armed, double value, double limit, bool failed_now,
             double time);

  SurvivalConfig config_;
  Verdict verdict_;
  std::array<double, kNumFeet> unloaded_since_{};
  int stance_foot_ = -1;
  Eigen::Vector3d stance_origin_ = Eigen::Vector3d::Zero();
  SurvivalInput last_;
  bool hit_ = false;
  bool recovery_checked_ = false;
  double hit_time_ = 0.0;
  Eigen::Vector3d pre_hit_com_ = Eigen::Vector3d::Zero();
};

}  // namespace stork::sim
