// Fair share of the compute threads across robots (server/fair_queue.h).

#include "server/fair_queue.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

namespace roomcat::server {
namespace {

TEST(FairQueueTest, ARobotsBurstDoesNotMakeAnotherWaitBehindIt) {
  ThreadPool pool({.num_threads = 1, .max_queue = 64});
  FairQueue fair(&pool);
  std::mutex m;
  std::condition_variable cv;
  bool go = false, holding = false;
  std::vector<std::string> ran;
  // Hold the only thread so that everything below queues up.
  ASSERT_TRUE(fair.Submit("hold", [&] {
    std::unique_lock<std::mutex> lock(m);
    holding = true;
    cv.notify_all();
    cv.wait(lock, [&] { return go; });
  }).ok());
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return holding; });
  }
  auto record = [&](const std::string& who) {
    return [&, who] {
      std::lock_guard<std::mutex> lock(m);
      ran.push_back(who);
    };
  };
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(fair.Submit("A", record("A")).ok());
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(fair.Submit("B", record("B")).ok());
  EXPECT_EQ(fair.queued(), 8);
  {
    std::lock_guard<std::mutex> lock(m);
    go = true;
  }
  cv.notify_all();
  pool.Shutdown();
  const std::vector<std::string> expected = {"A", "B", "A", "B", "A", "A", "A", "A"};
  EXPECT_EQ(ran, expected) << "B's two tasks take turns with A's burst";
  EXPECT_EQ(fair.queued(), 0);
}

TEST(FairQueueTest, AFullPoolRefusesAndQueuesNothing) {
  ThreadPool pool({.num_threads = 1, .max_queue = 1});
  FairQueue fair(&pool);
  std::mutex m;
  std::condition_variable cv;
  bool go = false;
  int runs = 0;
  auto block = [&] {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return go; });
    ++runs;
  };
  ASSERT_TRUE(fair.Submit("A", block).ok());  // running (or queued)
  Status s = Status::Ok();
  int accepted = 1;
  for (int i = 0; i < 4 && s.ok(); ++i) {
    s = fair.Submit("B", [&] {
      std::lock_guard<std::mutex> lock(m);
      ++runs;
    });
    if (s.ok()) ++accepted;
  }
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  {
    std::lock_guard<std::mutex> lock(m);
    go = true;
  }
  cv.notify_all();
  pool.Shutdown();
  EXPECT_EQ(runs, accepted) << "every accepted task ran once, no refused one did";
  EXPECT_EQ(fair.queued(), 0);
}

}  // namespace
}  // namespace roomcat::server
