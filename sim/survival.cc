#include "sim/survival.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace stork::sim {

const char* ToString(FailureReason reason) {
  switch (reason) {
    case FailureReason::kNone: return "none";
    case FailureReason::kStanceTipped: return "stance_tipped";
    case FailureReason::kStanceSlipped: return "stance_slipped";
    case FailureReason::kSwingTouchdown: return "swing_touchdown";
    case FailureReason::kBodyContact: return "body_contact";
    case FailureReason::kTorsoTilt: return "torso_tilt";
    case FailureReason::kComNotRecovered: return "com_not_recovered";
  }
  return "unknown";
}

std::string Verdict::Describe() const {
  if (alive) return "alive";
  const CriterionRecord& c = criteria[static_cast<int>(failure) - 1];
  char buf[128];
  std::snprintf(buf, sizeof(buf), "failed: %s at t=%.3f s (%.4g > %.4g)", ToString(failure),
                failure_time, c.fail_value, c.limit);
  return buf;
}

SurvivalMonitor::SurvivalMonitor(const SurvivalConfig& config) : config_(config) { Reset(); }

void SurvivalMonitor::Reset() {
  verdict_ = Verdict();
  const double limits[kNumCriteria] = {config_.stance_tilt_limit, config_.stance_slip_limit,
                                       config_.touchdown_force,   0.0,
                                       config_.torso_tilt_limit,  config_.com_recovery_tolerance};
  for (int i = 0; i < kNumCriteria; ++i) {
    verdict_.criteria[i].reason = static_cast<FailureReason>(i + 1);
    verdict_.criteria[i].limit = limits[i];
  }
  unloaded_since_.fill(-1.0);
  stance_foot_ = -1;
  stance_origin_.setZero();
  last_ = SurvivalInput();
  hit_ = false;
  recovery_checked_ = false;
  hit_time_ = 0.0;
  pre_hit_com_.setZero();
}

void SurvivalMonitor::MarkHit(double time, const Eigen::Vector3d& com) {
  if (!hit_) pre_hit_com_ = com;
  hit_ = true;
  recovery_checked_ = false;
  hit_time_ = time;
}

double SurvivalMonitor::stance_slip() const {
  if (stance_foot_ < 0) return 0.0;
  return (last_.sole_position[stance_foot_] - stance_origin_).head<2>().norm();
}

double SurvivalMonitor::stance_tilt() const {
  return stance_foot_ < 0 ? 0.0 : last_.sole_tilt[stance_foot_];
}

double SurvivalMonitor::com_excursion() const {
  return hit_ ? (last_.com - pre_hit_com_).head<2>().norm() : 0.0;
}

bool SurvivalMonitor::recovery_window_over(double time) const {
  return hit_ && time >= hit_time_ + config_.com_recovery_time - 1e-9;
}

void SurvivalMonitor::Check(FailureReason reason, bool armed, double value, double limit,
                            bool failed_now, double time) {
  CriterionRecord& c = verdict_.criteria[static_cast<int>(reason) - 1];
  c.value = value;
  c.limit = limit;
  c.armed = armed;
  if (!armed) return;
  if (value > c.worst) c.worst = value;
  if (failed_now && !c.failed) {
    c.failed = true;
    c.fail_time = time;
    c.fail_value = value;
    if (verdict_.alive) {
      verdict_.alive = false;
      verdict_.failure = reason;
      verdict_.failure_time = time;
    }
  }
}

void SurvivalMonitor::Update(const SurvivalInput& in) {
  last_ = in;
  // One-foot phase: a foot unloaded for liftoff_time while the other carries the robot.
  for (int f = 0; f < kNumFeet; ++f) {
    if (in.normal_force[f] < config_.liftoff_force) {
      if (unloaded_since_[f] < 0.0) unloaded_since_[f] = in.time;
    } else {
      unloaded_since_[f] = -1.0;
    }
  }
  if (stance_foot_ < 0) {
    for (int f = 0; f < kNumFeet; ++f) {
      const int other = 1 - f;
      if (unloaded_since_[f] >= 0.0 && in.time - unloaded_since_[f] >= config_.liftoff_time - 1e-9 &&
          in.normal_force[other] >= config_.touchdown_force) {
        stance_foot_ = other;
        stance_origin_ = in.sole_position[other];
        break;
      }
    }
  }
  const bool one_foot = stance_foot_ >= 0;
  const double t = in.time;
  const double tilt = one_foot ? in.sole_tilt[stance_foot_] : 0.0;
  Check(FailureReason::kStanceTipped, one_foot, tilt, config_.stance_tilt_limit,
        tilt > config_.stance_tilt_limit, t);
  const double slip = stance_slip();
  Check(FailureReason::kStanceSlipped, one_foot, slip, config_.stance_slip_limit,
        slip > config_.stance_slip_limit, t);
  const double swing_force = one_foot ? in.normal_force[1 - stance_foot_] : 0.0;
  Check(FailureReason::kSwingTouchdown, one_foot, swing_force, config_.touchdown_force,
        swing_force > config_.touchdown_force, t);
  // Body contact: value = depth below the margin (positive = touching).
  const double depth = config_.body_contact_margin - in.lowest_body_point;
  Check(FailureReason::kBodyContact, true, depth, 0.0, depth > 0.0, t);
  Check(FailureReason::kTorsoTilt, true, in.torso_tilt, config_.torso_tilt_limit,
        in.torso_tilt > config_.torso_tilt_limit, t);
  const double exc = com_excursion();
  const bool window_end = hit_ && !recovery_checked_ && recovery_window_over(t);
  if (window_end) recovery_checked_ = true;
  Check(FailureReason::kComNotRecovered, hit_, exc, config_.com_recovery_tolerance,
        window_end && exc > config_.com_recovery_tolerance, t);
}

}  // namespace stork::sim
