// Counts heap allocations in a test binary, for the "no heap at run time" tests.
// Link tests/support/allocation_counter.cpp into the binary: it replaces malloc and
// operator new with counting versions (or, under AddressSanitizer, whose allocator
// serves both, counts through the sanitizer's malloc hook).
#pragma once

namespace busrange::testing {

// Allocations so far in this process (operator new and malloc).
long allocations();

}  // namespace busrange::testing
