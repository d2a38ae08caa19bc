// stork-disturb: injects a ball or a push into a running stork-sim and, with --wait, prints the
// measured impulse and the verdict. Exit codes: 0 done/accepted, 1 rejected by the simulator or no
// answer in time, 2 invalid arguments.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "dds/clock.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "disturb_args.h"
#include "disturb_msg.h"
#include "log/cli.h"
#include "log/log.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRejected = 1;
constexpr int kExitUsage = 2;

/// The common flags of both subcommands.
struct Common {
  bool wait = false;
  double timeout = 30.0;       ///< [s] wall clock for the whole exchange
  std::string log_level = "warn";
};

void AddCommon(CLI::App* sub, Common& c) {
  sub->add_flag("--wait", c.wait, "wait for the simulator's DONE report and print impulse and verdict");
  sub->add_option("--timeout", c.timeout, "give up after this many seconds (default 30)")
      ->check(stork::cli::Positive());
  sub->add_option("--log-level", c.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
}

int Exchange(const stork::disturb::Request& request, const Common& c) {
  stork::dds::ParticipantOptions o;  // event profiles are the same in both modes
  stork::dds::Participant participant(o);
  stork::dds::Reader<stork::msg::DisturbanceReport> reports(participant);
  stork::dds::Writer<stork::msg::Disturbance> requests(participant);

  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(c.timeout * 1e3));
  auto left = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
  };
  if (!requests.WaitMatched(1, left()) || !reports.WaitMatched(1, left())) {
    std::fprintf(stderr, "stork-disturb: no simulator on DDS domain %d answered within %.1f s\n",
                 participant.domain_id(), c.timeout);
    return kExitRejected;
  }
  const auto id = static_cast<std::uint32_t>((static_cast<std::uint64_t>(getpid()) << 16) ^
                                             static_cast<std::uint64_t>(stork::dds::SteadyNowNs()));
  stork::msg::Disturbance msg;
  stork::disturb::ToMsg(request, id, msg);
  if (!requests.Write(msg)) {
    std::fprintf(stderr, "stork-disturb: could not publish the request\n");
    return kExitRejected;
  }
  std::printf("sent %s (id %u)\n", stork::disturb::Describe(request).c_str(), id);
  std::fflush(stdout);

  stork::msg::DisturbanceReport report;
  while (left().count() > 0) {
    if (!reports.WaitTake(report, left()) || report.id() != id) continue;
    switch (report.state()) {
      case stork::msg::DISTURBANCE_REJECTED:
        std::printf("rejected by the simulator: %s\n", report.message().c_str());
        return kExitRejected;
      case stork::msg::DISTURBANCE_ACCEPTED:
        std::printf("accepted at t=%.3f s\n", static_cast<double>(report.header().stamp_ns()) * 1e-9);
        std::fflush(stdout);
        if (!c.wait) return kExitOk;
        break;
      case stork::msg::DISTURBANCE_DONE:
        std::printf("done at t=%.3f s\n", static_cast<double>(report.header().stamp_ns()) * 1e-9);
        std::printf("%s\n", stork::disturb::DescribeImpulse(report).c_str());
        std::printf("verdict: %s\n", stork::disturb::DescribeVerdict(report).c_str());
        return kExitOk;
    }
  }
  std::fprintf(stderr, "stork-disturb: no %s report within %.1f s\n", c.wait ? "DONE" : "ACCEPTED",
               c.timeout);
  return kExitRejected;
}

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-disturb: inject a disturbance into a running stork-sim"};
  app.require_subcommand(1);
  Common common;
  stork::disturb::BallArgs ball;
  stork::disturb::PushArgs push;

  CLI::App* b = app.add_subcommand("ball", "a pendulum ball released from rest hits the torso");
  b->add_option("--mass", ball.mass, "ball mass [kg], > 0 (required)");
  b->add_option("--from", ball.from, "front (along -x into the front face) or side (along -y) (required)");
  b->add_option("--radius", ball.radius, "ball radius [m], > 0 (default: simulator config)");
  b->add_option("--at", ball.at, "simulation time to release the ball [s], >= 0 (default: at once)");
  b->add_option("--drop-height", ball.drop_height,
                "release height above the impact point [m], > 0 (default: simulator config)");
  AddCommon(b, common);

  CLI::App* p = app.add_subcommand("push", "a constant force on a body point for a while");
  p->add_option("--force", push.force, "force magnitude [N], >= 0 (required)");
  p->add_option("--duration", push.duration, "push duration [s], > 0 (required)");
  p->add_option("--dir", push.dir, "direction X,Y,Z in the world frame, non-zero (required)");
  p->add_option("--body", push.body, "URDF link name, e.g. torso (required)");
  p->add_option("--point", push.point, "application point X,Y,Z in the body frame [m] (default 0,0,0)");
  p->add_option("--at", push.at, "simulation time to start the push [s], >= 0 (default: at once)");
  AddCommon(p, common);

  if (stork::cli::RefuseUnknownSubcommand(app, argc, argv)) return kExitUsage;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  const auto parsed = b->parsed() ? stork::disturb::ParseBall(ball) : stork::disturb::ParsePush(push);
  if (!parsed.request) {
    std::fprintf(stderr, "stork-disturb %s: %s\n", b->parsed() ? "ball" : "push", parsed.error.c_str());
    return kExitUsage;
  }
  try {
    stork::log::Init("stork-disturb", common.log_level);
    return Exchange(*parsed.request, common);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stork-disturb: %s\n", e.what());
    return kExitRejected;
  }
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
