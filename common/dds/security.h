#pragma once
// DDS-Security for Stork's participants (docs/security.md). Off unless STORK_SECURE=1; then every
// participant authenticates with its process identity (builtin.PKI-DH), is access-controlled
// (builtin.Access-Permissions) and encrypts (builtin.AES-GCM-GMAC). The files come from
// `deploy/stork security init`; QoS stays in stork_qos.xml: only the dds.sec.* properties are
// added to the profile's DomainParticipantQos before the participant is created.

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "dds/qos.h"

namespace stork::dds {

/// Where a participant's security comes from.
struct SecurityConfig {
  bool enabled = false;
  std::string dir;       ///< the generated PKI directory (deploy/security/init.sh layout)
  std::string identity;  ///< process identity, e.g. "stork-sim" (identities/<identity>/)
};

/// From the environment. Enabled by STORK_SECURE=1|true|on (0|false|off|unset: disabled; any
/// other value throws std::invalid_argument). Directory: $STORK_SECURITY_DIR, else
/// deploy/security/generated next to the executable's tree (as for the QoS file), else the source
/// tree's. Identity: $STORK_SECURITY_IDENTITY, else `process_name`, else the executable's file name
/// (stork-sim, stork-wbc, ...). When disabled only `enabled` is meaningful.
SecurityConfig ResolveSecurity(const std::string& process_name = "");

/// Adds the dds.sec.* properties of `config` to `qos` (file:// URIs to the CA, the identity's
/// certificate and key, the signed governance and permissions). Throws std::runtime_error naming
/// the first missing file, so a secure process never starts insecure. No-op when disabled.
void AddSecurityProperties(const SecurityConfig& config,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

/// Transport override for tests and diagnostics, $STORK_DDS_TRANSPORT: unset/"default" keeps the
/// profile's transports (Fast DDS's builtin UDPv4 + SHM); "udp" uses UDPv4 only (every sample then
/// crosses the network stack, e.g. to capture it on lo). Data-sharing delivery is an endpoint
/// setting and is not affected. Any other value throws std::invalid_argument. Returns whether
/// `qos` was changed.
bool ApplyTransportOverride(eprosima::fastdds::dds::DomainParticipantQos& qos);

/// Participant id override, $STORK_DDS_PARTICIPANT_ID: unset/empty keeps Fast DDS's choice (the
/// lowest id whose ports are free). An integer 0..119 fixes it (and so the participant's UDP and
/// SHM port numbers): the supervisor gives a restarted service a fresh id, so that its peers do not
/// take it for the dead one whose ports it would otherwise reuse (docs/realtime.md "Restart time").
/// Anything else throws std::invalid_argument naming the variable. Returns whether `qos` changed.
bool ApplyParticipantIdOverride(eprosima::fastdds::dds::DomainParticipantQos& qos);

/// For code that creates its participant itself (not through Participant): the QoS of
/// ParticipantProfile(mode) from the loaded profiles with the security properties and the
/// transport override applied. Call LoadQosProfiles first. Throws std::runtime_error.
eprosima::fastdds::dds::DomainParticipantQos ParticipantQos(Mode mode,
                                                            const std::string& process_name = "");

}  // namespace stork::dds
