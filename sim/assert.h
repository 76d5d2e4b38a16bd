#pragma once
/// @file
/// Programmer-invariant checks. `SEATWIN_DEMAND` is always on; `SEATWIN_ASSERT` only in debug builds.
/// A failed check prints the condition, file and line to stderr and aborts: it marks a bug in seatwin,
/// never a user-input problem (those throw `sim::InputError`).

namespace seatwin::sim::internal {
[[noreturn]] void AssertionFailed(const char* condition, const char* file, int line);
}  // namespace seatwin::sim::internal

#define SEATWIN_DEMAND(cond)                                                           \
  do {                                                                                 \
    if (!(cond)) ::seatwin::sim::internal::AssertionFailed(#cond, __FILE__, __LINE__); \
  } while (0)

#ifdef NDEBUG
#define SEATWIN_ASSERT(cond) \
  do {                       \
  } while (0)
#else
#define SEATWIN_ASSERT(cond) SEATWIN_DEMAND(cond)
#endif
