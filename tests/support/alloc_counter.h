#pragma once
// Counts heap allocations made by the current thread while a scope is active. Linked into test
// executables only (alloc_counter.cc replaces global operator new/delete).
//
//   stork::test::AllocationCounter counter;
//   controller.Step(...);
//   REQUIRE(counter.count() == 0);

#include <cstddef>

namespace stork::test {

/// Number of allocations made by this thread since it started; never reset.
std::size_t ThreadAllocationCount();

class AllocationCounter {
 public:
  AllocationCounter() : start_(ThreadAllocationCount()) {}
  /// Allocations made by this thread since construction.
  std::size_t count() const { return ThreadAllocationCount() - start_; }

 private:
  std::size_t start_;
};

}  // namespace stork::test
