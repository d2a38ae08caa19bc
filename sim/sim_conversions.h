#pragma once
// stork-sim's one file of IDL <-> simulator-core conversions: ground truth out, disturbance
// requests in (checked: non-finite numbers are rejected and counted), disturbance reports out.
// Shared types (SensorData, JointCommand) convert in common/dds/conversions.h.

#include <optional>
#include <string>
#include <variant>

#include <disturbance.h>
#include <disturbance_report.h>
#include <ground_truth.h>

#include "dds/conversions.h"
#include "sim/simulator.h"

namespace stork::sim {

/// GroundTruthSample -> GroundTruth (header.sent_ns is stamped by the Writer).
void ToMsg(const GroundTruthSample& in, stork::msg::GroundTruth& out);
/// GroundTruth -> GroundTruthSample; false (counted) on a non-finite value or non-unit quaternion.
bool FromMsg(const stork::msg::GroundTruth& in, GroundTruthSample& out,
             stork::dds::RejectionCounter& counter);

/// A decoded disturbance request: a ball or a push (values not yet range-checked; the core's
/// CheckBallSpec/CheckPushSpec do that), or the reason it cannot be decoded.
using DisturbanceRequest = std::variant<BallSpec, PushSpec>;
/// Disturbance -> request; std::nullopt with `error` set (and counted) on a non-finite number or
/// an unknown enum value.
std::optional<DisturbanceRequest> FromMsg(const stork::msg::Disturbance& in, std::string& error,
                                          stork::dds::RejectionCounter& counter);
/// Request -> Disturbance (used by stork-disturb and tests).
void ToMsg(const DisturbanceRequest& in, stork::msg::Disturbance& out);

/// DisturbanceOutcome -> DisturbanceReport (message truncated to the IDL's 95 characters).
void ToMsg(const DisturbanceOutcome& in, stork::msg::DisturbanceReport& out);

stork::msg::FailureReason ToMsg(FailureReason reason);
FailureReason FromMsg(stork::msg::FailureReason reason);

}  // namespace stork::sim
