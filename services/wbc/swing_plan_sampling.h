#pragma once
// The swing-foot reference the WBC tracks, sampled from a SwingPlan. The one function for it:
// stork-wbc (from the received plan) and the in-process loop (from the planner core's result)
// both call it, so both give the WBC the same reference.

#include "tpmpc.h"
#include "whole_body_controller.h"

namespace stork::wbc {

/// The swing reference at `lookahead` seconds into `plan` (clamped to [0, horizon dt]), on its
/// piecewise-constant-acceleration trajectory: entry k is the state at (k+1) dt, acceleration k
/// acts over [k dt, (k+1) dt]. A plan with no horizon gives the zero reference. No allocation.
SwingReference SampleSwingPlan(const planner::SwingPlanResult& plan, double lookahead);

}  // namespace stork::wbc
