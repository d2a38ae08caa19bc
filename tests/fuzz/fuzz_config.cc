// libFuzzer target: YAML text -> config::Section and every process's config loader (sim,
// estimator, planner, wbc where it exists). Contract: each loader returns a config or throws
// config::ConfigError; anything else (another exception type, a crash, a sanitizer report) is a
// finding and aborts.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "config/config.h"
#include "estimator_config.h"
#include "planner_config.h"
#include "sim/sim_config.h"
#ifdef STORK_FUZZ_HAVE_WBC
#include "wbc_config.h"
#endif

namespace {

using stork::config::ConfigError;
using stork::config::Section;

[[noreturn]] void Violation(const char* who, const char* what) {
  std::fprintf(stderr, "fuzz_config: %s threw something other than ConfigError: %s\n", who, what);
  std::abort();
}

/// Runs `fn`; ConfigError is the expected failure, any other exception a contract violation.
void Expect(const char* who, const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    // The message must say where: "name:..." (the name given to LoadString).
    if (std::string(e.what()).rfind("fuzz.yaml", 0) != 0) Violation(who, e.what());
  } catch (const std::exception& e) {
    Violation(who, e.what());
  } catch (...) {
    Violation(who, "a non-std exception");
  }
}

/// Every typed getter on every key of `s` (keys taken from `node`), then the sub-maps, depth-bounded.
void Walk(const Section& s, const YAML::Node& node, int depth) {
  if (depth > 8 || !node.IsMap()) return;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;
    const std::string key = kv.first.Scalar();
    Expect("Section::Has", [&] { (void)s.Has(key); });
    Expect("Section::Get(bool)", [&] { bool v = false; s.Get(key, v); });
    Expect("Section::Get(int)", [&] { int v = 0; s.Get(key, v, stork::config::InRange(-5, 5)); });
    Expect("Section::Get(double)", [&] { double v = 0; s.Get(key, v, stork::config::Positive()); });
    Expect("Section::Get(string)", [&] { std::string v; s.Get(key, v); (void)s.ResolvePath(v); });
    Expect("Section::Get(vector)", [&] { std::vector<double> v; s.Get(key, v); });
    Expect("Section::Get(array<4>)", [&] { std::array<double, 4> v{}; s.Get(key, v); });
    Expect("Section::Get(Vector3d)", [&] { Eigen::Vector3d v = Eigen::Vector3d::Zero(); s.Get(key, v); });
    Expect("Section::GetChoice", [&] { std::string v = "a"; s.GetChoice(key, v, {"a", "b"}); });
    Expect("Section::Sub", [&] { Walk(s.Sub(key), kv.second, depth + 1); });
  }
  Expect("Section::RejectUnknownKeys", [&] { s.RejectUnknownKeys({"urdf", "a"}); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string name = "fuzz.yaml";
  const std::string base = "/nonexistent/config";

  Expect("Section::LoadString", [&] {
    const Section root = Section::LoadString(text, name, base);
    YAML::Node node;
    try {
      node = YAML::Load(text);  // LoadString succeeded, so this parses too
    } catch (const std::exception& e) {
      Violation("YAML::Load after a successful LoadString", e.what());
    }
    Walk(root, node, 0);
  });
  Expect("LoadSimConfigString", [&] { (void)stork::sim::LoadSimConfigString(text, name, base); });
  Expect("LoadEstimatorConfigString",
         [&] { (void)stork::estimator::LoadEstimatorConfigString(text, name, base); });
  Expect("LoadPlannerConfigString",
         [&] { (void)stork::planner::LoadPlannerConfigString(text, name, base); });
#ifdef STORK_FUZZ_HAVE_WBC
  Expect("LoadWbcConfigString", [&] { (void)stork::wbc::LoadWbcConfigString(text, name, base); });
#endif
  return 0;
}
