#ifndef ROOMCAT_CORE_COMMON_CLOCK_H_
#define ROOMCAT_CORE_COMMON_CLOCK_H_

// Wall-clock stamps for stored records (dictionary versions, training
// sessions, forwarding marks): milliseconds since the Unix epoch.

#include <chrono>
#include <cstdint>

namespace roomcat {

inline int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace roomcat

#endif  // ROOMCAT_CORE_COMMON_CLOCK_H_
