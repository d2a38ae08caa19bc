#pragma once
// The one place where stork-planner's IDL messages become core types and back.

#include <robot_state.h>
#include <swing_plan.h>

#include "dds/conversions.h"
#include "qp/dense_qp.h"
#include "swing_planner.h"
#include "tpmpc.h"

namespace stork::planner {

/// RobotState -> PlannerInput. A message with a non-finite or malformed field is counted in
/// `counter` and returns false; `out` then holds a non-finite state so that the planner answers
/// with its invalid-input fallback (a SwingPlan is still published for the tick).
bool FromMsg(const stork::msg::RobotState& in, PlannerInput& out, dds::RejectionCounter& counter);

stork::msg::QpStatus ToMsg(qp::Status status);

/// SwingPlanResult -> SwingPlan with header tick and stamp of the RobotState it answers.
/// header.sent_ns is left for the Writer.
void ToMsg(const SwingPlanResult& in, const TickStamp& stamp, stork::msg::SwingPlan& out);

}  // namespace stork::planner
