#ifndef ROOMCAT_CLIENT_LOAD_COMMAND_H_
#define ROOMCAT_CLIENT_LOAD_COMMAND_H_

// `roomcat load`: a bounded load generator for roomcatd. C workers stream
// rooms through concurrent Session calls until N sessions are done or S
// seconds have passed, then print throughput, latency percentiles and the
// errors by gRPC status. Loopback addresses only unless --allow-remote: a
// load test is not something to point at someone else's server by accident.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "client/roomcat_client.h"
#include "core/common/status.h"
#include "roomcat/v1/session.pb.h"

namespace roomcat::client {

enum class LoadPace {
  kBurst,     // every message as fast as the socket allows (the default)
  kRealtime,  // scans/odometry at their stamps, an image every image_every_s
};

struct LoadOptions {
  int sessions = 100;        // stop after this many sessions (1..kMaxLoadSessions)
  int concurrency = 4;       // concurrent Session streams (1..kMaxLoadConcurrency)
  double duration_s = 60.0;  // stop starting sessions after this long (0 < S <= 3600)
  bool allow_remote = false;  // permit a non-loopback --server
  LoadPace pace = LoadPace::kBurst;
  double image_every_s = 3.0;  // realtime: one image every S seconds (> 0)
  double answer_within_s = 2.0;  // realtime: a session passes if end→answer <= this

  Status Validate() const;
};

inline constexpr int kMaxLoadSessions = 1'000'000;
inline constexpr int kMaxLoadConcurrency = 1024;
inline constexpr double kMaxLoadDurationS = 3600.0;

// Options of the generated rooms (used when no --dataset is given): a
// rectangular room of random size toured on a circle, URG-04LX-like scans.
struct GeneratedRoomOptions {
  int scans = 225;            // scans per session (one short tour, paper §7.1.5)
  int beams = 682;            // beams per scan (URG-04LX)
  double fov_rad = 4.18879;   // 240 degrees
  double range_max_m = 5.6;   // URG-04LX
  double min_side_m = 2.5;    // room sides drawn uniformly in [min, max]
  double max_side_m = 6.0;
  double scan_period_s = 0.1;  // 10 Hz

  Status Validate() const;
};

// A laser-only session of a generated room; deterministic in `seed`.
v1::RecordedSession GenerateLoadRoom(const GeneratedRoomOptions& options, uint64_t seed);

// True for 127.0.0.0/8, ::1, localhost and unix: targets, with or without a
// gRPC scheme ("dns:///", "ipv4:", "ipv6:").
bool IsLoopbackAddress(std::string_view address);

// The q-quantile (0..1) of `sorted` by the nearest-rank rule; 0 when empty.
double Quantile(const std::vector<double>& sorted, double q);

struct LoadReport {
  int started = 0;
  int ok = 0;
  double wall_s = 0;
  std::vector<double> ok_latency_s;                  // sorted
  std::map<StatusCode, int> errors;                  // by status
  std::map<StatusCode, std::string> first_message;   // one example per status
  int64_t messages_sent = 0;                         // by OK sessions
  // Realtime pace only: per OK session, `end` → final answer (client side,
  // sorted), the server's own latency_ms / 1000 (sorted), and how many
  // answered within LoadOptions::answer_within_s.
  std::vector<double> end_to_answer_s;
  std::vector<double> server_latency_s;
  int within_target = 0;
  double max_send_lag_s = 0;   // the client's worst lateness against the schedule
  double max_visit_s = 0;      // the longest schedule (start → end)
};

// "1,2,4,8" → {1, 2, 4, 8}; false on anything else.
bool ParseConcurrencyList(const std::string& text, std::vector<int>* out);

// utime + stime of a process from /proc/PID/stat, in seconds; < 0 when
// unreadable.
double ProcessCpuSeconds(int pid);

// Runs the load against `client` with the given rooms (cycled). Every
// session carries the client's per-call deadline.
LoadReport RunLoad(RoomcatClient& client, const std::vector<v1::RecordedSession>& rooms,
                   const LoadOptions& options);

// Prints a report the way `roomcat load` does.
void PrintLoadReport(const LoadReport& report, const LoadOptions& options, std::ostream& out);

// roomcat load [--sessions N] [--concurrency C] [--duration S] [--allow-remote]
//              [--dataset DIR [--max-rooms R] [--max-images M]] [--scans K]
int RunLoadCommand(const ClientOptions& options, const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_LOAD_COMMAND_H_
