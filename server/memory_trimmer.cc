#include "server/memory_trimmer.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>

#include "core/common/logging.h"

namespace roomcat::server {

IdleMemoryTrimmer::IdleMemoryTrimmer(double idle_s, std::function<bool()> idle)
    : idle_s_(idle_s), idle_(std::move(idle)) {
  if (idle_s_ > 0) thread_ = std::thread([this] { Run(); });
}

IdleMemoryTrimmer::~IdleMemoryTrimmer() { Shutdown(); }

void IdleMemoryTrimmer::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void IdleMemoryTrimmer::Run() {
  using Clock = std::chrono::steady_clock;
  // Look a few times per idle period, at most every second.
  const auto step = std::chrono::duration<double>(std::min(1.0, idle_s_ / 4));
  auto idle_since = Clock::now();
  bool trimmed = true;  // nothing to give back before the first session
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, step, [this] { return stop_; })) {
    const auto now = Clock::now();
    if (!idle_()) {
      idle_since = now;
      trimmed = false;
      continue;
    }
    if (trimmed || std::chrono::duration<double>(now - idle_since).count() < idle_s_) continue;
    lock.unlock();
    const auto t0 = Clock::now();
    const int released = malloc_trim(0);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    lock.lock();
    trimmed = true;
    ++trims_;
    Logger("server")->debug("idle for {:.0f} s: heap trimmed ({}, {:.1f} ms)", idle_s_,
                            released ? "memory given back" : "nothing to give back", ms);
  }
}

}  // namespace roomcat::server
