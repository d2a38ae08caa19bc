#include "disturb_msg.h"

#include <fmt/format.h>

namespace stork::disturb {
namespace {

const char* FailureName(stork::msg::FailureReason f) {
  switch (f) {
    case stork::msg::FAILURE_NONE: return "none";
    case stork::msg::FAILURE_STANCE_TIPPED: return "stance_tipped";
    case stork::msg::FAILURE_STANCE_SLIPPED: return "stance_slipped";
    case stork::msg::FAILURE_SWING_TOUCHDOWN: return "swing_touchdown";
    case stork::msg::FAILURE_BODY_CONTACT: return "body_contact";
    case stork::msg::FAILURE_TORSO_TILT: return "torso_tilt";
    case stork::msg::FAILURE_COM_NOT_RECOVERED: return "com_not_recovered";
  }
  return "unknown";
}

void Set(const std::array<double, 3>& v, stork::msg::Vector3& out) {
  out.x(v[0]);
  out.y(v[1]);
  out.z(v[2]);
}

}  // namespace

void ToMsg(const Request& in, std::uint32_t id, stork::msg::Disturbance& out) {
  out.id(id);
  out.start_time(in.start_time);
  if (in.kind == Request::Kind::kBall) {
    out.kind(stork::msg::DISTURBANCE_BALL);
    out.ball_mass(in.mass);
    out.ball_radius(in.radius);
    out.ball_drop_height(in.drop_height);
    out.ball_from(in.from_side ? stork::msg::BALL_FROM_SIDE : stork::msg::BALL_FROM_FRONT);
  } else {
    out.kind(stork::msg::DISTURBANCE_PUSH);
    out.push_force(in.force);
    out.push_duration(in.duration);
    Set(in.direction, out.push_direction());
    out.push_body() = in.body;
    Set(in.point, out.push_point());
  }
}

std::string Describe(const Request& r) {
  if (r.kind == Request::Kind::kBall) {
    return fmt::format("ball {:g} kg from {}", r.mass, r.from_side ? "side" : "front");
  }
  return fmt::format("push {:g} N for {:g} s along ({:.3g}, {:.3g}, {:.3g}) on {}", r.force, r.duration,
                     r.direction[0], r.direction[1], r.direction[2], r.body);
}

std::string DescribeImpulse(const stork::msg::DisturbanceReport& r) {
  return fmt::format("impulse {:.3f} N s (vector in W: {:.3f}, {:.3f}, {:.3f}), peak force {:.1f} N, contact {:.3f} s",
                     r.impulse_norm(), r.impulse().x(), r.impulse().y(), r.impulse().z(), r.peak_force(),
                     r.contact_duration());
}

std::string DescribeVerdict(const stork::msg::DisturbanceReport& r) {
  std::string v = r.survived() ? "survived" : fmt::format("failed: {}", FailureName(r.failure()));
  const std::string msg = r.message().c_str();
  if (!msg.empty()) v += " (" + msg + ")";
  return v;
}

}  // namespace stork::disturb
