#include "sim/sim_conversions.h"

namespace stork::sim {
namespace {

using stork::dds::CheckFinite;
using stork::dds::FromMsg;
using stork::dds::ToMsg;

void FromJoints(const JointVector& v, std::array<double, kNumJoints>& a) {
  Eigen::Map<JointVector>(a.data()) = v;
}

JointVector ToJoints(const std::array<double, kNumJoints>& a) {
  return Eigen::Map<const JointVector>(a.data());
}

}  // namespace

stork::msg::FailureReason ToMsg(FailureReason reason) {
  return static_cast<stork::msg::FailureReason>(static_cast<int>(reason));
}

FailureReason FromMsg(stork::msg::FailureReason reason) {
  return static_cast<FailureReason>(static_cast<int>(reason));
}

void ToMsg(const GroundTruthSample& in, stork::msg::GroundTruth& out) {
  ToMsg(in.stamp, out.header());
  ToMsg(in.state.base_position, out.base_position());
  ToMsg(in.state.base_orientation, out.base_orientation());
  ToMsg(in.state.base_linear_velocity, out.base_linear_velocity());
  ToMsg(in.state.base_angular_velocity, out.base_angular_velocity());
  FromJoints(in.state.joint_position, out.joint_position());
  FromJoints(in.state.joint_velocity, out.joint_velocity());
  ToMsg(in.com_position, out.com_position());
  ToMsg(in.com_velocity, out.com_velocity());
  ToMsg(in.centroidal_angular_momentum, out.centroidal_angular_momentum());
  for (int f = 0; f < kNumFeet; ++f) {
    ToMsg(in.foot_position[f], out.foot_position()[f]);
    ToMsg(in.foot_orientation[f], out.foot_orientation()[f]);
    out.foot_normal_force()[f] = in.foot_normal_force[f];
  }
  out.torso_tilt(in.torso_tilt);
  out.stance_slip(in.stance_slip);
  out.stance_tilt(in.stance_tilt);
  out.com_excursion(in.com_excursion);
  out.one_foot_phase(in.one_foot_phase);
  out.alive(in.alive);
  out.failure(ToMsg(in.failure));
  out.rejected_commands(in.rejected_commands);
  out.clipped_commands(in.clipped_commands);
}

bool FromMsg(const stork::msg::GroundTruth& in, GroundTruthSample& out,
             stork::dds::RejectionCounter& counter) {
  if (!CheckFinite(in.base_position(), "base_position", counter) ||
      !stork::dds::CheckQuaternion(in.base_orientation(), "base_orientation",
                                   out.state.base_orientation, counter) ||
      !CheckFinite(in.base_linear_velocity(), "base_linear_velocity", counter) ||
      !CheckFinite(in.base_angular_velocity(), "base_angular_velocity", counter) ||
      !CheckFinite(in.joint_position(), "joint_position", counter) ||
      !CheckFinite(in.joint_velocity(), "joint_velocity", counter) ||
      !CheckFinite(in.com_position(), "com_position", counter) ||
      !CheckFinite(in.com_velocity(), "com_velocity", counter) ||
      !CheckFinite(in.centroidal_angular_momentum(), "centroidal_angular_momentum", counter) ||
      !CheckFinite(in.foot_normal_force(), "foot_normal_force", counter) ||
      !CheckFinite(in.torso_tilt(), "torso_tilt", counter) ||
      !CheckFinite(in.stance_slip(), "stance_slip", counter) ||
      !CheckFinite(in.stance_tilt(), "stance_tilt", counter) ||
      !CheckFinite(in.com_excursion(), "com_excursion", counter)) {
    return false;
  }
  for (int f = 0; f < kNumFeet; ++f) {
    if (!CheckFinite(in.foot_position()[f], "foot_position", counter) ||
        !stork::dds::CheckQuaternion(in.foot_orientation()[f], "foot_orientation",
                                     out.foot_orientation[f], counter)) {
      return false;
    }
    out.foot_position[f] = FromMsg(in.foot_position()[f]);
    out.foot_normal_force[f] = in.foot_normal_force()[f];
  }
  out.stamp = FromMsg(in.header());
  out.state.stamp = out.stamp;
  out.state.base_position = FromMsg(in.base_position());
  out.state.base_linear_velocity = FromMsg(in.base_linear_velocity());
  out.state.base_angular_velocity = FromMsg(in.base_angular_velocity());
  out.state.joint_position = ToJoints(in.joint_position());
  out.state.joint_velocity = ToJoints(in.joint_velocity());
  out.com_position = FromMsg(in.com_position());
  out.com_velocity = FromMsg(in.com_velocity());
  out.centroidal_angular_momentum = FromMsg(in.centroidal_angular_momentum());
  out.torso_tilt = in.torso_tilt();
  out.stance_slip = in.stance_slip();
  out.stance_tilt = in.stance_tilt();
  out.com_excursion = in.com_excursion();
  out.one_foot_phase = in.one_foot_phase();
  out.alive = in.alive();
  out.failure = FromMsg(in.failure());
  out.rejected_commands = in.rejected_commands();
  out.clipped_commands = in.clipped_commands();
  return true;
}

std::optional<DisturbanceRequest> FromMsg(const stork::msg::Disturbance& in, std::string& error,
                                          stork::dds::RejectionCounter& counter) {
  if (in.kind() == stork::msg::DISTURBANCE_BALL) {
    if (!CheckFinite(in.ball_mass(), "ball_mass", counter) ||
        !CheckFinite(in.ball_radius(), "ball_radius", counter) ||
        !CheckFinite(in.ball_drop_height(), "ball_drop_height", counter)) {
      error = "non-finite " + counter.last_field;
      return std::nullopt;
    }
    if (in.ball_from() != stork::msg::BALL_FROM_FRONT && in.ball_from() != stork::msg::BALL_FROM_SIDE) {
      error = "unknown ball direction";
      ++counter.non_finite;
      counter.last_field = "ball_from";
      return std::nullopt;
    }
    BallSpec b;
    b.id = in.id();
    b.mass = in.ball_mass();
    b.radius = in.ball_radius();
    b.drop_height = in.ball_drop_height();
    b.from = in.ball_from() == stork::msg::BALL_FROM_FRONT ? BallFrom::kFront : BallFrom::kSide;
    return b;
  }
  if (in.kind() == stork::msg::DISTURBANCE_PUSH) {
    if (!CheckFinite(in.push_force(), "push_force", counter) ||
        !CheckFinite(in.push_duration(), "push_duration", counter) ||
        !CheckFinite(in.push_direction(), "push_direction", counter) ||
        !CheckFinite(in.push_point(), "push_point", counter)) {
      error = "non-finite " + counter.last_field;
      return std::nullopt;
    }
    PushSpec p;
    p.id = in.id();
    p.force = in.push_force();
    p.duration = in.push_duration();
    p.direction = FromMsg(in.push_direction());
    p.body = in.push_body().c_str();
    p.point = FromMsg(in.push_point());
    return p;
  }
  error = "unknown disturbance kind";
  ++counter.non_finite;
  counter.last_field = "kind";
  return std::nullopt;
}

void ToMsg(const DisturbanceRequest& in, stork::msg::Disturbance& out) {
  if (const auto* b = std::get_if<BallSpec>(&in)) {
    out.id(b->id);
    out.kind(stork::msg::DISTURBANCE_BALL);
    out.ball_mass(b->mass);
    out.ball_radius(b->radius);
    out.ball_drop_height(b->drop_height);
    out.ball_from(b->from == BallFrom::kFront ? stork::msg::BALL_FROM_FRONT : stork::msg::BALL_FROM_SIDE);
  } else {
    const auto& p = std::get<PushSpec>(in);
    out.id(p.id);
    out.kind(stork::msg::DISTURBANCE_PUSH);
    out.push_force(p.force);
    out.push_duration(p.duration);
    ToMsg(p.direction, out.push_direction());
    out.push_body() = p.body.substr(0, 32);
    ToMsg(p.point, out.push_point());
  }
}

void ToMsg(const DisturbanceOutcome& in, stork::msg::DisturbanceReport& out) {
  out.id(in.id);
  switch (in.state) {
    case DisturbanceState::kAccepted: out.state(stork::msg::DISTURBANCE_ACCEPTED); break;
    case DisturbanceState::kRejected: out.state(stork::msg::DISTURBANCE_REJECTED); break;
    case DisturbanceState::kDone: out.state(stork::msg::DISTURBANCE_DONE); break;
  }
  ToMsg(in.impulse, out.impulse());
  out.impulse_norm(in.impulse_norm);
  out.peak_force(in.peak_force);
  out.contact_duration(in.contact_duration);
  out.survived(in.survived);
  out.failure(ToMsg(in.failure));
  out.message() = in.message.substr(0, 95);
}

}  // namespace stork::sim
