// The log level of the system tests that host DDS readers in the test process (test_stack,
// test_system). Those readers run at normal priority beside realtime processes, so they miss
// deadlines and lose samples by design; their rate-limited warnings buried the lines that say why
// a test failed (CI keeps only part of a failed test's output). The processes under test log to
// their own files, at their own levels. STORK_TEST_LOG_LEVEL (trace | debug | info | warn | err |
// critical | off) overrides the default, err.

#define CATCH_CONFIG_EXTERNAL_INTERFACES  // Catch2 v2: the listener base class lives here
#include <catch2/catch.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

class QuietTestLog : public Catch::TestEventListenerBase {
 public:
  using Catch::TestEventListenerBase::TestEventListenerBase;
  void testRunStarting(const Catch::TestRunInfo&) override {
    const char* name = std::getenv("STORK_TEST_LOG_LEVEL");
    spdlog::level::level_enum level = spdlog::level::err;
    if (name != nullptr) {
      level = spdlog::level::from_str(name);  // an unknown name gives off
      if (level == spdlog::level::off && std::string(name) != "off") {
        std::fprintf(stderr,
                     "STORK_TEST_LOG_LEVEL: unknown level '%s' (trace, debug, info, warn, err, critical, "
                     "off); using err\n",
                     name);
        level = spdlog::level::err;
      }
    }
    spdlog::set_level(level);
  }
};

}  // namespace

CATCH_REGISTER_LISTENER(QuietTestLog)
