// libFuzzer target: URDF text -> stork::dyn::LoadUrdfModel (urdfdom's parser and Stork's model
// builder), then one dynamics::Update of the model. Contract: a model or a std::exception; a
// crash, a hang, a leak or a sanitizer report is a finding. LoadUrdfModel takes a path, so the
// input goes through one temporary file per process.
//
// Two calls per input: with Stork's joint order (what every process does), and with the URDF's own
// movable joints as the order, so that the tree builder also runs on arbitrary valid URDFs.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <console_bridge/console.h>
#include <tinyxml.h>

#include "dynamics/dynamics.h"
#include "model/model.h"
#include "types/robot_types.h"

namespace {

/// One temporary file per process, removed at exit.
struct TempFile {
  std::string path = [] {
    char tmpl[] = "/tmp/stork_fuzz_urdf_XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) std::abort();
    close(fd);
    return std::string(tmpl);
  }();
  ~TempFile() { std::remove(path.c_str()); }
};

void Write(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

/// Uses the model the way the processes do: names, masses, frames, and one dynamics update
/// (kinematics, mass matrix, bias forces, every frame's Jacobian) at the neutral configuration.
void Exercise(stork::dyn::Model& model) {
  (void)model.TotalMass();
  std::vector<int> frames;
  for (const auto& body : model.bodies) frames.push_back(model.FrameIndex(body.name));
  stork::dyn::Data data(model, frames);
  stork::dyn::Update(model, data, model.NeutralConfiguration(), Eigen::VectorXd::Zero(model.nv));
  try {
    model.AddFrame("fuzz_frame", model.bodies.front().name, Eigen::Isometry3d::Identity());
  } catch (const std::exception&) {
    // a link may already be called fuzz_frame
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's parse errors
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const TempFile temp;
  const std::string& path = temp.path;
  Write(path, data, size);
  const std::vector<std::string> stork_order(stork::kJointNames.begin(), stork::kJointNames.end());
  try {
    stork::dyn::Model model = stork::dyn::LoadUrdfModel(path, stork_order);
    Exercise(model);
  } catch (const std::exception&) {
  }

  // The URDF's own joints (names from the XML; urdf::parseURDF here would leak on the loops that
  // LoadUrdfModel refuses before parsing).
  std::vector<std::string> own_order;
  if (!stork::dyn::IsValidUtf8(std::string(reinterpret_cast<const char*>(data), size))) return 0;
  TiXmlDocument doc;
  doc.Parse(std::string(reinterpret_cast<const char*>(data), size).c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (!robot) return 0;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    if (const char* name = j->Attribute("name")) own_order.emplace_back(name);
  }
  try {
    stork::dyn::Model model = stork::dyn::LoadUrdfModel(path, own_order);
    Exercise(model);
  } catch (const std::exception&) {
  }
  return 0;
}
