#include "sim/time.h"

#include <gtest/gtest.h>

namespace seatwin::sim {
namespace {

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(SecondsToNs(1.5), 1'500'000'000);
  EXPECT_EQ(SecondsToNs(-0.25), -250'000'000);
  EXPECT_DOUBLE_EQ(NsToSeconds(2'000'000'001), 2.000000001);
}

TEST(Time, ScheduleHasNoDrift) {
  // 3 Hz has no exact ns period; accumulating the rounded period would drift 1/3 ns per tick
  const Schedule s(3.0);
  EXPECT_EQ(s.TickTime(0), 0);
  EXPECT_EQ(s.TickTime(1), 333'333'333);
  EXPECT_EQ(s.TickTime(3), kNsPerSecond);
  EXPECT_EQ(s.TickTime(3'000'000), 1'000'000 * kNsPerSecond);  // exact after 11.6 days
  TimeNs accumulated = 0;
  for (int k = 0; k < 3'000'000; ++k) accumulated += 333'333'333;
  EXPECT_NE(accumulated, s.TickTime(3'000'000));  // the naive way would drift
}

TEST(Time, ScheduleIndexing) {
  const Schedule s(10.0, 5);
  EXPECT_EQ(s.TickTime(2), 5 + 200'000'000);
  EXPECT_EQ(s.FirstTickAtOrAfter(0), 0);
  EXPECT_EQ(s.FirstTickAtOrAfter(5), 0);
  EXPECT_EQ(s.FirstTickAtOrAfter(6), 1);
  EXPECT_EQ(s.FirstTickAtOrAfter(5 + 100'000'000), 1);
  EXPECT_EQ(s.TickCount(5 + kNsPerSecond), 11);  // ticks 0..10 inclusive
  EXPECT_EQ(s.TickCount(4), 0);
}

}  // namespace
}  // namespace seatwin::sim
