#include <array>
#include <functional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "config/config.h"

using stork::config::ConfigError;
using stork::config::Section;

namespace {
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("defaults stay when keys are absent", "[unit][config]") {
  const Section root = Section::LoadString("{}", "t.yaml");
  double step = 0.001;
  int n = 20;
  std::string mode = "lockstep";
  root.Sub("integrator").Get("step", step, stork::config::Positive());
  root.Get("n", n);
  root.GetChoice("mode", mode, {"lockstep", "realtime"});
  CHECK(step == 0.001);
  CHECK(n == 20);
  CHECK(mode == "lockstep");
}

TEST_CASE("values are read and typed", "[unit][config]") {
  const Section root = Section::LoadString(
      "a: 2.5\nb: 7\nc: true\nd: [1, 2, 3]\nsub:\n  e: hello\n", "t.yaml");
  double a = 0;
  int b = 0;
  bool c = false;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  std::string e;
  root.Get("a", a);
  root.Get("b", b);
  root.Get("c", c);
  root.Get("d", d);
  root.Sub("sub").Get("e", e);
  CHECK(a == 2.5);
  CHECK(b == 7);
  CHECK(c);
  CHECK(d == Eigen::Vector3d(1, 2, 3));
  CHECK(e == "hello");
}

TEST_CASE("errors name the file, line and key path", "[unit][config]") {
  const Section root = Section::LoadString("x: 1\ncontact:\n  stiffness: -3\n", "sim.yaml");
  double k = 1.0;
  const std::string msg =
      ErrorOf([&] { root.Sub("contact").Get("stiffness", k, stork::config::Positive()); });
  CHECK(msg.find("sim.yaml:3") != std::string::npos);
  CHECK(msg.find("contact.stiffness") != std::string::npos);
  CHECK(msg.find("-3") != std::string::npos);
  CHECK(k == 1.0);  // nothing half-written
}

TEST_CASE("non-finite, wrong-type and out-of-range numbers are refused", "[unit][config]") {
  const Section root = Section::LoadString("a: .nan\nb: .inf\nc: abc\nd: 1.5\ne: 5\n", "t.yaml");
  double v = 0;
  int i = 0;
  CHECK(ErrorOf([&] { root.Get("a", v); }).find("finite") != std::string::npos);
  CHECK(ErrorOf([&] { root.Get("b", v); }).find("finite") != std::string::npos);
  CHECK(ErrorOf([&] { root.Get("c", v); }).find("expected a number") != std::string::npos);
  CHECK(ErrorOf([&] { root.Get("d", i); }).find("whole number") != std::string::npos);
  CHECK(ErrorOf([&] { root.Get("e", v, stork::config::InRange(0, 1)); }).find("[0, 1]") !=
        std::string::npos);
  std::array<double, 2> arr{};
  const Section lists = Section::LoadString("p: [1, 2, 3]\n", "t.yaml");
  CHECK(ErrorOf([&] { lists.Get("p", arr); }).find("list of 2") != std::string::npos);
}

TEST_CASE("unknown keys and bad choices are refused", "[unit][config]") {
  const Section root = Section::LoadString("stifness: 3\nmode: fast\n", "t.yaml");
  CHECK(ErrorOf([&] { root.RejectUnknownKeys({"stiffness", "mode"}); }).find("stifness") !=
        std::string::npos);
  std::string mode = "lockstep";
  const std::string msg = ErrorOf([&] { root.GetChoice("mode", mode, {"lockstep", "realtime"}); });
  CHECK(msg.find("lockstep, realtime") != std::string::npos);
  CHECK(mode == "lockstep");
}

TEST_CASE("syntax errors and missing files are reported with the file name", "[unit][config]") {
  CHECK(ErrorOf([] { Section::LoadString("a: [1, 2\n", "broken.yaml"); }).find("broken.yaml:") !=
        std::string::npos);
  CHECK(ErrorOf([] { Section::LoadString("- 1\n- 2\n", "list.yaml"); }).find("top level") !=
        std::string::npos);
  CHECK(ErrorOf([] { Section::LoadFile("/nonexistent/stork.yaml"); }).find("cannot open") !=
        std::string::npos);
}

TEST_CASE("paths resolve relative to the config file", "[unit][config]") {
  const auto dir = std::filesystem::temp_directory_path() / "stork_test_config";
  std::filesystem::create_directories(dir);
  const auto file = dir / "c.yaml";
  std::ofstream(file) << "urdf: ../models/robot.urdf\nabs: /etc/x\n";
  const Section root = Section::LoadFile(file.string());
  CHECK(root.ResolvePath("../models/robot.urdf") ==
        (dir.parent_path() / "models/robot.urdf").lexically_normal().string());
  CHECK(root.ResolvePath("/etc/x") == "/etc/x");
  std::filesystem::remove_all(dir);
}
