#pragma once
// Scheduling of the delivery thread Fast DDS creates with each data-sharing DataReader (its
// data-sharing listener: it wakes on the writer's notification, takes the sample and calls
// on_data_available). docs/dds.md ("Wake-ups") has the measurements behind this.

#include <string>
#include <vector>

namespace stork::dds {

/// What a Reader does with the thread(s) Fast DDS creates together with it.
enum class DeliveryThread {
  kInherit,  ///< default: Fast DDS's thread keeps the creating thread's policy
  /// If the creating thread runs SCHED_OTHER, the new thread gets SCHED_BATCH: the same CPU share
  /// (same nice value), but its wake-up does not preempt the running thread. The writer wakes this
  /// thread from inside write(), still holding the data-sharing notification's lock; preempted
  /// there, the woken thread blocks on that lock and needs a second wake-up (a lock convoy, ~0.4
  /// extra sleeps per message measured). Not the default: under load the thread then also waits
  /// for unrelated CPU-bound work to use up its slice (p90 up to 4 ms measured, docs/dds.md).
  /// Equal SCHED_FIFO priorities avoid the convoy anyway, so a SCHED_FIFO creator is left alone.
  kNoWakeupPreemption,
};

/// The policy a Reader uses when its code names none: $STORK_DDS_DELIVERY_THREAD ("inherit" or
/// "no-wakeup-preemption"), else kInherit. Throws std::invalid_argument (naming the
/// variable) for any other value.
DeliveryThread DefaultDeliveryThread();

/// The thread ids of this process (/proc/self/task), sorted.
std::vector<int> ProcessThreadIds();

/// Applies `policy` to the threads in `after` that are not in `before` (both sorted, from
/// ProcessThreadIds() around the creation of a DataReader by the calling thread). Returns how many
/// threads were changed (0 for kInherit or a calling thread that is not SCHED_OTHER).
int ApplyDeliveryThreadPolicy(DeliveryThread policy, const std::vector<int>& before,
                              const std::vector<int>& after);

/// The scheduling policy of thread `tid` of this process (SCHED_OTHER, SCHED_BATCH, ...), -1 if
/// it does not exist.
int ThreadSchedulingPolicy(int tid);

}  // namespace stork::dds
