// bag_load_check FILE.mcap REPORT [--json OUT]: the "nothing lost" check of a load recording
// (bag_load_check.h) as a program, for `deploy/stork bagload`. Prints the per-topic table; exit 0
// if nothing was lost, 1 if the check failed or the file is damaged, 2 on bad arguments.

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "log/cli.h"
#include "bag_load_check.h"

int main(int argc, char** argv) {
  CLI::App app{"bag_load_check: compare a load recording with the load publisher's report"};
  std::string mcap, report_path, json_path;
  app.add_option("file", mcap, "MCAP file written by stork-bag record")->required()->check(CLI::ExistingFile);
  app.add_option("report", report_path, "bag_load_publisher --report file")->required()->check(CLI::ExistingFile);
  app.add_option("--json", json_path, "also write the result as JSON");
  if (const auto rc = stork::cli::Parse(app, argc, argv)) return *rc;
  try {
    std::ifstream in(report_path);
    std::stringstream text;
    text << in.rdbuf();
    const auto report = stork::bagload::ParsePublisherReport(text.str());
    const auto check = stork::bagload::CheckLoadRecording(mcap, report);
    stork::bagload::PrintLoadCheck(check, std::cout);
    if (!json_path.empty()) {
      std::ofstream j(json_path, std::ios::trunc);
      j << stork::bagload::LoadCheckJson(check) << "\n";
      if (!j) {
        std::cerr << "bag_load_check: cannot write " << json_path << "\n";
        return 1;
      }
    }
    return check.ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bag_load_check: " << e.what() << "\n";
    return 1;
  }
}
