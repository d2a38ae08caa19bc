// The test process's own log level. Its DDS readers run at normal priority
// beside realtime processes, so they miss deadlines and lose samples by design;
// their rate-limited warnings buried the lines that say why a test failed (CI
// keeps only part of a failed test's output). The processes under test log to
// their own files, at their own levels. STORK_TEST_LOG_LEVEL (trace | debug |
// info | warn | err | critical | off) overrides the default, err.

#define CATCH_CONFIG_EXTERNAL_INTERFACES // Catch2 v2: the listener base class
                                         // lives here
#include <catch2/catch.hpp>
#include <spdlog/spdlog.h>

#include <cstdlib>

namespace {

class QuietTestLog : public Catch::TestEventListenerBase {
public:
  using Catch::TestEventListenerBase::TestEventListenerBase;
  void testRunStarting(const Catch::TestRunInfo &) override {
    const char *level = std::getenv("STORK_TEST_LOG_LEVEL");
    spdlog::set_level(level != nullptr ? spdlog::level::from_str(level)
                                       : spdlog::level::err);
  }
};

} // namespace

CATCH_REGISTER_LISTENER(QuietTestLog)
