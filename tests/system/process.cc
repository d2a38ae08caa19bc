#include "process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace stork::test {

ChildProcess::ChildProcess(const std::string& path, const std::vector<std::string>& args,
                           const std::map<std::string, std::string>& env,
                           const std::string& log_prefix)
    : out_path_(log_prefix + ".out"), err_path_(log_prefix + ".err") {
  std::vector<std::string> argv_s = {path};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) dup2(out, STDOUT_FILENO);
    if (err >= 0) dup2(err, STDERR_FILENO);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exit_code_) Stop();
}

bool ChildProcess::Reap(int options) {
  if (exit_code_) return true;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, options);
  if (r != pid_) return false;
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return true;
}

bool ChildProcess::running() { return !Reap(WNOHANG); }

std::optional<int> ChildProcess::WaitExit(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!Reap(WNOHANG)) {
    if (std::chrono::steady_clock::now() >= until) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_code_;
}

int ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (exit_code_) return *exit_code_;
  kill(pid_, SIGTERM);
  if (auto rc = WaitExit(grace)) return *rc;
  kill(pid_, SIGKILL);
  Reap(0);
  [[maybe_unused]] const int rc = std::system("fastdds shm clean > /dev/null 2>&1");
  return *exit_code_;
}

static std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string ChildProcess::Stdout() const { return ReadFile(out_path_); }
std::string ChildProcess::Stderr() const { return ReadFile(err_path_); }

int TestDomainId(int offset) { return 20 + 2 * static_cast<int>(getpid() % 100) + offset; }

std::string TestLogDir() {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("stork_system_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  return dir;
}

bool RealtimePermitted() {
  static const bool ok =
      std::thread::hardware_concurrency() >= 2 &&
      std::system("chrt -f 1 true >/dev/null 2>&1 && taskset -c 0 true >/dev/null 2>&1") == 0;
  return ok;
}

Command RealtimeCommand(const std::string& exe, std::vector<std::string> args, int prio, bool sim) {
  if (!RealtimePermitted()) return {exe, std::move(args)};
  const unsigned n = std::thread::hardware_concurrency();
  const std::string cpus = sim ? std::to_string(n - 1) : "0-" + std::to_string(n - 2);
  std::vector<std::string> a{"-f", std::to_string(prio), "taskset", "-c", cpus, exe};
  a.insert(a.end(), args.begin(), args.end());
  return {"/usr/bin/chrt", a};
}

std::vector<double> CsvColumn(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::string line;
  std::vector<double> out;
  if (!std::getline(in, line)) return out;
  int col = -1, k = 0;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ','); ++k) {
    if (h == name) col = k;
  }
  if (col < 0) return out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (int i = 0; i <= col && std::getline(ls, cell, ','); ++i) {
    }
    if (cell == "true") out.push_back(1.0);
    else if (cell == "false") out.push_back(0.0);
    else out.push_back(std::strtod(cell.c_str(), nullptr));
  }
  return out;
}

std::optional<std::string> VerdictFailureLine(const std::string& log) {
  const std::size_t at = log.find("survival verdict failed");
  if (at == std::string::npos) return std::nullopt;
  const std::size_t begin = log.rfind('\n', at) + 1;  // npos + 1 = 0: the first line
  return log.substr(begin, log.find('\n', at) - begin);
}

std::optional<double> FirstNumber(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex(pattern))) return std::stod(m[1].str());
  return std::nullopt;
}

std::optional<long> StaleTicksBeforeFailure(const std::string& log) {
  const std::optional<std::string> line = VerdictFailureLine(log);
  if (!line) return std::nullopt;
  const std::optional<double> recent = FirstNumber(*line, R"(in the last \d+ ticks (\d+))");
  if (!recent) return std::nullopt;
  return static_cast<long>(*recent);
}

}  // namespace stork::test
