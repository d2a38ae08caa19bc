#include "dds/delivery_thread.h"

#include <dirent.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

namespace stork::dds {

DeliveryThread DefaultDeliveryThread() {
  const char* env = std::getenv("STORK_DDS_DELIVERY_THREAD");
  if (env == nullptr || *env == '\0') return DeliveryThread::kInherit;
  const std::string v = env;
  if (v == "inherit") return DeliveryThread::kInherit;
  if (v == "no-wakeup-preemption") return DeliveryThread::kNoWakeupPreemption;
  throw std::invalid_argument("STORK_DDS_DELIVERY_THREAD='" + v +
                              "' (expected inherit or no-wakeup-preemption)");
}

std::vector<int> ProcessThreadIds() {
  std::vector<int> ids;
  DIR* d = opendir("/proc/self/task");
  if (d == nullptr) return ids;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    ids.push_back(std::atoi(e->d_name));
  }
  closedir(d);
  std::sort(ids.begin(), ids.end());
  return ids;
}

int ApplyDeliveryThreadPolicy(DeliveryThread policy, const std::vector<int>& before,
                              const std::vector<int>& after) {
  if (policy == DeliveryThread::kInherit || sched_getscheduler(0) != SCHED_OTHER) return 0;
  std::vector<int> created;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                      std::back_inserter(created));
  int changed = 0;
  for (const int tid : created) {
    // Only a thread that inherited SCHED_OTHER from us; never one something else already set.
    if (sched_getscheduler(tid) != SCHED_OTHER) continue;
    const sched_param param{};  // priority 0, as SCHED_BATCH requires; nice is kept
    if (sched_setscheduler(tid, SCHED_BATCH, &param) == 0) {
      ++changed;
    } else if (errno != ESRCH) {  // ESRCH: the thread has already ended
      spdlog::warn("cannot give DDS delivery thread {} SCHED_BATCH: {}", tid, std::strerror(errno));
    }
  }
  return changed;
}

int ThreadSchedulingPolicy(int tid) { return sched_getscheduler(tid); }

}  // namespace stork::dds
