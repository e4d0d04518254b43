#include "server/admission.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace roomcat::server {

SessionAdmission::SessionAdmission(int compute_threads) : threads_(std::max(1, compute_threads)) {}

Status SessionAdmission::Admit(double remaining_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_ == 0 && std::isfinite(remaining_s) && admitted_ >= 2 * threads_) {
    // No session has been answered yet, so there is no estimate: a burst of
    // sessions with deadlines is let in two per compute thread until one is.
    return ResourceExhaustedError(
        "roomcatd is at capacity: " + std::to_string(admitted_) +
        " sessions are being answered and none has finished yet to estimate how long one takes: "
        "retry in a few seconds");
  }
  if (samples_ > 0 && std::isfinite(remaining_s)) {
    const double finish_s = (admitted_ + 1) * mean_s_ / threads_;
    if (finish_s > remaining_s) {
      // When enough of the admitted sessions will have finished for this one
      // to fit: the excess work, shared by the threads.
      const double retry_s = std::max(1.0, finish_s - remaining_s);
      char message[320];
      std::snprintf(message, sizeof message,
                    "roomcatd is at capacity: %d sessions are being answered (about %.1f s of "
                    "compute each on %d threads), so this one would end in about %.0f s, after "
                    "its deadline in %.0f s: retry in %.0f s",
                    admitted_, mean_s_, threads_, finish_s, std::max(0.0, remaining_s), retry_s);
      return ResourceExhaustedError(message);
    }
  }
  ++admitted_;
  return Status::Ok();
}

void SessionAdmission::Done(bool answered, double compute_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  admitted_ = std::max(0, admitted_ - 1);
  if (!answered || !(compute_s >= 0) || !std::isfinite(compute_s)) return;
  mean_s_ = samples_ == 0 ? compute_s : 0.8 * mean_s_ + 0.2 * compute_s;
  ++samples_;
}

int SessionAdmission::admitted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return admitted_;
}

double SessionAdmission::mean_session_compute_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return mean_s_;
}

}  // namespace roomcat::server
