#ifndef ROOMCAT_SERVER_MEMORY_TRIMMER_H_
#define ROOMCAT_SERVER_MEMORY_TRIMMER_H_

// Gives the heap memory a burst of sessions freed back to the OS once the
// server has been idle for a while (issue 24: after an overload, RSS stayed
// 30 % above its pre-load value, because glibc keeps freed pages in its
// per-thread arenas). One malloc_trim per idle period: the trim walks every
// arena, so it runs only when nothing is being computed for a client.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace roomcat::server {

class IdleMemoryTrimmer {
 public:
  // `idle` says whether the server is idle now (no open session); after
  // `idle_s` seconds of continuous idleness the heap is trimmed once, and
  // again only after the server was busy in between. idle_s <= 0: never.
  IdleMemoryTrimmer(double idle_s, std::function<bool()> idle);
  ~IdleMemoryTrimmer();
  IdleMemoryTrimmer(const IdleMemoryTrimmer&) = delete;
  IdleMemoryTrimmer& operator=(const IdleMemoryTrimmer&) = delete;

  // Stops the thread; idempotent.
  void Shutdown();
  // Trims done so far (tests).
  int trims() const { return trims_.load(); }

 private:
  void Run();

  const double idle_s_;
  const std::function<bool()> idle_;
  std::atomic<int> trims_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;  // guarded by mutex_
  std::thread thread_;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_MEMORY_TRIMMER_H_
