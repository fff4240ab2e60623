#include <gtest/gtest.h>

#include <thread>

#include "ldv/devices/clock.h"
#include "ldv/devices/status.h"

namespace ldv {
namespace {

TEST(Status, CarriesCodeAndMessage) {
  const Status ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.to_string(), "ok");
  const Status s(StatusCode::timeout, "PTU did not answer 'PP' within 0.5 s");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.to_string(), "timeout: PTU did not answer 'PP' within 0.5 s");
}

TEST(Result, HoldsValueOrStatus) {
  Result<int> v = 42;
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, 42);
  Result<int> e = Status(StatusCode::out_of_range, "pan 3.5 rad beyond +2.7 rad");
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::out_of_range);
  EXPECT_EQ(e.value_or(7), 7);
  // An ok status without a value is a programming error, reported rather than hidden.
  Result<int> bad = Status();
  EXPECT_FALSE(bad.ok());
}

TEST(FastClock, JumpsToTheTimeWaitedFor) {
  FastClock clock;
  EXPECT_DOUBLE_EQ(clock.now_s(), 0.0);
  EXPECT_TRUE(clock.sleep_for(15.0));
  EXPECT_DOUBLE_EQ(clock.now_s(), 15.0);
  EXPECT_TRUE(clock.sleep_until(10.0));  // never goes back
  EXPECT_DOUBLE_EQ(clock.now_s(), 15.0);
}

TEST(FastClock, StopTokenCancelsWait) {
  FastClock clock;
  std::stop_source stop;
  stop.request_stop();
  EXPECT_FALSE(clock.sleep_for(1.0, stop.get_token()));
  EXPECT_DOUBLE_EQ(clock.now_s(), 0.0);
}

TEST(FastClock, ConcurrentSleepersNeverMoveTimeBackwards) {
  FastClock clock;
  std::vector<std::jthread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&clock, t] {
      for (int i = 1; i <= 1000; ++i) (void)clock.sleep_until(i * 0.001 * (t + 1));
    });
  }
  threads.clear();
  EXPECT_DOUBLE_EQ(clock.now_s(), 4.0);
}

TEST(RealTimeClock, StopTokenEndsALongSleep) {
  RealTimeClock clock;
  std::stop_source stop;
  std::jthread stopper([&stop] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    stop.request_stop();
  });
  EXPECT_FALSE(clock.sleep_for(60.0, stop.get_token()));
  EXPECT_LT(clock.now_s(), 60.0);
}

}  // namespace
}  // namespace ldv
