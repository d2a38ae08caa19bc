// DDS-Security system tests (docs/security.md): a secure stork-sim against intruders, a refused
// writer, and a loopback capture that must not contain a sample's bytes. Every test generates its
// own PKI with `deploy/stork security init --dir <temp>`, runs on its own DDS domain, bounds every
// wait and stops what it started by PID.

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "dds/security.h"
#include "process.h"

using namespace std::chrono_literals;
using stork::test::ChildProcess;
namespace fs = std::filesystem;

namespace {

using Env = std::map<std::string, std::string>;

/// Runs `deploy/stork security init --dir DIR` (the script under test); REQUIREs success.
std::string MakePki(const std::string& name) {
  const fs::path dir = fs::path(stork::test::TestLogDir()) / name;
  fs::remove_all(dir);
  const std::string cmd = std::string("'") + STORK_SOURCE_DIR + "/deploy/stork' security init --dir '" +
                          dir.string() + "' >'" + dir.string() + ".log' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir.string() + ".log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  INFO(text);
  REQUIRE(rc == 0);
  REQUIRE(fs::exists(dir / "permissions.p7s"));
  return dir.string();
}

Env Secure(int domain, const std::string& pki, const std::string& identity) {
  return {{"STORK_DOMAIN_ID", std::to_string(domain)},
          {"STORK_SECURE", "1"},
          {"STORK_SECURITY_DIR", pki},
          {"STORK_SECURITY_IDENTITY", identity}};
}

Env Insecure(int domain) { return {{"STORK_DOMAIN_ID", std::to_string(domain)}, {"STORK_SECURE", "0"}}; }

/// Waits until the process printed "ready" (its endpoints exist) or exited.
bool WaitReady(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (p.Stdout().find("ready") != std::string::npos) return true;
    if (!p.running()) return false;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

/// The value of `key=` in the probe's result line, or -1.
int Value(const std::string& out, const std::string& key) {
  std::smatch m;
  if (std::regex_search(out, m, std::regex("\\b" + key + "=(-?[0-9]+)"))) return std::stoi(m[1]);
  return -1;
}

std::string Word(const std::string& out, const std::string& key) {
  std::smatch m;
  if (std::regex_search(out, m, std::regex("\\b" + key + "=([a-z]+)"))) return m[1];
  return "";
}

/// Finishes a probe that runs for a bounded time; returns its stdout.
std::string Finish(ChildProcess& p, std::chrono::milliseconds timeout) {
  if (!p.WaitExit(timeout)) {
    p.Stop();
    FAIL("probe did not finish in time");
  }
  return p.Stdout();
}

std::string Logs(const std::string& name) { return stork::test::TestLogDir() + "/" + name; }

}  // namespace

TEST_CASE("security: participants without a valid identity discover nothing of a secure stork-sim "
          "and cannot inject (and a valid identity runs it)",
          "[system]") {
  const int domain = stork::test::TestDomainId(0);
  const std::string pki = MakePki("pki_a");
  const std::string rogue = MakePki("pki_rogue");  // a second, unrelated CA with the same names

  // The intruders come first (their discovery listeners are then set before the sim appears):
  // one without security, one with a stork-wbc identity signed by the rogue CA.
  ChildProcess plain(STORK_SECURITY_PROBE_EXE, {"intrude", "8"}, Insecure(domain), Logs("a_plain"));
  ChildProcess forged(STORK_SECURITY_PROBE_EXE, {"intrude", "8"}, Secure(domain, rogue, "stork-wbc"),
                      Logs("a_forged"));
  REQUIRE(WaitReady(plain, 10s));
  REQUIRE(WaitReady(forged, 10s));
  ChildProcess sim(STORK_SIM_EXE,
                   {"--mode", "lockstep", "--duration", "0.2", "--startup-timeout", "40",
                    "--log-level", "info"},
                   Secure(domain, pki, "stork-sim"), Logs("a_sim"));

  const std::string plain_out = Finish(plain, 20s);
  const std::string forged_out = Finish(forged, 20s);
  INFO("plain probe: " << plain_out << plain.Stderr().substr(0, 2000));
  INFO("forged probe: " << forged_out << forged.Stderr().substr(0, 2000));
  INFO("sim: " << sim.Stdout().substr(0, 3000) << sim.Stderr().substr(0, 3000));
  // The sim is still waiting for a commander: neither intruder's JointCommand writer matched it.
  REQUIRE(sim.running());
  for (const std::string* out : {&plain_out, &forged_out}) {
    CHECK(Word(*out, "command_writer") == "created");       // locally nothing stops them ...
    CHECK(Value(*out, "command_readers_matched") == 0);     // ... but the sim never matches
    CHECK(Value(*out, "commands_sent") == 0);
    CHECK(Value(*out, "sensor_writers_matched") == 0);
    CHECK(Value(*out, "sensor_samples") == 0);
    CHECK(Value(*out, "writers_discovered") == 0);          // no endpoint of the sim is seen
    CHECK(Value(*out, "readers_discovered") == 0);
  }
  CHECK(Value(plain_out, "secure") == 0);
  CHECK(Value(forged_out, "secure") == 1);
  // Both may see the sim's SPDP announcement (unprotected by design: it starts the handshake);
  // Fast DDS 2.9.1 reports it as a discovered participant even when authentication then fails.
  // That is all they see: no endpoint, no match, no sample (above).
  CHECK(Value(plain_out, "participants_discovered") <= 2);  // the sim and the other intruder

  // Control: the hold commander with the genuine stork-wbc identity makes the same sim run.
  ChildProcess commander(STORK_HOLD_COMMANDER_EXE, {"--mode", "lockstep", "--log-level", "warn"},
                         Secure(domain, pki, "stork-wbc"), Logs("a_commander"));
  const auto rc = sim.WaitExit(60s);
  commander.Stop();
  INFO("sim after the commander: " << sim.Stdout() << sim.Stderr().substr(0, 3000));
  INFO("commander: " << commander.Stderr().substr(0, 3000));
  if (!rc) {
    sim.Stop();
    FAIL("the secure sim did not finish with a genuine commander");
  }
  CHECK(*rc == 0);
  CHECK(sim.Stdout().find("command timeouts      0") != std::string::npos);
}

TEST_CASE("security: an authenticated participant without write permission on JointCommand is "
          "refused",
          "[system]") {
  const int domain = stork::test::TestDomainId(1);
  const std::string pki = MakePki("pki_b");
  ChildProcess sim(STORK_SIM_EXE,
                   {"--mode", "lockstep", "--duration", "0.1", "--startup-timeout", "40"},
                   Secure(domain, pki, "stork-sim"), Logs("b_sim"));
  // stork-disturb is a genuine identity: it may publish Disturbance and nothing else.
  ChildProcess probe(STORK_SECURITY_PROBE_EXE, {"intrude", "8"}, Secure(domain, pki, "stork-disturb"),
                     Logs("b_disturb"));
  const std::string out = Finish(probe, 30s);
  INFO("probe: " << out << probe.Stderr().substr(0, 3000));
  INFO("sim: " << sim.Stdout().substr(0, 3000) << sim.Stderr().substr(0, 3000));
  CHECK(Value(out, "secure") == 1);
  CHECK(Word(out, "command_writer") == "refused");   // access control refuses the DataWriter
  CHECK(Word(out, "sensor_reader") == "refused");    // and a reader it has no grant for
  CHECK(Word(out, "disturbance_writer") == "created");
  CHECK(Value(out, "disturbance_readers_matched") == 1);  // authenticated: its own grant works
  CHECK(Value(out, "participants_discovered") >= 1);
  REQUIRE(sim.running());  // still no commander
  sim.Stop();
}

namespace {

/// Counts occurrences of `needle` in the file.
int CountInFile(const std::string& path, const std::string& needle) {
  std::ifstream f(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  int n = 0;
  for (auto pos = data.find(needle); pos != std::string::npos; pos = data.find(needle, pos + 1)) ++n;
  return n;
}

std::string FindTcpdump() {
  for (const char* p : {"/usr/bin/tcpdump", "/usr/sbin/tcpdump", "/bin/tcpdump", "/sbin/tcpdump"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

struct Capture {
  int packets_with_pattern = -1;
  int received = -1, with_pattern = -1, published = -1;
  std::size_t pcap_bytes = 0;
};

/// Publisher (stork-sim identity) -> subscriber (stork-estimator identity) over UDP only, captured
/// on lo for the domain's port range (RTPS: 7400 + 250 * domain .. + 249).
Capture CaptureRun(bool secure, int domain, const std::string& pki, const std::string& name) {
  const std::string tcpdump = FindTcpdump();
  REQUIRE_FALSE(tcpdump.empty());  // Debian package tcpdump (deploy/debian-packages.txt)
  const int base = 7400 + 250 * domain;
  const std::string pcap = Logs(name + ".pcap");
  fs::remove(pcap);
  ChildProcess dump(tcpdump,
                    {"-i", "lo", "-n", "-U", "-s", "0", "-w", pcap, "udp", "portrange",
                     std::to_string(base) + "-" + std::to_string(base + 249)},
                    {}, Logs(name + "_tcpdump"));
  // tcpdump says "listening on lo" on stderr once the capture runs.
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (dump.Stderr().find("listening on") == std::string::npos && dump.running() &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  INFO("tcpdump: " << dump.Stderr());
  REQUIRE(dump.Stderr().find("listening on") != std::string::npos);

  auto env = [&](const std::string& identity) {
    Env e = secure ? Secure(domain, pki, identity) : Insecure(domain);
    e["STORK_DDS_TRANSPORT"] = "udp";  // no SHM transport: every message crosses lo
    return e;
  };
  ChildProcess sub(STORK_SECURITY_PROBE_EXE, {"subscribe", "6"}, env("stork-estimator"),
                   Logs(name + "_sub"));
  REQUIRE(WaitReady(sub, 10s));
  ChildProcess pub(STORK_SECURITY_PROBE_EXE, {"publish", "4"}, env("stork-sim"), Logs(name + "_pub"));
  const std::string pub_out = Finish(pub, 20s);
  const std::string sub_out = Finish(sub, 20s);
  std::this_thread::sleep_for(300ms);
  dump.Stop();
  INFO("publisher: " << pub_out << pub.Stderr().substr(0, 2000));
  INFO("subscriber: " << sub_out << sub.Stderr().substr(0, 2000));
  Capture c;
  c.published = Value(pub_out, "published");
  c.received = Value(sub_out, "received");
  c.with_pattern = Value(sub_out, "with_pattern");
  CHECK(Value(pub_out, "secure") == (secure ? 1 : 0));
  c.pcap_bytes = fs::exists(pcap) ? fs::file_size(pcap) : 0;
  c.packets_with_pattern = CountInFile(pcap, "STORKPAT");
  return c;
}

}  // namespace

TEST_CASE("security: a loopback capture of a secure run holds no plaintext sample (an insecure "
          "run's does)",
          "[system]") {
  const int domain = stork::test::TestDomainId(0);
  const std::string pki = MakePki("pki_c");
  // Both runs: UDP only and no data-sharing, so the samples must cross lo and be captured.
  const Capture plain = CaptureRun(false, domain, pki, "c_plain");
  const Capture secure = CaptureRun(true, domain, pki, "c_secure");
  INFO("insecure: published " << plain.published << " received " << plain.received << " pattern in pcap "
                              << plain.packets_with_pattern << " (" << plain.pcap_bytes << " bytes)");
  INFO("secure: published " << secure.published << " received " << secure.received
                            << " pattern in pcap " << secure.packets_with_pattern << " ("
                            << secure.pcap_bytes << " bytes)");
  // The grep works: the insecure run's samples are in the capture in clear.
  REQUIRE(plain.received > 10);
  REQUIRE(plain.with_pattern == plain.received);
  CHECK(plain.packets_with_pattern >= plain.received);
  // The secure run delivered as many samples (decrypted at the reader) ...
  REQUIRE(secure.received > 10);
  CHECK(secure.with_pattern == secure.received);
  CHECK(secure.pcap_bytes > plain.pcap_bytes / 2);  // traffic was captured ...
  CHECK(secure.packets_with_pattern == 0);          // ... but none of it is plaintext
}

TEST_CASE("security: STORK_SECURE selects the identity and the files, and refuses bad settings",
          "[system]") {
  const std::string pki = MakePki("pki_env");
  struct Restore {
    ~Restore() {
      unsetenv("STORK_SECURE");
      unsetenv("STORK_SECURITY_DIR");
      unsetenv("STORK_SECURITY_IDENTITY");
      unsetenv("STORK_DDS_TRANSPORT");
    }
  } restore;
  unsetenv("STORK_SECURITY_IDENTITY");
  unsetenv("STORK_SECURE");
  CHECK_FALSE(stork::dds::ResolveSecurity("stork-sim").enabled);
  setenv("STORK_SECURE", "yes please", 1);
  CHECK_THROWS_AS(stork::dds::ResolveSecurity(), std::invalid_argument);

  setenv("STORK_SECURE", "1", 1);
  setenv("STORK_SECURITY_DIR", pki.c_str(), 1);
  // Default identity: the executable's name; then the process name; the environment wins.
  CHECK(stork::dds::ResolveSecurity().identity == "test_security");
  CHECK(stork::dds::ResolveSecurity("stork-planner").identity == "stork-planner");
  setenv("STORK_SECURITY_IDENTITY", "stork-wbc", 1);
  const stork::dds::SecurityConfig c = stork::dds::ResolveSecurity("stork-planner");
  CHECK(c.enabled);
  CHECK(c.identity == "stork-wbc");
  CHECK(c.dir == pki);

  eprosima::fastdds::dds::DomainParticipantQos qos;
  stork::dds::AddSecurityProperties(c, qos);
  std::map<std::string, std::string> props;
  auto count_sec = [](const eprosima::fastdds::dds::DomainParticipantQos& q) {
    int n = 0;
    for (const auto& p : q.properties().properties()) n += p.name().rfind("dds.sec.", 0) == 0;
    return n;
  };
  for (const auto& p : qos.properties().properties()) props[p.name()] = p.value();
  CHECK(count_sec(qos) == 9);
  CHECK(props["dds.sec.auth.plugin"] == "builtin.PKI-DH");
  CHECK(props["dds.sec.access.plugin"] == "builtin.Access-Permissions");
  CHECK(props["dds.sec.crypto.plugin"] == "builtin.AES-GCM-GMAC");
  CHECK(props["dds.sec.auth.builtin.PKI-DH.identity_certificate"] ==
        "file://" + pki + "/identities/stork-wbc/cert.pem");
  CHECK(props["dds.sec.access.builtin.Access-Permissions.permissions"] ==
        "file://" + pki + "/permissions.p7s");
  // Adding twice replaces, never duplicates.
  stork::dds::AddSecurityProperties(c, qos);
  CHECK(count_sec(qos) == 9);

  // An identity without files, or a path-like one, never yields an insecure participant.
  setenv("STORK_SECURITY_IDENTITY", "stork-nobody", 1);
  eprosima::fastdds::dds::DomainParticipantQos other;
  CHECK_THROWS_WITH(stork::dds::AddSecurityProperties(stork::dds::ResolveSecurity(), other),
                    Catch::Contains("identities/stork-nobody/cert.pem"));
  setenv("STORK_SECURITY_IDENTITY", "../ca", 1);
  CHECK_THROWS_AS(stork::dds::ResolveSecurity(), std::invalid_argument);

  setenv("STORK_DDS_TRANSPORT", "carrier-pigeon", 1);
  CHECK_THROWS_AS(stork::dds::ApplyTransportOverride(other), std::invalid_argument);
  setenv("STORK_DDS_TRANSPORT", "udp", 1);
  CHECK(stork::dds::ApplyTransportOverride(other));
  CHECK_FALSE(other.transport().use_builtin_transports);
  CHECK(other.transport().user_transports.size() == 1);
  unsetenv("STORK_DDS_TRANSPORT");

  // The supervisor's participant id for a restarted service.
  unsetenv("STORK_DDS_PARTICIPANT_ID");
  eprosima::fastdds::dds::DomainParticipantQos ids;
  const int auto_id = ids.wire_protocol().participant_id;
  CHECK_FALSE(stork::dds::ApplyParticipantIdOverride(ids));
  CHECK(ids.wire_protocol().participant_id == auto_id);
  for (const char* bad : {"x", "12abc", "-1", "120", "1001", "1e3", " 7"}) {
    setenv("STORK_DDS_PARTICIPANT_ID", bad, 1);
    CHECK_THROWS_WITH(stork::dds::ApplyParticipantIdOverride(ids), Catch::Contains("STORK_DDS_PARTICIPANT_ID"));
  }
  CHECK(ids.wire_protocol().participant_id == auto_id);
  setenv("STORK_DDS_PARTICIPANT_ID", "119", 1);
  CHECK(stork::dds::ApplyParticipantIdOverride(ids));
  CHECK(ids.wire_protocol().participant_id == 119);
  unsetenv("STORK_DDS_PARTICIPANT_ID");
}

TEST_CASE("security: security init is idempotent and refuses to overwrite a partial PKI",
          "[system]") {
  const std::string pki = MakePki("pki_idem");
  const std::string stork = std::string("'") + STORK_SOURCE_DIR + "/deploy/stork' security init --dir '" + pki + "'";
  const auto cert = fs::path(pki) / "identities/stork-sim/cert.pem";
  const auto before = fs::last_write_time(cert);
  CHECK(std::system((stork + " >/dev/null 2>&1").c_str()) == 0);  // complete: nothing done
  CHECK(fs::last_write_time(cert) == before);
  fs::remove(fs::path(pki) / "governance.p7s");
  CHECK(std::system((stork + " >/dev/null 2>&1").c_str()) != 0);  // partial: refused
  CHECK_FALSE(fs::exists(fs::path(pki) / "governance.p7s"));
  CHECK(std::system((stork + " --force >/dev/null 2>&1").c_str()) == 0);
  CHECK(fs::exists(fs::path(pki) / "governance.p7s"));
  // Private keys are readable by their owner only.
  const auto perms = fs::status(fs::path(pki) / "identities/stork-sim/key.pem").permissions();
  CHECK((perms & (fs::perms::group_all | fs::perms::others_all)) == fs::perms::none);
}

TEST_CASE("security: stork-bag records a secure run with its identity (an insecure stork-bag sees "
          "nothing) and refuses to play into it",
          "[system]") {
  const int domain = stork::test::TestDomainId(1);
  const std::string pki = MakePki("pki_e");
  const std::string secure_bag = Logs("e_secure.mcap");
  const std::string plain_bag = Logs("e_plain.mcap");
  fs::remove(secure_bag);
  fs::remove(plain_bag);
  // Uncompressed chunks, so the decrypted samples' pattern can be looked for in the file.
  ChildProcess rec(STORK_BAG_EXE, {"record", "-o", secure_bag, "--compression", "none"},
                   Secure(domain, pki, "stork-bag"), Logs("e_record"));
  ChildProcess plain(STORK_BAG_EXE, {"record", "-o", plain_bag, "--compression", "none"},
                     Insecure(domain), Logs("e_plain_record"));
  // The publisher waits for a matched reader (the secure recorder), then sends at 100 Hz for 3 s.
  ChildProcess pub(STORK_SECURITY_PROBE_EXE, {"publish", "3"}, Secure(domain, pki, "stork-sim"),
                   Logs("e_pub"));
  const std::string pub_out = Finish(pub, 30s);
  std::this_thread::sleep_for(500ms);
  INFO("publisher: " << pub_out << pub.Stderr().substr(0, 2000));
  INFO("secure recorder: " << rec.Stdout().substr(0, 3000) << rec.Stderr().substr(0, 3000));
  INFO("insecure recorder: " << plain.Stdout().substr(0, 2000) << plain.Stderr().substr(0, 2000));
  CHECK(rec.Stop() == 0);  // SIGTERM closes the file properly
  CHECK(plain.Stop() == 0);
  const int published = Value(pub_out, "published");
  REQUIRE(published > 10);
  CHECK(Value(pub_out, "secure") == 1);

  // The secure recording holds every sample, decrypted: one pattern per double in each sample.
  ChildProcess info(STORK_BAG_EXE, {"info", secure_bag}, {}, Logs("e_info"));
  REQUIRE(info.WaitExit(20s) == 0);
  INFO("info: " << info.Stdout() << info.Stderr());
  CHECK(info.Stdout().find(std::to_string(published) + " of " + std::to_string(published) +
                           " received, 0 lost") != std::string::npos);
  CHECK(CountInFile(secure_bag, "STORKPAT") >= published);
  // The insecure recorder discovered nothing of the secure domain.
  CHECK(CountInFile(plain_bag, "STORKPAT") == 0);
  ChildProcess plain_info(STORK_BAG_EXE, {"info", plain_bag}, {}, Logs("e_plain_info"));
  REQUIRE(plain_info.WaitExit(20s).has_value());
  INFO("insecure info: " << plain_info.Stdout() << plain_info.Stderr());
  CHECK(plain_info.Stdout().find("stork/sensor_data") == std::string::npos);

  // stork-bag may not publish under access control: play fails with a message saying why.
  ChildProcess play(STORK_BAG_EXE, {"play", secure_bag}, Secure(domain, pki, "stork-bag"),
                    Logs("e_play"));
  const auto play_rc = play.WaitExit(30s);
  INFO("play: " << play.Stdout() << play.Stderr());
  REQUIRE(play_rc.has_value());
  CHECK(*play_rc != 0);
  CHECK((play.Stdout() + play.Stderr()).find("may not publish") != std::string::npos);
}
