// Simulator configuration: defaults, the shipped file, and errors that name file and field.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <catch2/catch.hpp>

#include "config/config.h"
#include "sim/sim_config.h"

using stork::config::ConfigError;
using namespace stork::sim;

namespace {
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
const std::string kShipped = std::string(STORK_SOURCE_DIR) + "/deploy/config/sim.yaml";
}  // namespace

TEST_CASE("the shipped sim.yaml holds exactly the defaults and resolves the URDF", "[unit][sim]") {
  const SimConfig c = LoadSimConfig(kShipped);
  const SimConfig d = DefaultSimConfig("x");
  CHECK(std::filesystem::equivalent(c.urdf_path, STORK_URDF));
  CHECK(c.integrator.method == d.integrator.method);
  CHECK(c.integrator.accuracy == d.integrator.accuracy);
  CHECK(c.ground_contact.stiffness == d.ground_contact.stiffness);
  CHECK(c.ground_contact.points_x == d.ground_contact.points_x);
  CHECK(c.ball.rod_length == d.ball.rod_length);
  CHECK(c.stance.kp == d.stance.kp);
  CHECK(c.survival.torso_tilt_limit == d.survival.torso_tilt_limit);
  CHECK(c.survival.com_recovery_time == d.survival.com_recovery_time);
  CHECK(c.command.fallback_damping == d.command.fallback_damping);
  CHECK(c.sensors.seed == d.sensors.seed);
}

TEST_CASE("config errors name the file and the field", "[unit][sim]") {
  std::string e = ErrorOf([] { LoadSimConfig("/nonexistent/sim.yaml"); });
  CHECK(e.find("/nonexistent/sim.yaml") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("urdf: r.urdf\nground_contact: {stifness: 3}\n", "my.yaml", "/tmp"); });
  CHECK(e.find("my.yaml") != std::string::npos);
  CHECK(e.find("stifness") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("urdf: r.urdf\nground_contact:\n  stiffness: -3\n", "my.yaml", "/tmp"); });
  CHECK(e.find("my.yaml:3") != std::string::npos);
  CHECK(e.find("ground_contact.stiffness") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("urdf: r.urdf\nintegrator: {method: euler}\n", "my.yaml", "/tmp"); });
  CHECK(e.find("integrator.method") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("urdf: r.urdf\nsurvival: {torso_tilt_limit: .nan}\n", "my.yaml", "/tmp"); });
  CHECK(e.find("survival.torso_tilt_limit") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("gravity: 9.81\n", "my.yaml", "/tmp"); });
  CHECK(e.find("urdf") != std::string::npos);

  e = ErrorOf([] { LoadSimConfigString("urdf: r.urdf\nsensors: {gyro: {std: -1}}\n", "my.yaml", "/tmp"); });
  CHECK(e.find("sensors.gyro.std") != std::string::npos);

  // A relative urdf resolves from the config file's folder.
  const SimConfig c = LoadSimConfigString("urdf: models/r.urdf\n", "my.yaml", "/opt/stork");
  CHECK(c.urdf_path == "/opt/stork/models/r.urdf");
}
