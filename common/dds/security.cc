#include "dds/security.h"

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;

namespace stork::dds {
namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? std::string() : std::string(v);
}

fs::path ExecutablePath() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

std::string DefaultSecurityDir() {
  std::vector<fs::path> candidates;
  fs::path dir = ExecutablePath().parent_path();
  for (int up = 0; up < 4 && !dir.empty(); ++up, dir = dir.parent_path()) {
    candidates.push_back(dir / "deploy/security/generated");
    candidates.push_back(dir / "share/stork/security");
  }
#ifdef STORK_DEFAULT_SECURITY_DIR
  candidates.emplace_back(STORK_DEFAULT_SECURITY_DIR);
#endif
  for (const auto& c : candidates) {
    if (fs::exists(c / "governance.p7s")) return c.string();
  }
  return candidates.empty() ? std::string("deploy/security/generated") : candidates.back().string();
}

std::string FileUri(const fs::path& path) {
  if (!fs::exists(path)) {
    throw std::runtime_error("DDS-Security: " + path.string() +
                             ": no such file (run `deploy/stork security init`, check "
                             "STORK_SECURITY_DIR and the process identity)");
  }
  return "file://" + fs::absolute(path).string();
}

}  // namespace

SecurityConfig ResolveSecurity(const std::string& process_name) {
  SecurityConfig c;
  const std::string secure = Env("STORK_SECURE");
  if (secure == "1" || secure == "true" || secure == "on") {
    c.enabled = true;
  } else if (!(secure.empty() || secure == "0" || secure == "false" || secure == "off")) {
    throw std::invalid_argument("STORK_SECURE='" + secure + "' (expected 1 or 0)");
  }
  if (!c.enabled) return c;
  c.dir = Env("STORK_SECURITY_DIR");
  if (c.dir.empty()) c.dir = DefaultSecurityDir();
  c.identity = Env("STORK_SECURITY_IDENTITY");
  if (c.identity.empty()) c.identity = process_name;
  if (c.identity.empty()) c.identity = ExecutablePath().filename().string();
  if (c.identity.empty() || c.identity.find('/') != std::string::npos ||
      c.identity.find("..") != std::string::npos) {
    throw std::invalid_argument("DDS-Security: invalid process identity '" + c.identity + "'");
  }
  return c;
}

void AddSecurityProperties(const SecurityConfig& config, fdds::DomainParticipantQos& qos) {
  if (!config.enabled) return;
  const fs::path dir(config.dir);
  const fs::path id = dir / "identities" / config.identity;
  const std::string ca = FileUri(dir / "ca/ca.cert.pem");
  const std::vector<std::pair<std::string, std::string>> props = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", FileUri(id / "cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", FileUri(id / "key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", FileUri(dir / "governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", FileUri(dir / "permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  auto& properties = qos.properties().properties();
  for (const auto& [name, value] : props) {
    bool replaced = false;
    for (auto& p : properties) {
      if (p.name() == name) {
        p.value() = value;
        replaced = true;
      }
    }
    if (!replaced) properties.emplace_back(name, value);
  }
}

bool ApplyTransportOverride(fdds::DomainParticipantQos& qos) {
  const std::string t = Env("STORK_DDS_TRANSPORT");
  if (t.empty() || t == "default") return false;
  if (t != "udp") {
    throw std::invalid_argument("STORK_DDS_TRANSPORT='" + t + "' (expected udp or default)");
  }
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  return true;
}

bool ApplyParticipantIdOverride(fdds::DomainParticipantQos& qos) {
  const std::string v = Env("STORK_DDS_PARTICIPANT_ID");
  if (v.empty()) return false;
  // Fast DDS's default ports (7400 + 250 domain + 10/11 + 2 id) keep ids <= 119 in the domain's
  // block; a larger id would take another domain's ports.
  const bool digits = v.size() <= 3 && v.find_first_not_of("0123456789") == std::string::npos;
  const int id = digits ? std::stoi(v) : -1;
  if (id < 0 || id > 119) {
    throw std::invalid_argument("STORK_DDS_PARTICIPANT_ID='" + v + "' (expected an integer 0..119)");
  }
  qos.wire_protocol().participant_id = id;
  return true;
}

fdds::DomainParticipantQos ParticipantQos(Mode mode, const std::string& process_name) {
  fdds::DomainParticipantQos qos;
  const std::string profile = ParticipantProfile(mode);
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(profile, qos) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no participant profile " + profile + " in the loaded QoS file");
  }
  AddSecurityProperties(ResolveSecurity(process_name), qos);
  ApplyTransportOverride(qos);
  ApplyParticipantIdOverride(qos);
  return qos;
}

}  // namespace stork::dds
