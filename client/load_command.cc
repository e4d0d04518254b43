#include "client/load_command.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "client/parse_number.h"
#include "client/server_commands.h"
#if ROOMCAT_LOAD_DATASET
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#endif

namespace roomcat::client {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kUsage[] =
    "usage: roomcat [--server ADDR] [--deadline S] load [--sessions N] [--concurrency C[,C2...]]\n"
    "           [--duration S] [--allow-remote] [--scans K]\n"
    "           [--dataset DIR [--room ID] [--max-rooms R] [--max-images M]]\n"
    "           [--pace burst|realtime] [--image-every S] [--answer-within S]\n"
    "           [--server-pid PID]\n"
    "  Streams rooms through C concurrent Session calls until N sessions are done\n"
    "  or S seconds have passed (defaults: N=100, C=4, S=60); prints throughput,\n"
    "  latency percentiles of the OK sessions and the errors by gRPC status.\n"
    "  Without --dataset it sends generated laser-only rooms of K scans (225);\n"
    "  --room ID sends only that dataset room. Every session carries --deadline\n"
    "  (none by default); goodput counts the sessions answered within it.\n"
    "  Refuses a non-loopback --server unless --allow-remote.\n"
    "  --pace realtime: each session is a robot in real time (scans and odometry at\n"
    "  their stamps after the start, image k at k * --image-every S (3), then end)\n"
    "  and reports end -> final answer p50/p95/max and, per session, pass/fail of\n"
    "  'answered within --answer-within S (2) of end'; every robot streams under its\n"
    "  own robot id (ROBOT-rW). N defaults to C there (one visit per robot), S to\n"
    "  3600.\n"
    "  --concurrency 1,2,4,8 runs one step per value and prints the most robots\n"
    "  whose every answer came within the bound. --server-pid PID (a local\n"
    "  roomcatd) adds the server's CPU seconds per room from /proc/PID/stat.\n";

void SetStamp(double t, v1::Header* header) {
  const double sec = std::floor(t);
  header->mutable_stamp()->set_sec(static_cast<int64_t>(sec));
  header->mutable_stamp()->set_nanosec(static_cast<uint32_t>((t - sec) * 1e9));
}

// Distance from (x, y) along (dx, dy) to the inside of the box
// [-w/2, w/2] x [-h/2, h/2]; the point is inside.
double RayToBox(double x, double y, double dx, double dy, double w, double h) {
  double t = std::numeric_limits<double>::infinity();
  if (dx > 0) t = std::min(t, (w / 2 - x) / dx);
  if (dx < 0) t = std::min(t, (-w / 2 - x) / dx);
  if (dy > 0) t = std::min(t, (h / 2 - y) / dy);
  if (dy < 0) t = std::min(t, (-h / 2 - y) / dy);
  return t;
}

std::string_view CodeName(StatusCode code) { return StatusCodeName(code); }

}  // namespace

Status LoadOptions::Validate() const {
  if (sessions < 1 || sessions > kMaxLoadSessions) {
    return InvalidArgumentError("--sessions must be in [1, " + std::to_string(kMaxLoadSessions) +
                                "], got " + std::to_string(sessions));
  }
  if (concurrency < 1 || concurrency > kMaxLoadConcurrency) {
    return InvalidArgumentError("--concurrency must be in [1, " +
                                std::to_string(kMaxLoadConcurrency) + "], got " +
                                std::to_string(concurrency));
  }
  if (!(duration_s > 0) || duration_s > kMaxLoadDurationS) {
    return InvalidArgumentError("--duration must be in (0, 3600] seconds");
  }
  return Status::Ok();
}

