// stork-bag: record, play, inspect, export and recover MCAP bags of Stork's DDS traffic
// (docs/bag.md). Flags are parsed here; the work is in recorder.cc, player.cc, bag_tools.cc and
// mcap_recover.cc.

#include <csignal>

#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "bag_tools.h"
#include "log/cli.h"
#include "log/log.h"
#include "rt/realtime.h"
#include "mcap_recover.h"
#include "player.h"
#include "recorder.h"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string DefaultBagPath() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "runs/bag-%Y%m%d-%H%M%S.mcap", &tm);
  return buf;
}

std::string RecoveredPath(const std::string& in) {
  std::filesystem::path p(in);
  const std::string stem = p.extension() == ".mcap" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + ".recovered.mcap")).string();
}

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-bag: record and replay Stork's DDS traffic as MCAP files (docs/bag.md)"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  // record
  stork::bag::RecordOptions rec;
  std::string rec_compression = "zstd";
  auto* record = app.add_subcommand("record", "record every discovered topic (or --topics) to MCAP");
  record->add_option("-o,--output", rec.output, "output file (default runs/bag-<time>.mcap)");
  record->add_option("--topics", rec.topics, "only these topics (comma-separated)")->delimiter(',');
  record->add_option("--compression", rec_compression, "chunk compression: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  record->add_option("--duration", rec.duration_s, "stop after S seconds (default: until SIGINT)")
      ->check(stork::cli::NonNegative());
  record->add_option("--chunk-size", rec.chunk_size, "uncompressed bytes per chunk (default 1 MiB)")
      ->check(CLI::Range(std::uint64_t{1024}, std::uint64_t{256} << 20));
  record->add_option("--chunk-age", rec.chunk_max_age_s,
                     "close a chunk after at most S seconds (default 0.5): bounds loss on a kill")
      ->check(stork::cli::FiniteRange(0.01, 3600.0));
  record->add_option("--qos-file", rec.qos_file, "Fast DDS XML profiles (default: stork_qos.xml)");

  // play
  stork::bag::PlayOptions play;
  double play_end = -1.0;
  auto* play_cmd = app.add_subcommand("play", "republish a bag with its recorded timing");
  play_cmd->add_option("file", play.input, "MCAP file")->required()->check(CLI::ExistingFile);
  play_cmd->add_option("--rate", play.rate, "playback speed factor (default 1)")
      ->check(stork::cli::Positive());
  play_cmd->add_option("--start", play.start_s, "start S seconds after the first message")
      ->check(stork::cli::NonNegative());
  play_cmd->add_option("--end", play_end, "end S seconds after the first message")
      ->check(stork::cli::NonNegative());
  play_cmd->add_option("--topics", play.topics, "only these topics (comma-separated)")->delimiter(',');
  play_cmd->add_flag("--loop", play.loop, "repeat until SIGINT");
  play_cmd->add_option("--wait-readers", play.wait_readers,
                       "wait until every topic has N matched readers (default 0)")
      ->check(CLI::Range(0, 1000));
  play_cmd->add_option("--wait-timeout", play.wait_timeout_s, "longest wait for readers, s (default 10)")
      ->check(stork::cli::NonNegative());
  play_cmd->add_option("--delay", play.delay_s, "pause before the first message, s (default 0.5)")
      ->check(stork::cli::NonNegative());
  play_cmd->add_option("--qos-file", play.qos_file, "Fast DDS XML profiles (default: stork_qos.xml)");

  // info
  std::string info_file;
  auto* info = app.add_subcommand("info", "duration, topics, counts, rates, sizes, compression, drops");
  info->add_option("file", info_file, "MCAP file")->required()->check(CLI::ExistingFile);

  // export
  std::string export_file;
  std::string export_dir;
  std::vector<std::string> export_topics;
  auto* exp = app.add_subcommand("export", "one CSV per topic with flattened field names");
  exp->add_option("file", export_file, "MCAP file")->required()->check(CLI::ExistingFile);
  exp->add_option("-o,--output", export_dir, "output directory")->required();
  exp->add_option("--topics", export_topics, "only these topics (comma-separated)")->delimiter(',');

  // recover
  std::string recover_in;
  std::string recover_out;
  auto* recover = app.add_subcommand("recover", "salvage a bag whose recorder was killed");
  recover->add_option("file", recover_in, "damaged MCAP file")->required()->check(CLI::ExistingFile);
  recover->add_option("-o,--output", recover_out, "output file (default FILE.recovered.mcap)");

  for (CLI::App* sub : {record, play_cmd, info, exp, recover}) sub->fallthrough(false);
  if (stork::cli::RefuseUnknownSubcommand(app, argc, argv)) return 2;

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message
    std::cerr << "(see " << (argc > 0 ? argv[0] : "stork-bag") << " --help)\n";
    return 2;
  }
  stork::log::Init("stork-bag", log_level);
  stork::rt::PrepareRealtimeProcess();  // SCHED_FIFO (deploy/stork up --record): memory locked

  try {
    if (*record) {
      rec.compression = stork::bag::ParseCompression(rec_compression);
      if (rec.output.empty()) {
        rec.output = DefaultBagPath();
        std::filesystem::create_directories("runs");
      }
      InstallSignalHandlers();
      return stork::bag::RunRecord(rec, g_stop);
    }
    if (*play_cmd) {
      if (play_end >= 0) {
        if (play_end <= play.start_s) {
          std::cerr << "play: --end must be after --start\n";
          return 2;
        }
        play.end_s = play_end;
      }
      InstallSignalHandlers();
      return stork::bag::RunPlay(play, g_stop);
    }
    if (*info) {
      stork::bag::PrintBagInfo(stork::bag::ReadBagInfo(info_file), info_file, std::cout);
      return 0;
    }
    if (*exp) {
      for (const auto& f : stork::bag::ExportCsv(export_file, export_dir, export_topics, std::cerr)) {
        std::cout << f << "\n";
      }
      return 0;
    }
    if (*recover) {
      if (recover_out.empty()) recover_out = RecoveredPath(recover_in);
      const auto r = stork::bag::RecoverMcap(recover_in, recover_out);
      std::cout << "recovered " << r.messages << " messages in " << r.chunks << " chunks, "
                << r.channels << " channels, " << r.metadata << " metadata records into "
                << recover_out << "\n";
      if (r.complete) {
        std::cout << "input was complete (it had its Data End record)\n";
      } else {
        std::cout << "input usable up to byte " << r.good_bytes << " of " << r.input_bytes << ": "
                  << r.stop_reason << "\n";
      }
      return 0;
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
