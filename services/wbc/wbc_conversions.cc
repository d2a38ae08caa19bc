#include "wbc_conversions.h"

#include <cmath>
#include <string>

namespace stork::wbc {
namespace {

bool IsZero(const stork::msg::Vector3& v) { return v.x() == 0.0 && v.y() == 0.0 && v.z() == 0.0; }

}  // namespace

bool FromMsg(const stork::msg::RobotState& in, FloatingBaseState& out, dds::RejectionCounter& counter) {
  if (!dds::FromMsg(in, out, counter)) return false;
  const auto& q = in.base_orientation();
  out.base_orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  return true;
}

bool FromMsg(const stork::msg::SwingPlan& in, planner::SwingPlanResult& out,
             dds::RejectionCounter& counter) {
  out.valid = false;
  const int n = in.horizon();
  if (n > planner::kMaxHorizon) {
    return dds::RejectNonFinite("horizon (" + std::to_string(n) + " > 64)", counter);
  }
  if (!dds::CheckFinite(in.dt(), "dt", counter)) return false;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!dds::CheckFinite(in.swing_position()[i], "swing_position", counter) ||
        !dds::CheckFinite(in.swing_velocity()[i], "swing_velocity", counter) ||
        !dds::CheckFinite(in.swing_acceleration()[i], "swing_acceleration", counter) ||
        !dds::CheckFinite(in.com_position()[i], "com_position", counter)) {
      return false;
    }
  }
  if (out.swing_position.cols() != n) {
    out.swing_position.resize(3, n);
    out.swing_velocity.resize(3, n);
    out.swing_acceleration.resize(3, n);
    out.torso_position.setZero(3, n);
    out.com_position.resize(3, n);
  }
  bool all_zero = true;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    out.swing_position.col(k) = dds::FromMsg(in.swing_position()[i]);
    out.swing_velocity.col(k) = dds::FromMsg(in.swing_velocity()[i]);
    out.swing_acceleration.col(k) = dds::FromMsg(in.swing_acceleration()[i]);
    out.com_position.col(k) = dds::FromMsg(in.com_position()[i]);
    all_zero = all_zero && IsZero(in.swing_position()[i]) && IsZero(in.swing_velocity()[i]) &&
               IsZero(in.swing_acceleration()[i]) && IsZero(in.com_position()[i]);
  }
  out.horizon = n;
  out.dt = in.dt();
  switch (in.status()) {
    case stork::msg::QP_OPTIMAL: out.status = qp::Status::kOptimal; break;
    case stork::msg::QP_INFEASIBLE: out.status = qp::Status::kInfeasible; break;
    case stork::msg::QP_ITERATION_LIMIT: out.status = qp::Status::kIterationLimit; break;
    case stork::msg::QP_NOT_CONVEX: out.status = qp::Status::kNotConvex; break;
    default: out.status = qp::Status::kInvalidInput; break;
  }
  out.shifted = in.shifted();
  out.iterations = static_cast<int>(in.iterations());
  out.solve_time_us = in.solve_time_us();
  const bool never_planned = out.status == qp::Status::kInvalidInput && out.shifted && all_zero;
  out.valid = n > 0 && in.dt() > 0.0 && !never_planned;
  return true;
}

std::uint32_t QpStatusCode(qp::Status status) {
  switch (status) {
    case qp::Status::kOptimal: return stork::msg::QP_OPTIMAL;
    case qp::Status::kInfeasible: return stork::msg::QP_INFEASIBLE;
    case qp::Status::kIterationLimit: return stork::msg::QP_ITERATION_LIMIT;
    case qp::Status::kNotConvex: return stork::msg::QP_NOT_CONVEX;
    case qp::Status::kInvalidInput: return stork::msg::QP_INVALID_INPUT;
  }
  return stork::msg::QP_INVALID_INPUT;
}

void ToMsg(const WbcOutput& in, stork::msg::WbcDiagnostics& out) {
  dds::ToMsg(in.command.stamp, out.header());
  out.phase(static_cast<stork::msg::StandPhase>(static_cast<int>(in.phase)));
  for (std::size_t i = 0; i < 3; ++i) {
    out.level_status()[i] = QpStatusCode(in.level_status[i]);
    out.level_residual()[i] = in.level_residual[i];
  }
  dds::ToMsg(in.com_error, out.com_error());
  dds::ToMsg(in.torso_error, out.torso_orientation_error());
  dds::ToMsg(in.swing_error, out.swing_error());
  out.plan_used(in.plan_used);
  out.solve_time_us(in.solve_time_us);
}

}  // namespace stork::wbc
