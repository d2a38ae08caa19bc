#include "stand_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stork::wbc {
namespace {

/// Quintic blend s(tau) with zero velocity and acceleration at both ends; tau = t / T.
struct Blend {
  double s = 0.0, ds = 0.0, dds = 0.0;  // [-], [1/s], [1/s^2]
};

Blend Quintic(double t, double T) {
  Blend b;
  if (t <= 0.0) return b;
  if (t >= T) {
    b.s = 1.0;
    return b;
  }
  const double x = t / T;
  const double x2 = x * x, x3 = x2 * x;
  b.s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
  b.ds = 30.0 * x2 * (1.0 - 2.0 * x + x2) / T;
  b.dds = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x2) / (T * T);
  return b;
}

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d ExpRotation(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

}  // namespace

const char* ToString(StandPhase phase) {
  switch (phase) {
    case StandPhase::kDoubleSupport: return "double_support";
    case StandPhase::kShift: return "shift_com";
    case StandPhase::kLift: return "lift_swing";
    case StandPhase::kHold: return "one_foot";
    case StandPhase::kSafe: return "safe";
  }
  return "?";
}

StandPlanner::StandPlanner(const StandConfig& stand, const ContactConfig& contact)
    : stand_(stand),
      contact_(contact),
      stance_(stand.stance),
      swing_(stand.stance == Foot::kLeft ? Foot::kRight : Foot::kLeft),
      side_(stand.stance == Foot::kLeft ? 1.0 : -1.0) {}

void StandPlanner::Reset() {
  started_ = false;
  lift_captured_ = false;
  hold_captured_ = false;
  resumed_ = false;
  targets_ = StandTargets{};
}

StartAssessment StandPlanner::Assess(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                                     const std::array<bool, kNumFeet>* contact) const {
  const int st = static_cast<int>(stance_);
  const int sw = static_cast<int>(swing_);
  StartAssessment a;
  // The stance sole's plane (its normal the stance foot's z axis), independent of the estimated
  // base orientation: both feet come from the same leg kinematics.
  const Eigen::Vector3d n = X_WF[st].rotation().col(2);
  const Eigen::Vector3d p0 =
      X_WF[st] * Eigen::Vector3d(contact_.sole_centre_x, 0.0, -contact_.sole_depth);
  a.swing_clearance = std::numeric_limits<double>::infinity();
  for (const double dx : {-0.5, 0.5}) {
    for (const double dy : {-0.5, 0.5}) {
      const Eigen::Vector3d corner =
          X_WF[sw] * Eigen::Vector3d(contact_.sole_centre_x + dx * contact_.sole_length,
                                     dy * contact_.sole_width, -contact_.sole_depth);
      a.swing_clearance = std::min(a.swing_clearance, n.dot(corner - p0));
    }
  }
  if (contact != nullptr) {
    a.contacts_known = true;
    a.contact = *contact;
  }
  if (!std::isfinite(a.swing_clearance)) {
    a.reason = "non-finite foot poses";
  } else if (a.swing_clearance < stand_.resume_min_clearance) {
    a.reason = "both soles down";
  } else if (a.contacts_known && !a.contact[st]) {
    a.reason = "swing sole lifted but the stance foot is not loaded";
  } else if (a.contacts_known && a.contact[sw]) {
    a.reason = "swing sole lifted but the swing foot is loaded";
  } else {
    a.on_one_foot = true;
    a.reason = a.contacts_known ? "swing sole lifted and unloaded, stance foot loaded"
                                : "swing sole lifted (contacts unknown)";
  }
  return a;
}

void StandPlanner::ResumeHold(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                              const Eigen::Vector3d& com, const Eigen::Matrix3d& R_WT,
                              const JointVector& q) {
  Reset();
  Capture(X_WF, com, R_WT, q);
  const int sw = static_cast<int>(swing_);
  // The nominal hold torso target, as the lift blends to it: R_shift exp(hold_rotvec).
  const Eigen::Matrix3d R_hold = R_shift_ * ExpRotation(hold_rotvec_);
  R_resume_ = R_WT;
  resume_rotvec_ = LogRotation(R_WT.transpose() * R_hold);
  com_lift_ = com;  // the CoM blend starts where the CoM is (no drift at the capture)
  q_lift_ = q;      // stance leg: held where it is; swing leg: blends to the hold posture
  swing_p1_ = X_WF[sw].translation();
  R_swing0_ = X_WF[sw].rotation();
  lift_captured_ = true;
  hold_captured_ = true;
  resumed_ = true;
}

