#ifndef ROOMCAT_SERVER_FAIR_QUEUE_H_
#define ROOMCAT_SERVER_FAIR_QUEUE_H_

// Fair share of the compute threads across robots (issue 24): sessions'
// tasks wait in one queue per robot, and each free thread takes the next
// task of the next robot in turn, so a robot that sends a burst of 49 images
// does not make every other robot wait behind it. The thread pool's own
// queue still bounds what is waiting (RESOURCE_EXHAUSTED when full): every
// task queued here holds one slot of it.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "core/common/status.h"
#include "core/common/thread_pool.h"

namespace roomcat::server {

class FairQueue {
 public:
  explicit FairQueue(ThreadPool* pool) : pool_(pool) {}

  // Queues `task` for `robot`; the pool's RESOURCE_EXHAUSTED (nothing is
  // queued then) when its queue is full.
  Status Submit(const std::string& robot, std::function<void()> task);

  int queued() const;

 private:
  struct Entry {
    uint64_t id;
    std::function<void()> task;
  };
  void RunOne();

  ThreadPool* const pool_;
  mutable std::mutex mutex_;
  std::map<std::string, std::deque<Entry>> queues_;  // robots with queued tasks
  std::deque<std::string> turn_;                     // those robots, in turn order
  uint64_t next_id_ = 0;
  int queued_ = 0;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_FAIR_QUEUE_H_
