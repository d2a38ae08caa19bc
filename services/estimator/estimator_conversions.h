#pragma once
// stork-estimator's one file of IDL <-> estimator-core conversions. SensorData converts in
// common/dds/conversions.h; this adds the estimate out and, for the `perfect` mode, the kinematic
// part of GroundTruth in (common/dds has no GroundTruth conversion, and stork-sim's lives in the
// simulator library, which this process should not link).

#include <ground_truth.h>
#include <robot_state.h>

#include "dds/conversions.h"
#include "estimator.h"

namespace stork::estimator {

/// RobotStateEstimate -> RobotState (header.tick/stamp_ns from the estimate's stamp; sent_ns is
/// stamped by the Writer).
void ToMsg(const RobotStateEstimate& in, stork::msg::RobotState& out);

/// GroundTruth -> FloatingBaseState (base pose and twist in W, joints); false (counted in
/// `counter`) on a non-finite value or a non-unit quaternion.
bool FromMsg(const stork::msg::GroundTruth& in, FloatingBaseState& out,
             stork::dds::RejectionCounter& counter);

stork::msg::EstimatorMode ToMsg(EstimatorMode mode);

}  // namespace stork::estimator