Status GeneratedRoomOptions::Validate() const {
  if (scans < 1 || scans > 100000) return InvalidArgumentError("--scans must be in [1, 100000]");
  if (beams < 2) return InvalidArgumentError("beams must be >= 2");
  if (!(fov_rad > 0) || fov_rad > 2 * std::numbers::pi) {
    return InvalidArgumentError("fov_rad must be in (0, 2*pi]");
  }
  if (!(range_max_m > 0)) return InvalidArgumentError("range_max_m must be > 0");
  if (!(min_side_m > 0) || !(max_side_m >= min_side_m)) {
    return InvalidArgumentError("room sides need 0 < min_side_m <= max_side_m");
  }
  if (!(scan_period_s > 0)) return InvalidArgumentError("scan_period_s must be > 0");
  return Status::Ok();
}

v1::RecordedSession GenerateLoadRoom(const GeneratedRoomOptions& o, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> side(o.min_side_m, o.max_side_m);
  const double w = side(rng), h = side(rng);
  const double radius = 0.25 * std::min(w, h);
  v1::RecordedSession s;
  s.mutable_start()->set_robot_id("load");
  s.mutable_start()->set_session_id("load-" + std::to_string(seed));
  const double inc = o.fov_rad / (o.beams - 1);
  for (int k = 0; k < o.scans; ++k) {
    // One loop around the room's centre, facing along the path.
    const double theta = 2 * std::numbers::pi * k / o.scans;
    const double x = radius * std::cos(theta), y = radius * std::sin(theta);
    const double yaw = theta + std::numbers::pi / 2;
    const double t = k * o.scan_period_s;
    v1::Odometry* odom = s.add_odometry();
    SetStamp(t, odom->mutable_header());
    odom->mutable_pose()->set_x(x);
    odom->mutable_pose()->set_y(y);
    odom->mutable_pose()->set_yaw(yaw);
    v1::LaserScan* scan = s.add_scans();
    SetStamp(t, scan->mutable_header());
    scan->mutable_header()->set_frame_id("laser");
    scan->set_angle_min(static_cast<float>(-o.fov_rad / 2));
    scan->set_angle_max(static_cast<float>(-o.fov_rad / 2 + inc * (o.beams - 1)));
    scan->set_angle_increment(static_cast<float>(inc));
    scan->set_scan_time(static_cast<float>(o.scan_period_s));
    scan->set_range_min(0.02f);
    scan->set_range_max(static_cast<float>(o.range_max_m));
    for (int b = 0; b < o.beams; ++b) {
      const double a = yaw - o.fov_rad / 2 + b * inc;
      const double r = RayToBox(x, y, std::cos(a), std::sin(a), w, h);
      scan->add_ranges(r <= o.range_max_m ? static_cast<float>(r)
                                          : std::numeric_limits<float>::infinity());
    }
  }
  return s;
}

bool IsLoopbackAddress(std::string_view address) {
  if (address.starts_with("unix:") || address.starts_with("unix-abstract:")) return true;
  for (std::string_view scheme : {"dns:///", "ipv4:", "ipv6:"}) {
    if (address.starts_with(scheme)) {
      address.remove_prefix(scheme.size());
      break;
    }
  }
  std::string_view host = address;
  if (host.starts_with("[")) {  // [v6]:port
    const auto close = host.find(']');
    if (close == std::string_view::npos) return false;
    host = host.substr(1, close - 1);
  } else if (host.find(':') != host.rfind(':')) {
    // A bare IPv6 address with no port (ipv6:::1) has several colons.
  } else if (const auto colon = host.rfind(':'); colon != std::string_view::npos) {
    host = host.substr(0, colon);
  }
  if (host == "localhost" || host == "::1" || host == "0:0:0:0:0:0:0:1") return true;
  // 127.0.0.0/8: four dotted decimal octets, the first 127.
  int octets = 0;
  int first = -1;
  std::size_t pos = 0;
  while (pos <= host.size()) {
    const std::size_t dot = std::min(host.find('.', pos), host.size());
    const std::string_view part = host.substr(pos, dot - pos);
    int value = -1;
    auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || p != part.data() + part.size() || value > 255) {
      return false;
    }
    if (octets == 0) first = value;
    ++octets;
    pos = dot + 1;
  }
  return octets == 4 && first == 127;
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double rank = std::ceil(q * static_cast<double>(sorted.size()));
  const std::size_t i = static_cast<std::size_t>(std::clamp(rank, 1.0, double(sorted.size()))) - 1;
  return sorted[i];
}

