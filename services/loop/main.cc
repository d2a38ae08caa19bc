// stork-loop: the whole balance stack in one process (simulator, estimator, planner, WBC cores),
// ticked in the order of the DDS lockstep pipeline. For sweeps, experiments and tests.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config/config.h"
#include "in_process_loop.h"
#include "log/cli.h"

namespace {

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-loop: simulator -> estimator -> TP-MPC -> WBC in one process, 1 kHz lockstep"};
  std::string scheme = "tpmpc", estimator = "perfect", from = "front";
  stork::loop::LoopOptions opt;
  double mass = 0.0;
  std::string json, csv;
  double bisect_lo = 0.0, bisect_hi = 0.0, bisect_tol = 0.25;
  app.add_option("--scheme", scheme, "tpmpc | wbc-only")
      ->check(CLI::IsMember({"tpmpc", "wbc-only"}))->capture_default_str();
  app.add_option("--estimator", estimator, "kf | perfect")
      ->check(CLI::IsMember({"kf", "perfect"}))->capture_default_str();
  app.add_option("--ball-mass", mass, "ball mass [kg]; 0 = no ball")->check(stork::cli::NonNegative());
  double push_force = 0.0;
  stork::loop::PushOptions push;
  app.add_option("--push-force", push_force,
                 "push on the torso instead of a ball [N]; 0 = no push")
      ->check(stork::cli::NonNegative());
  app.add_option("--push-duration", push.duration, "push duration [s]")
      ->check(stork::cli::Positive())->capture_default_str();
  app.add_option("--push-time", push.time, "push start [s]")
      ->check(stork::cli::NonNegative())->capture_default_str();
  app.add_option("--push-height", push.height,
                 "push application point height above the ground [m]")
      ->check(stork::cli::Positive())->capture_default_str();
  app.add_option("--from", from, "ball or push direction: front (along -x) | side (along -y)")
      ->check(CLI::IsMember({"front", "side"}))->capture_default_str();
  app.add_option("--hit-time", opt.hit_time, "ball release time [s] (contact ~0.5 s later)")
      ->check(stork::cli::NonNegative())->capture_default_str();
  app.add_option("--duration", opt.duration, "simulated time [s]")
      ->check(stork::cli::Positive())->capture_default_str();
  opt.config_dir = STORK_DEFAULT_CONFIG_DIR;  // the source tree's deploy/config, wherever we run
  app.add_option("--config-dir", opt.config_dir, "folder of sim/estimator/planner/wbc.yaml")
      ->capture_default_str();
  app.add_option("--json", json, "write the summary (JSON) here");
  app.add_option("--csv", csv, "write per-tick traces (CSV) here");
  app.add_flag("--no-stop", [&](std::int64_t) { opt.stop_on_failure = false; },
               "keep simulating after a failure");
  app.add_option("--bisect-lo", bisect_lo, "bisect the largest survived ball mass from here [kg]")
      ->check(stork::cli::NonNegative());
  app.add_option("--bisect-hi", bisect_hi, "... to here [kg]")->check(stork::cli::NonNegative());
  app.add_option("--bisect-tol", bisect_tol, "... to this tolerance [kg]")
      ->check(stork::cli::Positive())->capture_default_str();
  std::vector<std::string> gaps;
  std::string safe_mode = stork::sim::ToString(opt.safe_mode);
  app.add_option("--command-gap", gaps,
                 "TIME:TICKS: the controllers stall for TICKS ticks from TIME [s] (a stalled CPU); "
                 "the simulator holds the last command --hold-ticks ticks, then its safe mode (repeatable)");
  int hold_ticks = stork::loop::CommandGap{}.hold_ticks;
  CLI::Option* hold_opt =
      app.add_option("--hold-ticks", hold_ticks,
                     "in command gaps the simulator applies the last command this many ticks before "
                     "its safe mode (stork-sim: realtime_max_age_ticks)")
          ->check(CLI::Range(0, 1000))
          ->capture_default_str();
  CLI::Option* ramp_opt =
      app.add_option("--safe-mode-ramp-ticks", opt.safe_mode_ramp_ticks,
                     "feedforward_hold: its PD gains rise from 0 over this many ticks (stork-sim: "
                     "safe_mode_ramp_ticks)")
          ->check(CLI::Range(0, 100000))
          ->capture_default_str();
  CLI::Option* safe_opt =
      app.add_option("--safe-mode", safe_mode, "the simulator's safe mode in command gaps")
          ->check(CLI::IsMember({"feedforward_hold", "hold", "damping"}))
          ->capture_default_str();
  if (const auto rc = stork::cli::Parse(app, argc, argv)) return *rc;
  opt.safe_mode = stork::sim::ParseSafeMode(safe_mode, "--safe-mode");
  for (const CLI::Option* o : {safe_opt, hold_opt, ramp_opt}) {
    if (o->count() > 0 && gaps.empty()) {
      std::cerr << "stork-loop: " << o->get_name() << " applies in command gaps only; give --command-gap too\n";
      return stork::cli::kExitUsage;
    }
  }
  for (const std::string& g : gaps) {
    stork::loop::CommandGap gap;
    gap.hold_ticks = hold_ticks;
    char* end = nullptr;
    const std::size_t colon = g.find(':');
    bool ok = colon != std::string::npos;
    if (ok) {
      gap.time = std::strtod(g.c_str(), &end);
      ok = end == g.c_str() + colon && std::isfinite(gap.time) && gap.time >= 0.0;
    }
    if (ok) {
      const long n = std::strtol(g.c_str() + colon + 1, &end, 10);
      ok = *end == '\0' && end != g.c_str() + colon + 1 && n >= 1 && n <= 1000000;
      gap.ticks = static_cast<int>(n);
    }
    if (!ok) {
      std::cerr << "stork-loop: --command-gap '" << g << "': expected TIME:TICKS with TIME >= 0 [s] "
                << "and 1 <= TICKS <= 1000000\n";
      return stork::cli::kExitUsage;
    }
    opt.command_gaps.push_back(gap);
  }

