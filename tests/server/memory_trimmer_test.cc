// The idle heap trim (issue 24's RSS after overload): once per idle period,
// never while busy, never before the server was first busy.

#include "server/memory_trimmer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace roomcat::server {
namespace {

// Waits up to 10 s for `trimmer` to have done `n` trims.
bool WaitForTrims(const IdleMemoryTrimmer& trimmer, int n) {
  for (int i = 0; i < 1000 && trimmer.trims() < n; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return trimmer.trims() >= n;
}

TEST(IdleMemoryTrimmerTest, TrimsOncePerIdlePeriodAfterTheServerWasBusy) {
  std::atomic<bool> idle{true};
  IdleMemoryTrimmer trimmer(0.05, [&] { return idle.load(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(trimmer.trims(), 0) << "nothing to give back before the first session";

  // Busy for many of the trimmer's looks (every 12.5 ms here), even on a
  // loaded machine.
  idle = false;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(trimmer.trims(), 0) << "never while a session is open";
  idle = true;
  ASSERT_TRUE(WaitForTrims(trimmer, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(trimmer.trims(), 1) << "one trim per idle period";

  idle = false;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  idle = true;
  ASSERT_TRUE(WaitForTrims(trimmer, 2)) << "the next idle period trims again";
  trimmer.Shutdown();
  trimmer.Shutdown();  // idempotent
}

TEST(IdleMemoryTrimmerTest, ZeroTurnsItOff) {
  std::atomic<bool> idle{false};
  IdleMemoryTrimmer trimmer(0, [&] { return idle.load(); });
  idle = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(trimmer.trims(), 0);
}

}  // namespace
}  // namespace roomcat::server