LoadReport RunLoad(RoomcatClient& client, const std::vector<v1::RecordedSession>& rooms,
                   const LoadOptions& options) {
  LoadReport report;
  if (rooms.empty()) return report;
  const bool realtime = options.pace == LoadPace::kRealtime;
  std::vector<SessionSchedule> schedules;
  if (realtime) {
    for (const auto& room : rooms) schedules.push_back(RealtimeSchedule(room, options.image_every_s));
    for (const auto& s : schedules) {
      if (!s.due_s.empty()) report.max_visit_s = std::max(report.max_visit_s, s.due_s.back());
    }
  }
  std::atomic<int> next{0};
  std::mutex mutex;  // guards report
  const auto start = Clock::now();
  const auto stop_at = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options.duration_s));
  auto worker = [&](int w) {
    for (;;) {
      if (Clock::now() >= stop_at) return;
      const int i = next.fetch_add(1);
      if (i >= options.sessions) return;
      const std::size_t r = static_cast<std::size_t>(i) % rooms.size();
      const v1::RecordedSession& room = rooms[r];
      int sent = 0;
      const auto t0 = Clock::now();
      Result<v1::Categorization> answer = v1::Categorization();
      std::optional<ScheduledAnswer> paced;
      if (realtime) {
        SessionSchedule schedule = schedules[r];
        auto* st = schedule.messages.front().mutable_start();
        st->set_robot_id(st->robot_id() + "-r" + std::to_string(w));
        if (!st->session_id().empty()) st->set_session_id(st->session_id() + "-" + std::to_string(i));
        Result<ScheduledAnswer> a = client.StreamScheduled(schedule);
        if (a.ok()) {
          paced = std::move(*a);
          answer = paced->final;
          sent = static_cast<int>(schedule.messages.size());
        } else {
          answer = a.status();
        }
      } else {
        answer = client.StreamSession(room, nullptr, [&sent](int done, int) { sent = done; });
      }
      const double latency = std::chrono::duration<double>(Clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(mutex);
      ++report.started;
      if (answer.ok()) {
        ++report.ok;
        report.ok_latency_s.push_back(latency);
        report.messages_sent += sent;
        if (paced) {
          const bool pass = paced->end_to_answer_s <= options.answer_within_s;
          report.within_target += pass ? 1 : 0;
          report.end_to_answer_s.push_back(paced->end_to_answer_s);
          report.server_latency_s.push_back(paced->final.latency_ms() / 1000.0);
          report.max_send_lag_s = std::max(report.max_send_lag_s, paced->max_send_lag_s);
          // Progress: one line per session as it ends.
          std::cerr << std::fixed << std::setprecision(3) << "  session " << report.started
                    << " (robot " << w << ", " << room.start().session_id() << "): end->answer "
                    << paced->end_to_answer_s << " s (server " << paced->final.latency_ms() / 1000.0
                    << " s), " << paced->final.lmvgs() << " LMVGs, " << paced->final.images()
                    << " images, " << paced->progress_updates << " progressive, "
                    << (pass ? "PASS" : "FAIL") << "\n";
        }
      } else {
        const StatusCode code = answer.status().code();
        ++report.errors[code];
        report.first_message.emplace(code, answer.status().message());
        if (realtime) {
          std::cerr << "  session " << report.started << " (robot " << w << "): "
                    << answer.status().ToString() << " FAIL\n";
        }
      }
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(options.concurrency));
  for (int t = 0; t < options.concurrency; ++t) threads.emplace_back(worker, t);
  for (auto& t : threads) t.join();
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::sort(report.ok_latency_s.begin(), report.ok_latency_s.end());
  std::sort(report.end_to_answer_s.begin(), report.end_to_answer_s.end());
  std::sort(report.server_latency_s.begin(), report.server_latency_s.end());
  return report;
}

bool ParseConcurrencyList(const std::string& text, std::vector<int>* out) {
  out->clear();
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    int value = 0;
    if (!ParseNumber(text.substr(pos, comma - pos), &value)) return false;
    out->push_back(value);
    pos = comma + 1;
  }
  return !out->empty();
}

double ProcessCpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return -1;
  // Fields after the parenthesised command name (which may hold spaces):
  // state is field 3, utime 14, stime 15.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(stat.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int f = 3; f <= 15 && rest >> field; ++f) {
    if (f == 14) utime = std::stoull(field);
    if (f == 15) stime = std::stoull(field);
  }
  const long ticks = sysconf(_SC_CLK_TCK);
  return ticks > 0 ? static_cast<double>(utime + stime) / static_cast<double>(ticks) : -1;
}

namespace {
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? "?" : a + " " + b + " " + c;
}
}  // namespace

void PrintLoadReport(const LoadReport& r, const LoadOptions& options, std::ostream& out) {
  out << std::fixed << std::setprecision(3);
  out << "sessions     " << r.started << " started, " << r.ok << " ok, " << (r.started - r.ok)
      << " failed (concurrency " << options.concurrency << ", limit " << options.sessions
      << " sessions / " << options.duration_s << " s)\n";
  out << "wall time    " << r.wall_s << " s\n";
  const double wall = r.wall_s > 0 ? r.wall_s : 1.0;
  out << "throughput   " << r.ok / wall << " ok sessions/s, " << r.ok * 60.0 / wall
      << " per minute, " << static_cast<double>(r.messages_sent) / wall << " messages/s\n";
  // A session that ends OK was answered within its deadline (an expired one
  // ends DEADLINE_EXCEEDED), so goodput is the OK rate; refused sessions
  // (RESOURCE_EXHAUSTED at admission) cost the server almost nothing.
  out << "goodput      " << r.ok * 60.0 / wall
      << " sessions answered within their deadline per minute ("
      << (r.started > 0 ? 100.0 * r.ok / r.started : 0.0) << " % of those started)\n";
  if (!r.ok_latency_s.empty()) {
    out << "latency (ok) p50 " << Quantile(r.ok_latency_s, 0.50) << " s, p95 "
        << Quantile(r.ok_latency_s, 0.95) << " s, p99 " << Quantile(r.ok_latency_s, 0.99)
        << " s, max " << r.ok_latency_s.back() << " s\n";
  }
  if (options.pace == LoadPace::kRealtime && !r.end_to_answer_s.empty()) {
    out << "end->answer  p50 " << Quantile(r.end_to_answer_s, 0.50) << " s, p95 "
        << Quantile(r.end_to_answer_s, 0.95) << " s, max " << r.end_to_answer_s.back()
        << " s (client: end sent -> final read; server's own p50 "
        << Quantile(r.server_latency_s, 0.50) << " s, max " << r.server_latency_s.back() << " s)\n";
  }
  if (options.pace == LoadPace::kRealtime) {
    out << "within " << options.answer_within_s << " s " << r.within_target << " of "
        << r.started << " sessions answered within " << options.answer_within_s
        << " s of end (failed sessions count as misses); visit up to " << r.max_visit_s
        << " s, client behind schedule by at most " << r.max_send_lag_s << " s\n";
  }
  if (r.errors.empty()) {
    out << "errors       none\n";
  } else {
    for (const auto& [code, n] : r.errors) {
      out << "errors       " << CodeName(code) << " x" << n << ": " << r.first_message.at(code)
          << "\n";
    }
  }
}

