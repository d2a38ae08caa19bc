#pragma once
// Child processes for system tests: started by path with fork/exec, output to files, stopped by
// PID (SIGTERM, then SIGKILL after a grace period), always reaped.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace stork::test {

class ChildProcess {
 public:
  /// Starts `path args...` with `env` added to this process's environment; stdout and stderr go
  /// to `log_prefix`.out / .err. Throws std::runtime_error if fork fails.
  ChildProcess(const std::string& path, const std::vector<std::string>& args,
               const std::map<std::string, std::string>& env, const std::string& log_prefix);
  /// Stops the process if still running (Stop with a 3 s grace period).
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  /// Waits up to `timeout` for the process to exit; its exit code (128 + signal if killed), or
  /// nullopt if still running.
  std::optional<int> WaitExit(std::chrono::milliseconds timeout);
  /// SIGTERM, then SIGKILL after `grace`; returns the exit code. Cleans shared-memory leftovers
  /// (fastdds shm clean) if SIGKILL was needed.
  int Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

  std::string Stdout() const;
  std::string Stderr() const;

 private:
  bool Reap(int options);

  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::string out_path_, err_path_;
};

/// A command line: the executable and its arguments.
struct Command {
  std::string path;
  std::vector<std::string> args;
};

/// Whether SCHED_FIFO (chrt -f) and CPU pinning (taskset) are permitted here and there are at
/// least two CPUs (checked once).
bool RealtimePermitted();

/// Realtime scheduling as `deploy/stork up` does it (docs/realtime.md): `chrt -f PRIO taskset -c
/// CPUS exe args...` where permitted (SCHED_FIFO in pipeline order; the simulator alone on the last
/// CPU, the services on the others), else the plain command.
Command RealtimeCommand(const std::string& exe, std::vector<std::string> args, int prio, bool sim);

/// A DDS domain id for this test process: 20 + 2 * (pid % 100) + offset (offset 0 or 1), so
/// parallel test processes (ctest -j) do not see each other.
int TestDomainId(int offset);

/// Directory for this test's process logs (created).
std::string TestLogDir();

/// Column `name` of a CSV written by `stork-bag export`, as numbers (true/false -> 1/0); empty if
/// the file or the column is absent.
std::vector<double> CsvColumn(const std::string& path, const std::string& name);

/// The first capture group of `pattern`'s first match in `text` as a number (a process's summary
/// or log line); nullopt if nothing matches.
std::optional<double> FirstNumber(const std::string& text, const std::string& pattern);

/// stork-sim's log line of the tick its survival verdict failed ("tick T: survival verdict failed:
/// ...; stale command ticks so far N, in the last 500 ticks M", sim/main.cc FinishTick), from
/// `log` (its stderr or log file); nullopt if the verdict never failed.
std::optional<std::string> VerdictFailureLine(const std::string& log);

/// M of that line: the stale command ticks in the 500 ticks before the failure; nullopt if the
/// verdict never failed.
std::optional<long> StaleTicksBeforeFailure(const std::string& log);

}  // namespace stork::test
