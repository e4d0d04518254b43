#include "server/fair_queue.h"

#include <algorithm>

namespace roomcat::server {

Status FairQueue::Submit(const std::string& robot, std::function<void()> task) {
  uint64_t id = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = next_id_++;
    auto& q = queues_[robot];
    if (q.empty()) turn_.push_back(robot);
    q.push_back({id, std::move(task)});
    ++queued_;
  }
  // One pool task per queued entry: whichever thread runs it takes the next
  // robot's turn, not necessarily this entry.
  const Status s = pool_->TrySubmit([this] { RunOne(); });
  if (!s.ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = queues_.find(robot);
    if (it != queues_.end()) {
      auto& q = it->second;
      q.erase(std::remove_if(q.begin(), q.end(), [id](const Entry& e) { return e.id == id; }),
              q.end());
      --queued_;
      if (q.empty()) {
        queues_.erase(it);
        turn_.erase(std::remove(turn_.begin(), turn_.end(), robot), turn_.end());
      }
    }
  }
  return s;
}

void FairQueue::RunOne() {
  std::function<void()> task;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (turn_.empty()) return;  // cannot happen: one pool task per entry
    const std::string robot = turn_.front();
    turn_.pop_front();
    auto it = queues_.find(robot);
    task = std::move(it->second.front().task);
    it->second.pop_front();
    --queued_;
    if (it->second.empty()) {
      queues_.erase(it);
    } else {
      turn_.push_back(robot);  // its next task waits for the others' turns
    }
  }
  task();
}

int FairQueue::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queued_;
}

}  // namespace roomcat::server