  opt.scheme = stork::wbc::ParseScheme(scheme);
  opt.kalman_filter = estimator == "kf";
  opt.ball_from = from == "side" ? stork::sim::BallFrom::kSide : stork::sim::BallFrom::kFront;
  opt.ball = mass > 0.0;
  opt.ball_mass = mass;
  if (push_force > 0.0) {
    if (opt.ball || bisect_hi > 0.0) {
      std::cerr << "stork-loop: --push-force goes with neither --ball-mass nor --bisect-*\n";
      return stork::cli::kExitUsage;
    }
    push.force = push_force;
    push.from = opt.ball_from;
    opt.push = push;
  }
  opt.csv_path = csv;

  if (bisect_hi > bisect_lo && bisect_lo > 0.0) {
    opt.ball = true;
    opt.csv_path.clear();
    stork::loop::InProcessLoop loop(opt);
    stork::loop::LoopOptions o2 = opt;
    double last_impulse = 0.0;
    const double best = stork::loop::BisectMass(bisect_lo, bisect_hi, bisect_tol, [&](double m) {
      stork::loop::LoopOptions o = opt;
      o.ball_mass = m;
      stork::loop::InProcessLoop l(o);
      const stork::loop::LoopSummary s = l.Run();
      std::printf("  mass %.3f kg: %s (%s), impulse %.3f N s, excursion %.3f m\n", m,
                  s.survived ? "survived" : "failed", s.failure.c_str(), s.impulse,
                  s.max_com_excursion);
      std::fflush(stdout);
      if (s.survived) last_impulse = s.impulse;
      return s.survived;
    });
    o2.ball_mass = best;
    stork::loop::InProcessLoop l(o2);
    const stork::loop::LoopSummary s = l.Run();
    std::printf("largest survived mass: %.3f kg, impulse %.3f N s (scheme %s, from %s)\n", best,
                s.impulse, scheme.c_str(), from.c_str());
    if (!json.empty()) {
      std::ofstream f(json);
      f << "{\"scheme\": \"" << scheme << "\", \"from\": \"" << from
        << "\", \"largest_mass\": " << best << ", \"impulse\": " << s.impulse
        << ", \"max_com_excursion\": " << s.max_com_excursion << ", \"recovery_time\": "
        << s.recovery_time << "}\n";
    }
    (void)last_impulse;
    return 0;
  }

  stork::loop::InProcessLoop loop(opt);
  const stork::loop::LoopSummary s = loop.Run();
  const std::string text = s.ToJson();
  std::cout << text;
  if (!json.empty()) {
    std::ofstream f(json);
    f << text;
    if (!f) {
      std::cerr << "stork-loop: cannot write " << json << "\n";
      return 1;
    }
  }
  return s.survived ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return DoMain(argc, argv);
  } catch (const stork::loop::CommandGapError& e) {  // gaps out of order, overlapping, past the end
    std::cerr << "stork-loop: --command-gap: " << e.what() << "\n";
    return stork::cli::kExitUsage;
  } catch (const stork::config::ConfigError& e) {  // a bad sim/estimator/planner/wbc.yaml
    std::cerr << "stork-loop: " << e.what() << "\n";
    return stork::cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "stork-loop: " << e.what() << "\n";
    return 1;
  }
}
