#pragma once
// Memory for realtime processes (docs/realtime.md). `deploy/stork up --rt auto` starts the
// simulator and the services under SCHED_FIFO (chrt -f); such a process locks its memory so that no
// control tick takes a page fault: no first touch of a reserved buffer or a new stack page, and no
// code page of the process or its libraries taken away by reclaim (this VM runs DAMON `pageout`,
// kdamond) and read back from disk in a tick.

#include <cstddef>
#include <string>

namespace stork::rt {

/// Outcome of PrepareRealtimeMemory.
struct MemoryLock {
  bool realtime = false;       ///< the calling thread runs under SCHED_FIFO or SCHED_RR
  bool locked = false;         ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  int error = 0;               ///< errno of a failed mlockall
  std::size_t stack_bytes = 0; ///< bytes of the calling thread's stack pre-faulted
};

/// Whether the calling thread runs under a realtime policy (SCHED_FIFO or SCHED_RR).
bool RunsRealtime();

/// If the calling thread runs realtime (or `force`): lock every current and future page of the
/// process in RAM (mlockall(MCL_CURRENT | MCL_FUTURE); later mappings such as Fast DDS's thread
/// stacks and shared-memory segments are populated when they are mapped) and pre-fault
/// `stack_bytes` of the calling thread's stack. Call it once, early in main, before the control
/// loop. A refused mlockall (no CAP_IPC_LOCK and RLIMIT_MEMLOCK too small) is reported in the
/// result, not thrown: the process runs on unlocked memory.
MemoryLock PrepareRealtimeMemory(std::size_t stack_bytes = 256 * 1024, bool force = false);

/// One log line for the result, e.g. "realtime memory: mlockall done, 256 KiB of stack pre-faulted".
std::string Describe(const MemoryLock& lock);

/// PrepareRealtimeMemory() and, when the process runs realtime, its Describe() line logged
/// (info if locked, warn if mlockall was refused). Returns the result.
MemoryLock PrepareRealtimeProcess();

}  // namespace stork::rt
