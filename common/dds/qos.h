#pragma once
// QoS profile selection. Every QoS setting lives in deploy/qos/stork_qos.xml; code only picks a
// profile by name (STYLE.md: "QoS lives in XML profiles selected by name") and never sets QoS after.

#include <optional>
#include <string>
#include <vector>

namespace stork::dds {

/// Timing mode of a run (DESIGN.md "Timing modes").
enum class Mode {
  kLockstep,  ///< the simulator waits for the command of every tick; every sample is delivered
  kRealtime,  ///< wall-clock 1 kHz, newest sample wins (zero-order hold)
};

/// Kind of data flow, which decides the profile family.
enum class Flow {
  kStream,   ///< control path, one sample per tick (SensorData, JointCommand, RobotState, SwingPlan)
  kMonitor,  ///< evaluation/diagnostics, one sample per tick (GroundTruth, WbcDiagnostics)
  kEvent,   ///< rare requests (Disturbance); volatile; same in both modes
  kReport,  ///< rare reports (DisturbanceReport); transient-local, so a reader whose writer has
            ///< not matched it yet still gets the report on matching; same in both modes
};

/// "lockstep" -> kLockstep, "realtime" -> kRealtime; throws std::invalid_argument otherwise.
Mode ParseMode(const std::string& text);
const char* ModeName(Mode mode);

/// Whether a participant and its endpoints may use shared memory with other processes.
enum class Memory {
  kShared,    ///< Fast DDS's builtin UDPv4 + SHM transports, data-sharing delivery (the default)
  /// UDPv4 only and no data-sharing (profiles `..._udp`): the process maps no other process's
  /// shared memory and no other process maps its own, so a peer SIGKILLed while holding one of
  /// Fast DDS's interprocess mutexes cannot block or abort it (stork-sim; docs/realtime.md).
  kIsolated,
};

/// Profile names in stork_qos.xml (kIsolated: the same names with the suffix "_udp").
std::string ParticipantProfile(Mode mode, Memory memory = Memory::kShared);
std::string WriterProfile(Mode mode, Flow flow, Memory memory = Memory::kShared);
std::string ReaderProfile(Mode mode, Flow flow, Memory memory = Memory::kShared);
/// Every profile name the code can ask for (the unit test checks each exists in the file).
std::vector<std::string> AllProfileNames();

/// The QoS file to load: $STORK_QOS_FILE if set, else `configured` if non-empty, else
/// deploy/qos/stork_qos.xml next to the executable's tree (../deploy, ../../deploy, ...), else
/// the source tree's copy. Throws std::runtime_error if none exists.
std::string ResolveQosFile(const std::string& configured = "");

/// Loads the profiles of `path` into the participant factory once per process (repeat calls with
/// the same path are no-ops). Throws std::runtime_error if Fast DDS rejects the file.
void LoadQosProfiles(const std::string& path);

/// Domain id: $STORK_DOMAIN_ID if set (lets parallel test runs isolate), else `configured` if set,
/// else 0. Throws std::invalid_argument outside 0..232.
int ResolveDomainId(std::optional<int> configured = std::nullopt);

}  // namespace stork::dds
