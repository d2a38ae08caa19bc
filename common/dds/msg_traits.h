#pragma once
// Maps each IDL message type to its generated PubSubType, its topic and its flow (stream/event),
// so Writer<msg::SensorData> needs no further arguments.

#include <disturbancePubSubTypes.h>
#include <disturbance_reportPubSubTypes.h>
#include <ground_truthPubSubTypes.h>
#include <joint_commandPubSubTypes.h>
#include <robot_statePubSubTypes.h>
#include <sensor_dataPubSubTypes.h>
#include <swing_planPubSubTypes.h>
#include <wbc_diagnosticsPubSubTypes.h>

#include "dds/qos.h"
#include "dds/topics.h"

namespace stork::dds {

template <typename Msg>
struct MsgTraits;

#define STORK_DDS_MSG_TRAITS(MSG, TOPIC, FLOW)             \
  template <>                                              \
  struct MsgTraits<stork::msg::MSG> {                      \
    using PubSubType = stork::msg::MSG##PubSubType;        \
    static constexpr const char* kTopic = TOPIC;           \
    static constexpr Flow kFlow = FLOW;                    \
  }

STORK_DDS_MSG_TRAITS(SensorData, kSensorDataTopic, Flow::kStream);
STORK_DDS_MSG_TRAITS(GroundTruth, kGroundTruthTopic, Flow::kMonitor);
STORK_DDS_MSG_TRAITS(JointCommand, kJointCommandTopic, Flow::kStream);
STORK_DDS_MSG_TRAITS(RobotState, kRobotStateTopic, Flow::kStream);
STORK_DDS_MSG_TRAITS(SwingPlan, kSwingPlanTopic, Flow::kStream);
STORK_DDS_MSG_TRAITS(WbcDiagnostics, kWbcDiagnosticsTopic, Flow::kMonitor);
STORK_DDS_MSG_TRAITS(Disturbance, kDisturbanceTopic, Flow::kEvent);
STORK_DDS_MSG_TRAITS(DisturbanceReport, kDisturbanceReportTopic, Flow::kReport);

#undef STORK_DDS_MSG_TRAITS

}  // namespace stork::dds
