// The deadline schedules of core/periodic.h on a simulated clock: the haptic loop's (phase kept,
// deadlines already past skipped) and the restarting one of the session thread and the
// simulated device (a wake-up later than the limit restarts from it). Expected deadlines are
// written out by hand from the rules, not computed by the code under test.
#include <gtest/gtest.h>

#include <cstdint>

#include "ctr/core/periodic.h"

namespace ctr::core {
namespace {

constexpr std::int64_t P = 1000000;  // 1 ms

TEST(DeadlineSchedule, SkipsAheadAfterAnOverrun) {
  DeadlineSchedule s(0, P);
  EXPECT_EQ(s.next(), P);
  EXPECT_EQ(s.advance(P + 100000), 0);  // on time
  EXPECT_EQ(s.next(), 2 * P);
  // The tick after the 2 ms deadline finishes at 5.3 ms: deadlines 3, 4, 5 ms are skipped.
  EXPECT_EQ(s.advance(5 * P + 300000), 3);
  EXPECT_EQ(s.next(), 6 * P);
  EXPECT_EQ(s.overruns(), 1u);
  EXPECT_EQ(s.advance(6 * P + 10), 0);
  EXPECT_EQ(s.next(), 7 * P);
}

TEST(DeadlineSchedule, KeepsThePhaseOfTheStart) {
  DeadlineSchedule s(250, P);            // deadlines at 250 ns + k ms
  EXPECT_EQ(s.advance(2 * P + 249), 0);  // done 1 ns before the next deadline: kept
  EXPECT_EQ(s.next(), 2 * P + 250);
  EXPECT_EQ(s.advance(3 * P + 250), 1);  // done at the next deadline: that one skipped
  EXPECT_EQ(s.next(), 4 * P + 250);
}

TEST(RestartingSchedule, OnTimeWakeUpsKeepTheDeadlines) {
  RestartingSchedule s(0, P, 5 * P);
  EXPECT_EQ(s.next(), P);
  EXPECT_FALSE(s.wake(P + 300));
  EXPECT_EQ(s.next(), 2 * P);
  EXPECT_FALSE(s.wake(2 * P + 5 * P));  // exactly the limit late: not late
  EXPECT_EQ(s.next(), 3 * P);
  EXPECT_EQ(s.restarts(), 0u);
}

TEST(RestartingSchedule, ALateWakeUpRestartsFromItAndNeverBursts) {
  RestartingSchedule s(0, P, 4 * P);
  EXPECT_TRUE(s.wake(P + 4 * P + 1));      // 4 ms + 1 ns late
  EXPECT_EQ(s.next(), 6 * P + 1);          // one period after the wake-up, not 2 ms
  EXPECT_FALSE(s.wake(6 * P + 1 + 2000));  // and on from there
  EXPECT_EQ(s.next(), 7 * P + 1);
  EXPECT_EQ(s.restarts(), 1u);
}

}  // namespace
}  // namespace ctr::core