void StandPlanner::UpdateResumed(double t, const Eigen::Vector3d& drift) {
  const int st = static_cast<int>(stance_);
  const int sw = static_cast<int>(swing_);
  StandTargets& g = targets_;
  const Blend b = Quintic(t, stand_.resume_blend_time);
  g.phase = StandPhase::kHold;
  const Eigen::Vector3d dcom = com_hold_ - com_lift_;
  g.com_p = com_lift_ + b.s * dcom + drift;
  g.com_v = b.ds * dcom;
  g.com_a = b.dds * dcom;
  g.com_weight.setOnes();
  g.R_torso = R_resume_ * ExpRotation(b.s * resume_rotvec_);
  const Eigen::Vector3d axis_W = R_resume_ * resume_rotvec_;
  g.w_torso = b.ds * axis_W;
  g.dw_torso = b.dds * axis_W;
  g.mode[st] = FootMode::kFlat;
  g.mode[sw] = FootMode::kSwing;
  g.min_force[st] = contact_.min_normal_force;
  g.min_force[sw] = contact_.min_normal_force;
  g.swing_active = true;
  g.load_share[st] = 1.0;
  g.load_share[sw] = 0.0;
  g.swing_p = swing_p1_ + drift;
  g.swing_v.setZero();
  g.swing_a.setZero();
  g.R_swing = R_swing0_;
  g.w_swing.setZero();
  g.dw_swing.setZero();
  g.swing_weight = Eigen::Vector3d::Ones();
  const int o = 5 * sw;
  g.posture = q_lift_;
  g.posture.segment<5>(o) += b.s * (q_hold_.segment<5>(o) - q_lift_.segment<5>(o));
}

Eigen::Vector3d StandPlanner::SwingEdgePoint() const {
  // The swing foot's inner edge faces the stance foot: +y of its frame for a left stance.
  return {contact_.sole_centre_x, side_ * 0.5 * contact_.sole_width, -contact_.sole_depth};
}

