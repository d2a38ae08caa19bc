#include "planner_conversions.h"

#include <algorithm>
#include <limits>

namespace stork::planner {

bool FromMsg(const stork::msg::RobotState& in, PlannerInput& out, dds::RejectionCounter& counter) {
  out.state.stamp = dds::FromMsg(in.header());
  bool ok = dds::FromMsg(in, out.state, counter) &&
            dds::CheckFinite(in.com_position(), "com_position", counter);
  if (ok) {
    out.com_position = dds::FromMsg(in.com_position());
    for (int f = 0; f < kNumFeet; ++f) {
      out.foot_contact[static_cast<std::size_t>(f)] = in.foot_contact()[static_cast<std::size_t>(f)];
    }
    return true;
  }
  out.state.base_position.setConstant(std::numeric_limits<double>::quiet_NaN());
  return false;
}

stork::msg::QpStatus ToMsg(qp::Status status) {
  switch (status) {
    case qp::Status::kOptimal: return stork::msg::QP_OPTIMAL;
    case qp::Status::kInfeasible: return stork::msg::QP_INFEASIBLE;
    case qp::Status::kIterationLimit: return stork::msg::QP_ITERATION_LIMIT;
    case qp::Status::kNotConvex: return stork::msg::QP_NOT_CONVEX;
    case qp::Status::kInvalidInput: return stork::msg::QP_INVALID_INPUT;
  }
  return stork::msg::QP_INVALID_INPUT;
}

void ToMsg(const SwingPlanResult& in, const TickStamp& stamp, stork::msg::SwingPlan& out) {
  dds::ToMsg(stamp, out.header());
  const int n = std::min(in.horizon, kMaxHorizon);
  out.horizon(static_cast<std::uint16_t>(n));
  out.dt(in.dt);
  for (int k = 0; k < kMaxHorizon; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k < n) {
      dds::ToMsg(Eigen::Vector3d(in.swing_position.col(k)), out.swing_position()[i]);
      dds::ToMsg(Eigen::Vector3d(in.swing_velocity.col(k)), out.swing_velocity()[i]);
      dds::ToMsg(Eigen::Vector3d(in.swing_acceleration.col(k)), out.swing_acceleration()[i]);
      dds::ToMsg(Eigen::Vector3d(in.com_position.col(k)), out.com_position()[i]);
    } else {
      out.swing_position()[i] = stork::msg::Vector3();
      out.swing_velocity()[i] = stork::msg::Vector3();
      out.swing_acceleration()[i] = stork::msg::Vector3();
      out.com_position()[i] = stork::msg::Vector3();
    }
  }
  out.status(ToMsg(in.status));
  out.shifted(in.shifted);
  out.iterations(static_cast<std::uint32_t>(std::max(0, in.iterations)));
  out.solve_time_us(in.solve_time_us);
}

}  // namespace stork::planner
