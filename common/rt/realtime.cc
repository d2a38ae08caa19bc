#include "rt/realtime.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

namespace stork::rt {
namespace {

/// Touches `bytes` of stack below the caller's frame, one write per page, so the pages are mapped
/// (and, after mlockall, locked) before the control loop needs them.
__attribute__((noinline)) void PrefaultStack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  unsigned char buf[kChunk];
  volatile unsigned char* page = buf;  // volatile stores: not optimised away
  for (std::size_t i = 0; i < kChunk; i += 4096) page[i] = 0;
  page[kChunk - 1] = 0;
  if (bytes > kChunk) PrefaultStack(bytes - kChunk);
}

}  // namespace

bool RunsRealtime() {
  const int policy = sched_getscheduler(0);
  return policy == SCHED_FIFO || policy == SCHED_RR;
}

MemoryLock PrepareRealtimeMemory(std::size_t stack_bytes, bool force) {
  MemoryLock r;
  r.realtime = RunsRealtime();
  if (!r.realtime && !force) return r;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.locked = true;
  } else {
    r.error = errno;
  }
  PrefaultStack(stack_bytes);
  r.stack_bytes = stack_bytes;
  return r;
}

std::string Describe(const MemoryLock& lock) {
  if (!lock.realtime && !lock.locked) return "realtime memory: not a realtime process, memory not locked";
  std::string s = lock.locked ? "realtime memory: mlockall(MCL_CURRENT | MCL_FUTURE) done"
                              : std::string("realtime memory: mlockall refused (") + std::strerror(lock.error) +
                                    "; needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK), running on unlocked memory";
  s += ", " + std::to_string(lock.stack_bytes / 1024) + " KiB of stack pre-faulted";
  return s;
}

MemoryLock PrepareRealtimeProcess() {
  const MemoryLock r = PrepareRealtimeMemory();
  if (r.realtime) {
    if (r.locked) {
      spdlog::info("{}", Describe(r));
    } else {
      spdlog::warn("{}", Describe(r));
    }
  }
  return r;
}

}  // namespace stork::rt
