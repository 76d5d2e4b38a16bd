#include "sim/assert.h"

#include <cstdio>
#include <cstdlib>

namespace seatwin::sim::internal {

// the one place library code writes to stderr: a broken invariant is a seatwin bug, and we abort
void AssertionFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "seatwin: internal invariant failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace seatwin::sim::internal
