#ifndef ROOMCAT_SERVER_ADMISSION_H_
#define ROOMCAT_SERVER_ADMISSION_H_

// Admission of Session streams by the compute they will need (issue 24,
// docs/spec.md §12): under overload, a session that cannot be answered
// before its deadline is refused at once with RESOURCE_EXHAUSTED and a
// retry hint, instead of uploading everything and expiring in the queue,
// which used to take every other session down with it (goodput fell to 0).
//
// The estimate: every admitted session that has not finished is taken to
// need the mean compute of the sessions that finished lately (task seconds,
// an exponential average), shared by the compute threads; a new session
// would finish after (admitted + 1) · mean / threads. Until one session has
// been answered there is no estimate, and sessions with a deadline are let in
// two per compute thread. Sessions without a deadline are always admitted
// (and counted).

#include <chrono>
#include <mutex>

#include "core/common/status.h"

namespace roomcat::server {

class SessionAdmission {
 public:
  explicit SessionAdmission(int compute_threads);

  // OK (the session is counted in: call Done once when it ends), or
  // RESOURCE_EXHAUSTED naming the estimate, the deadline and when to retry.
  // `remaining_s`: time left before the call's deadline (infinity: none).
  Status Admit(double remaining_s);
  // An admitted session ended; `answered`: it got its final answer, and
  // `compute_s` is the task time it used (only answered sessions teach the
  // estimate).
  void Done(bool answered, double compute_s);

  int admitted() const;
  double mean_session_compute_s() const;  // 0 before the first answer

 private:
  const int threads_;
  mutable std::mutex mutex_;
  int admitted_ = 0;
  double mean_s_ = 0;
  int samples_ = 0;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_ADMISSION_H_
