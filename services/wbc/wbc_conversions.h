#pragma once
// stork-wbc's one file of IDL <-> WBC-core conversions. RobotState -> FloatingBaseState and
// TorqueCommand -> JointCommand are the shared ones of common/dds/conversions.h; this adds the
// SwingPlan in (as the planner core's SwingPlanResult, so the swing reference is sampled by the same
// function as in the in-process loop, stork::wbc::SampleSwingPlan) and the diagnostics out.

#include <robot_state.h>
#include <swing_plan.h>
#include <wbc_diagnostics.h>

#include "dds/conversions.h"
#include "tpmpc.h"
#include "whole_body_controller.h"

namespace stork::wbc {

/// RobotState -> FloatingBaseState: dds::FromMsg's checks (finite; base quaternion unit within
/// dds::kUnitQuaternionTolerance), but the quaternion is passed on bit for bit, not renormalised:
/// the WBC core normalises it itself, as it does for the in-process loop's state, so the DDS
/// pipeline computes the same torques (renormalising an already normalised quaternion changes its
/// last bits in about a third of cases). False (counted) on a rejected message.
bool FromMsg(const stork::msg::RobotState& in, FloatingBaseState& out, dds::RejectionCounter& counter);

/// SwingPlan -> SwingPlanResult (horizon, dt, swing position/velocity/acceleration, CoM, status,
/// shifted, iterations, solve time; torso_position is not on the wire and is left zero). The
/// message has no `valid` flag: a plan is valid unless it is the planner's "never had a plan and
/// the input was not finite" answer (status QP_INVALID_INPUT, shifted, every entry zero) or has no
/// horizon. False (counted in `counter`) on a non-finite entry or a horizon > 64; `out.valid` is
/// then false. Resizes out's matrices only when the horizon changes.
bool FromMsg(const stork::msg::SwingPlan& in, planner::SwingPlanResult& out,
             dds::RejectionCounter& counter);

/// qp::Status -> its msg::QpStatus code (the level_status fields carry these codes).
std::uint32_t QpStatusCode(qp::Status status);

/// WbcOutput -> WbcDiagnostics; header tick/stamp from the output's command stamp (= the
/// RobotState's); sent_ns is stamped by the Writer.
void ToMsg(const WbcOutput& in, stork::msg::WbcDiagnostics& out);

}  // namespace stork::wbc