void StandPlanner::Capture(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                           const Eigen::Vector3d& com, const Eigen::Matrix3d& R_WT,
                           const JointVector& q) {
  const int st = static_cast<int>(stance_);
  com0_ = com;
  R0_ = R_WT;
  q0_ = q;
  const Eigen::Isometry3d& X_st = X_WF[st];
  sole_centre_ = X_st * Eigen::Vector3d(contact_.sole_centre_x, 0.0, -contact_.sole_depth);
  // Heading of the stance foot (its x axis projected on the ground).
  Eigen::Vector3d heading = X_st.rotation().col(0);
  heading.z() = 0.0;
  const double yaw_foot = std::atan2(heading.y(), heading.x());
  const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(yaw_foot, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Offsets: x forward, y towards the swing side (-side_ in W), z height above the sole.
  com_hold_ = sole_centre_ + R_yaw * Eigen::Vector3d(stand_.com_offset.x(),
                                                     -side_ * stand_.com_offset.y(), 0.0);
  com_hold_.z() = sole_centre_.z() + stand_.com_offset.z();
  // Torso target: roll and yaw towards the stance side, pitch forward, about the start heading.
  const auto torso = [&](const Eigen::Vector3d& rpy) -> Eigen::Matrix3d {
    return R_yaw * Eigen::AngleAxisd(side_ * rpy.z(), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(-side_ * rpy.x(), Eigen::Vector3d::UnitX());
  };
  R_shift_ = torso(stand_.shift_torso_rpy);
  torso_rotvec_ = LogRotation(R0_.transpose() * R_shift_);
  hold_rotvec_ = LogRotation(R_shift_.transpose() * torso(stand_.torso_rpy));
  // Swing leg posture target (hip yaw and roll signed towards the stance side).
  q_hold_ = q0_;
  const int o = 5 * static_cast<int>(swing_);
  q_hold_[o + 0] = side_ * stand_.swing_posture[0];
  q_hold_[o + 1] = side_ * stand_.swing_posture[1];
  q_hold_[o + 2] = stand_.swing_posture[2];
  q_hold_[o + 3] = stand_.swing_posture[3];
  q_hold_[o + 4] = stand_.swing_posture[4];
  started_ = true;
}

const StandTargets& StandPlanner::Update(double t,
                                         const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                                         const Eigen::Vector3d& com, const Eigen::Matrix3d& R_WT,
                                         const JointVector& q) {
  if (!started_) Capture(X_WF, com, R_WT, q);
  const int st = static_cast<int>(stance_);
  const int sw = static_cast<int>(swing_);
  StandTargets& g = targets_;
  const double t_shift = stand_.settle_time;
  const double t_lift = t_shift + stand_.lift_fraction * stand_.shift_time;
  const double t_hold = hold_start_time();
  // Targets follow the stance sole as it is measured now: an estimator's base-position drift
  // moves the measured feet and CoM together, so CoM-minus-foot stays drift-free. Captured
  // positions are stored relative to the drift at their capture.
  const Eigen::Vector3d drift =
      X_WF[st] * Eigen::Vector3d(contact_.sole_centre_x, 0.0, -contact_.sole_depth) - sole_centre_;
  if (resumed_) {
    UpdateResumed(t, drift);
    return g;
  }

  // Before the lift: CoM x, z and the torso blend over the shift; the lateral CoM row is weighted
  // down (it follows the torso roll). From the lift: the CoM blends from where the shift left it
  // to the hold target, the torso from the shift target to the hold target.
  if (t < t_lift) {
    const Blend b = Quintic(t - t_shift, stand_.shift_time);
    Eigen::Vector3d dcom = com_hold_ - com0_;
    dcom.y() *= stand_.shift_com_lateral_weight < 1.0 ? 0.0 : 1.0;
    g.com_p = com0_ + b.s * dcom;
    g.com_v = b.ds * dcom;
    g.com_a = b.dds * dcom;
    g.com_weight = Eigen::Vector3d(1.0, std::min(1.0, stand_.shift_com_lateral_weight), 1.0);
    g.R_torso = R0_ * ExpRotation(b.s * torso_rotvec_);
    const Eigen::Vector3d axis_W = R0_ * torso_rotvec_;
    g.w_torso = b.ds * axis_W;
    g.dw_torso = b.dds * axis_W;
  } else {
    if (!lift_captured_) com_lift_ = com - drift;
    const double t_com = stand_.lift_com_start * stand_.lift_time;
    const Blend b = Quintic(t - t_lift - t_com, stand_.lift_time - t_com);
    const Eigen::Vector3d dcom = com_hold_ - com_lift_;
    g.com_p = com_lift_ + b.s * dcom;
    g.com_v = b.ds * dcom;
    g.com_a = b.dds * dcom;
    g.com_weight.setOnes();
    g.R_torso = R_shift_ * ExpRotation(b.s * hold_rotvec_);
    const Eigen::Vector3d axis_W = R_shift_ * hold_rotvec_;
    g.w_torso = b.ds * axis_W;
    g.dw_torso = b.dds * axis_W;
  }
  g.com_p += drift;
  g.mode[st] = FootMode::kFlat;
  g.min_force[st] = contact_.min_normal_force;
  g.min_force[sw] = contact_.min_normal_force;

  if (t < t_shift) {
    g.phase = StandPhase::kDoubleSupport;
    g.mode[sw] = FootMode::kFlat;
    g.swing_active = false;
    g.load_share[st] = 0.5;
    g.load_share[sw] = 0.5;
    g.posture = q0_;
  } else if (t < t_lift) {
    g.phase = StandPhase::kShift;
    g.mode[sw] = FootMode::kEdge;
    g.min_force[st] = std::max(contact_.min_normal_force, stand_.shift_min_stance_force);
    g.min_force[sw] = 0.0;
    g.swing_active = false;
    const double share = 0.5 * (1.0 - std::min(1.0, (t - t_shift) / std::max(t_lift - t_shift, 1e-3)));
    g.load_share[sw] = share;
    g.load_share[st] = 1.0 - share;
    g.posture = q0_;
  } else {
    if (!lift_captured_) {
      q_lift_ = q;
      swing_p0_ = X_WF[sw].translation() - drift;
      R_swing0_ = X_WF[sw].rotation();
      Eigen::Vector3d heading = X_WF[st].rotation().col(0);
      heading.z() = 0.0;
      const double yaw = std::atan2(heading.y(), heading.x());
      const Eigen::Matrix3d R_yaw =
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      swing_p1_ = swing_p0_ + R_yaw * Eigen::Vector3d(stand_.swing_lift.x(),
                                                      side_ * stand_.swing_lift.y(),
                                                      stand_.swing_lift.z());
      // Swing foot orientation target: roll and yaw towards the stance side, about the heading.
      const Eigen::Matrix3d R_sw1 =
          R_yaw * Eigen::AngleAxisd(side_ * stand_.swing_rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(stand_.swing_rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(-side_ * stand_.swing_rpy.x(), Eigen::Vector3d::UnitX());
      swing_rotvec_ = LogRotation(R_swing0_.transpose() * R_sw1);
      lift_captured_ = true;
    }
    g.mode[sw] = FootMode::kSwing;
    g.swing_active = true;
    g.load_share[sw] = 0.0;
    g.load_share[st] = 1.0;
    const int o = 5 * sw;
    if (t < t_hold) {
      // Lift: the height rises first (quintic over lift_height_fraction of the lift), then the
      // foot moves horizontally and turns to swing_rpy; the posture regulariser moves the leg
      // towards the hold posture along with it.
      const double T = stand_.lift_time;
      const double t0h = stand_.lift_horizontal_start * T;
      const Blend lz = Quintic(t - t_lift, stand_.lift_height_fraction * T);
      const Blend lh = Quintic(t - t_lift - t0h, T - t0h);
      const Eigen::Vector3d d = swing_p1_ - swing_p0_;
      const Eigen::Vector3d sz(0.0, 0.0, 1.0);
      const Eigen::Vector3d sh(1.0, 1.0, 0.0);
      g.phase = StandPhase::kLift;
      g.swing_p = swing_p0_ + (lz.s * sz + lh.s * sh).cwiseProduct(d);
      g.swing_v = (lz.ds * sz + lh.ds * sh).cwiseProduct(d);
      g.swing_a = (lz.dds * sz + lh.dds * sh).cwiseProduct(d);
      g.R_swing = R_swing0_ * ExpRotation(lh.s * swing_rotvec_);
      const Eigen::Vector3d axis = R_swing0_ * swing_rotvec_;
      g.w_swing = lh.ds * axis;
      g.dw_swing = lh.dds * axis;
      g.swing_weight = Eigen::Vector3d::Ones();
      g.posture = q_lift_;
      g.posture.segment<5>(o) += lh.s * (q_hold_.segment<5>(o) - q_lift_.segment<5>(o));
    } else {
      // Hold: the swing reference is where the foot is when the hold starts (the paper's
      // "initial value" of the WBC-only baseline).
      if (!hold_captured_) {
        swing_p1_ = X_WF[sw].translation() - drift;
        R_swing0_ = X_WF[sw].rotation();
        q_lift_.segment<5>(o) = q_hold_.segment<5>(o);
        hold_captured_ = true;
      }
      g.phase = StandPhase::kHold;
      g.swing_p = swing_p1_;
      g.swing_v.setZero();
      g.swing_a.setZero();
      g.R_swing = R_swing0_;
      g.w_swing.setZero();
      g.dw_swing.setZero();
      g.swing_weight = Eigen::Vector3d::Ones();
      g.posture = q_lift_;
    }
  }
  if (g.swing_active) g.swing_p += drift;
  return g;
}

}  // namespace stork::wbc