int RunLoadCommand(const ClientOptions& client_options, const std::vector<std::string>& args) {
  LoadOptions options;
  GeneratedRoomOptions generated;
  std::string dataset_dir, only_room;
  int max_rooms = 12;
  int max_images = 4;
  std::vector<int> steps;  // --concurrency C or C1,C2,...
  bool sessions_given = false, duration_given = false;
  int server_pid = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](auto* out) {
      return i + 1 < args.size() && ParseNumber(args[++i], out);
    };
    bool good = true;
    if (a == "--sessions") {
      good = value(&options.sessions);
      sessions_given = true;
    } else if (a == "--concurrency" && i + 1 < args.size()) {
      good = ParseConcurrencyList(args[++i], &steps);
    } else if (a == "--pace" && i + 1 < args.size()) {
      const std::string& p = args[++i];
      good = p == "burst" || p == "realtime";
      options.pace = p == "realtime" ? LoadPace::kRealtime : LoadPace::kBurst;
    } else if (a == "--image-every") {
      good = value(&options.image_every_s) && options.image_every_s > 0 &&
             options.image_every_s <= 3600;
    } else if (a == "--answer-within") {
      good = value(&options.answer_within_s) && options.answer_within_s > 0;
    } else if (a == "--server-pid") {
      good = value(&server_pid) && server_pid > 0;
    } else if (a == "--duration") {
      good = value(&options.duration_s);
      duration_given = true;
    } else if (a == "--scans") {
      good = value(&generated.scans);
    } else if (a == "--max-rooms") {
      good = value(&max_rooms) && max_rooms >= 1;
    } else if (a == "--max-images") {
      good = value(&max_images) && max_images >= 0;
    } else if (a == "--dataset" && i + 1 < args.size()) {
      dataset_dir = args[++i];
    } else if (a == "--room" && i + 1 < args.size()) {
      only_room = args[++i];
    } else if (a == "--allow-remote") {
      options.allow_remote = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return kExitOk;
    } else {
      good = false;
    }
    if (!good) {
      std::cerr << "roomcat load: bad argument '" << a << "'\n" << kUsage;
      return kExitUsage;
    }
  }
  if (steps.empty()) steps.push_back(options.concurrency);
  // A real-time visit lasts a minute or more: there --duration bounds only
  // what the user asks it to.
  if (!duration_given && options.pace == LoadPace::kRealtime) {
    options.duration_s = kMaxLoadDurationS;
  }
  if (steps.size() > 1 && options.pace != LoadPace::kRealtime) {
    std::cerr << "roomcat load: a list of concurrencies needs --pace realtime\n";
    return kExitUsage;
  }
  for (int c : steps) {
    LoadOptions step = options;
    step.concurrency = c;
    if (!sessions_given && options.pace == LoadPace::kRealtime) step.sessions = c;
    for (const Status& s : {step.Validate(), generated.Validate()}) {
      if (!s.ok()) {
        std::cerr << "roomcat load: " << s.message() << "\n";
        return kExitUsage;
      }
    }
  }
  if (!options.allow_remote && !IsLoopbackAddress(client_options.address)) {
    std::cerr << "roomcat load: refusing to load " << client_options.address
              << ", which is not a loopback address; pass --allow-remote if you mean it\n";
    return kExitUsage;
  }

  std::vector<v1::RecordedSession> rooms;
  if (!dataset_dir.empty()) {
#if ROOMCAT_LOAD_DATASET
    auto dataset = sim::LoadDataset(dataset_dir);
    if (!dataset.ok()) {
      std::cerr << "roomcat load: " << dataset.status().message() << "\n";
      return kExitFailed;
    }
    for (const auto& dir : dataset->room_dirs) {
      if (static_cast<int>(rooms.size()) >= max_rooms) break;
      if (!only_room.empty() && dir.filename().string() != only_room) continue;
      auto room = sim::LoadRoom(dir);
      if (!room.ok()) {
        std::cerr << "roomcat load: " << room.status().message() << "\n";
        return kExitFailed;
      }
      if (static_cast<int>(room->session.images.size()) > max_images) {
        room->session.images.resize(static_cast<std::size_t>(max_images));
      }
      rooms.push_back(sensor::ToProto(room->session));
      rooms.back().mutable_start()->clear_category();
    }
#else
    std::cerr << "roomcat load: this build has no dataset reader (core/sim); omit --dataset\n";
    return kExitUsage;
#endif
  } else {
    for (int r = 0; r < std::min(max_rooms, options.sessions); ++r) {
      rooms.push_back(GenerateLoadRoom(generated, static_cast<uint64_t>(r) + 1));
    }
  }
  if (rooms.empty()) {
    std::cerr << "roomcat load: no rooms to send\n";
    return kExitFailed;
  }

  // Every failed session counts, by its status: no silent retries.
  ClientOptions once = client_options;
  once.session_attempts = 1;
  auto client = RoomcatClient::Connect(once);
  if (!client.ok()) {
    std::cerr << "roomcat load: " << client.status().message() << "\n";
    return kExitUsage;
  }
  std::cout << "load         " << client_options.address << ": " << rooms.size() << " distinct "
            << (dataset_dir.empty() ? "generated" : "dataset") << " rooms, "
            << rooms.front().scans_size() << " scans / " << rooms.front().images_size()
            << " images in the first\n";
  struct StepRow {
    int concurrency, ok, started, within;
    double p50, p95, max, cpu_per_room;
    std::string load_before, load_after;
  };
  std::vector<StepRow> rows;
  bool any_ok = false;
  for (int c : steps) {
    LoadOptions step = options;
    step.concurrency = c;
    if (!sessions_given && options.pace == LoadPace::kRealtime) step.sessions = c;
    const std::string load_before = LoadAverage();
    if (options.pace == LoadPace::kRealtime) {
      std::cout << "step         " << c << (c == 1 ? " robot" : " robots") << " in real time, "
                << step.sessions << " sessions, image every " << options.image_every_s << " s, load average "
                << load_before << "\n" << std::flush;
    }
    const double cpu0 = server_pid > 0 ? ProcessCpuSeconds(server_pid) : -1;
    const LoadReport report = RunLoad(**client, rooms, step);
    const double cpu1 = server_pid > 0 ? ProcessCpuSeconds(server_pid) : -1;
    PrintLoadReport(report, step, std::cout);
    double cpu_per_room = -1;
    if (server_pid > 0) {
      if (cpu0 < 0 || cpu1 < 0) {
        std::cout << "server cpu   unreadable (/proc/" << server_pid << "/stat)\n";
      } else if (report.ok > 0) {
        cpu_per_room = (cpu1 - cpu0) / report.ok;
        std::cout << "server cpu   " << cpu1 - cpu0 << " s for " << report.ok
                  << " sessions = " << cpu_per_room
                  << " CPU s per room (utime+stime of pid " << server_pid
                  << " over the step, everything it did)\n";
      }
    }
    const std::string load_after = LoadAverage();
    std::cout << "load average " << load_before << " -> " << load_after << "\n" << std::flush;
    any_ok = any_ok || report.ok > 0;
    const auto& e = report.end_to_answer_s;
    rows.push_back({c, report.ok, report.started, report.within_target,
                    Quantile(e, 0.5), Quantile(e, 0.95), e.empty() ? 0.0 : e.back(), cpu_per_room,
                    load_before, load_after});
  }
  if (options.pace == LoadPace::kRealtime && rows.size() > 1) {
    std::cout << "\nrobots  ok/started  within  p50 s   p95 s   max s   cpu s/room  load before -> after\n";
    int best = 0;
    for (const StepRow& r : rows) {
      std::cout << std::setw(6) << r.concurrency << "  " << std::setw(4) << r.ok << "/"
                << std::setw(4) << r.started << "  " << std::setw(6) << r.within << "  "
                << std::setw(6) << r.p50 << "  " << std::setw(6) << r.p95 << "  " << std::setw(6)
                << r.max << "  " << std::setw(10) << r.cpu_per_room << "  " << r.load_before
                << " -> " << r.load_after << "\n";
      if (r.started > 0 && r.within == r.started) best = std::max(best, r.concurrency);
    }
    std::cout << "sustained    " << best << " robots in real time with every answer within "
              << options.answer_within_s << " s of end (0 = none of the steps)\n";
  }
  return any_ok ? kExitOk : kExitFailed;
}

}  // namespace roomcat::client
