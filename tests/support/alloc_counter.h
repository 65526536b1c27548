// Counting allocations in a test (the "hot loops allocate nothing" tests): linking
// gtos_test_alloc replaces malloc, calloc, realloc (what Eigen uses) and the global operator new
// of the test binary with versions that count while counting is on and forward to glibc
// (__libc_*: glibc's documented route for replacing malloc). Give such a test its own binary.
#pragma once

namespace gtos::testing {

// Resets the count and counts every allocation from now on, on every thread.
void StartCountingAllocations();
// Stops counting; the allocations since StartCountingAllocations.
long StopCountingAllocations();

}  // namespace gtos::testing
