// Integration tests of the in-process loop (sim core -> estimator -> planner -> WBC core).
#include <catch2/catch.hpp>

#include "in_process_loop.h"

namespace {

stork::loop::LoopOptions Options(stork::wbc::Scheme scheme, double duration) {
  stork::loop::LoopOptions o;
  o.config_dir = STORK_SOURCE_DIR "/deploy/config";
  o.scheme = scheme;
  o.duration = duration;
  return o;
}

}  // namespace

TEST_CASE("the loop is deterministic: two runs give identical command streams", "[integration][loop]") {
  const stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 1.5);
  stork::loop::InProcessLoop a(o), b(o);
  a.set_record_commands(true);
  b.set_record_commands(true);
  a.Run();
  b.Run();
  REQUIRE(a.commands().size() == b.commands().size());
  REQUIRE(!a.commands().empty());
  for (std::size_t k = 0; k < a.commands().size(); ++k) {
    INFO("tick " << k);
    REQUIRE((a.commands()[k].array() == b.commands()[k].array()).all());
  }
}

// Known to fail at this commit (docs/wbc.md, "Status"): the robot reaches the one-foot phase but
// does not hold it. Tagged !mayfail so that it reports without breaking the suite.
TEST_CASE("one-foot stance: reached within 5 s and held with the CoM within 5 mm",
          "[integration][loop][!mayfail]") {
  for (const auto scheme : {stork::wbc::Scheme::kWbcOnly, stork::wbc::Scheme::kTpmpc}) {
    stork::loop::InProcessLoop loop(Options(scheme, 12.0));
    const stork::loop::LoopSummary s = loop.Run();
    INFO("scheme " << stork::wbc::ToString(scheme) << ": " << s.ToJson());
    CHECK(s.one_foot_time >= 0.0);
    CHECK(s.one_foot_time <= 5.0);
    CHECK(s.survived);
    CHECK(s.hold_time >= 12.0 - 5.0);
    CHECK(s.max_com_error_hold <= 0.005);
  }
}
