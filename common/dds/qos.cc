#include "dds/qos.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace fdds = eprosima::fastdds::dds;

namespace stork::dds {
namespace {

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

Mode ParseMode(const std::string& text) {
  if (text == "lockstep") return Mode::kLockstep;
  if (text == "realtime") return Mode::kRealtime;
  throw std::invalid_argument("unknown mode '" + text + "' (expected lockstep or realtime)");
}

const char* ModeName(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }

namespace {

const char* Suffix(Memory memory) { return memory == Memory::kIsolated ? "_udp" : ""; }

}  // namespace

std::string ParticipantProfile(Mode mode, Memory memory) {
  return std::string("stork_participant_") + ModeName(mode) + Suffix(memory);
}

namespace {

// Lockstep delivers every sample of every per-tick stream, so monitor streams share the stream
// profile there; in realtime they differ by the coarse deadline alarm (stork_qos.xml).
std::string Profile(Mode mode, Flow flow, const char* endpoint) {
  if (flow == Flow::kEvent) return std::string("stork_event_") + endpoint;
  if (flow == Flow::kReport) return std::string("stork_report_") + endpoint;
  const char* family = (flow == Flow::kMonitor && mode == Mode::kRealtime) ? "monitor" : "stream";
  return std::string("stork_") + ModeName(mode) + "_" + family + "_" + endpoint;
}

}  // namespace

std::string WriterProfile(Mode mode, Flow flow, Memory memory) {
  return Profile(mode, flow, "writer") + Suffix(memory);
}

std::string ReaderProfile(Mode mode, Flow flow, Memory memory) {
  return Profile(mode, flow, "reader") + Suffix(memory);
}

std::vector<std::string> AllProfileNames() {
  std::set<std::string> names;
  for (Mode m : {Mode::kLockstep, Mode::kRealtime}) {
    for (Memory s : {Memory::kShared, Memory::kIsolated}) {
      names.insert(ParticipantProfile(m, s));
      for (Flow f : {Flow::kStream, Flow::kMonitor, Flow::kEvent, Flow::kReport}) {
        names.insert(WriterProfile(m, f, s));
        names.insert(ReaderProfile(m, f, s));
      }
    }
  }
  return {names.begin(), names.end()};
}

std::string ResolveQosFile(const std::string& configured) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("STORK_QOS_FILE"); env != nullptr && *env != '\0') {
    if (!fs::exists(env)) {
      throw std::runtime_error(std::string("STORK_QOS_FILE=") + env + ": no such file");
    }
    return env;
  }
  if (!configured.empty()) {
    if (!fs::exists(configured)) throw std::runtime_error("QoS file " + configured + ": no such file");
    return configured;
  }
  std::vector<fs::path> candidates;
  fs::path dir = ExecutableDir();
  for (int up = 0; up < 4 && !dir.empty(); ++up, dir = dir.parent_path()) {
    candidates.push_back(dir / "deploy/qos/stork_qos.xml");
    candidates.push_back(dir / "share/stork/qos/stork_qos.xml");
  }
#ifdef STORK_DEFAULT_QOS_FILE
  candidates.emplace_back(STORK_DEFAULT_QOS_FILE);
#endif
  for (const auto& c : candidates) {
    if (fs::exists(c)) return c.string();
  }
  throw std::runtime_error(
      "no QoS profile file found (set STORK_QOS_FILE or install deploy/qos/stork_qos.xml)");
}

void LoadQosProfiles(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  const std::string key = std::filesystem::weakly_canonical(path).string();
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(key) != 0) return;
  const auto rc = fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(key);
  if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS rejected the QoS profile file " + key);
  }
  loaded.insert(key);
}

int ResolveDomainId(std::optional<int> configured) {
  int id = configured.value_or(0);
  if (const char* env = std::getenv("STORK_DOMAIN_ID"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(env, &end, 10);
    if (errno != 0 || end == env || *end != '\0') {
      throw std::invalid_argument(std::string("STORK_DOMAIN_ID='") + env + "' is not an integer");
    }
    id = static_cast<int>(v);
  }
  if (id < 0 || id > 232) {
    throw std::invalid_argument("DDS domain id " + std::to_string(id) + " outside 0..232");
  }
  return id;
}

}  // namespace stork::dds
