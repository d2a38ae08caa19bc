#include "swing_plan_sampling.h"

#include <algorithm>

namespace stork::wbc {

SwingReference SampleSwingPlan(const planner::SwingPlanResult& plan, double lookahead) {
  SwingReference r;
  if (plan.horizon <= 0 || plan.dt <= 0.0) return r;
  // Entry k is the state at (k+1) dt; acceleration k acts over [k dt, (k+1) dt]. Back out the
  // state at t_0 from entry 0, then step through the segments.
  const double dt = plan.dt;
  const Eigen::Vector3d a0 = plan.swing_acceleration.col(0);
  Eigen::Vector3d v = plan.swing_velocity.col(0) - a0 * dt;
  Eigen::Vector3d p = plan.swing_position.col(0) - v * dt - 0.5 * a0 * dt * dt;
  double t = std::clamp(lookahead, 0.0, dt * plan.horizon);
  int k = 0;
  while (t >= dt && k + 1 < plan.horizon) {
    p = plan.swing_position.col(k);
    v = plan.swing_velocity.col(k);
    t -= dt;
    ++k;
  }
  const Eigen::Vector3d a = plan.swing_acceleration.col(std::min(k, plan.horizon - 1));
  r.p = p + v * t + 0.5 * a * t * t;
  r.v = v + a * t;
  r.a = a;
  return r;
}

}  // namespace stork::wbc
