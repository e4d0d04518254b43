#include "client/load_command.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <mutex>
#include <numbers>
#include <random>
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
    "usage: roomcat [--server ADDR] [--deadline S] load [--sessions N] [--concurrency C]\n"
    "           [--duration S] [--allow-remote] [--scans K]\n"
    "           [--dataset DIR [--room ID] [--max-rooms R] [--max-images M]]\n"
    "  Streams rooms through C concurrent Session calls until N sessions are done\n"
    "  or S seconds have passed (defaults: N=100, C=4, S=60); prints throughput,\n"
    "  latency percentiles of the OK sessions and the errors by gRPC status.\n"
    "  Without --dataset it sends generated laser-only rooms of K scans (225);\n"
    "  --room ID sends only that dataset room. Every session carries --deadline\n"
    "  (none by default); goodput counts the sessions answered within it.\n"
    "  Refuses a non-loopback --server unless --allow-remote.\n";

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
  std::atomic<int> next{0};
  std::mutex mutex;  // guards report
  const auto start = Clock::now();
  const auto stop_at = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options.duration_s));
  auto worker = [&] {
    for (;;) {
      if (Clock::now() >= stop_at) return;
      const int i = next.fetch_add(1);
      if (i >= options.sessions) return;
      const v1::RecordedSession& room = rooms[static_cast<std::size_t>(i) % rooms.size()];
      int sent = 0;
      const auto t0 = Clock::now();
      Result<v1::Categorization> answer =
          client.StreamSession(room, nullptr, [&sent](int done, int) { sent = done; });
      const double latency = std::chrono::duration<double>(Clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(mutex);
      ++report.started;
      if (answer.ok()) {
        ++report.ok;
        report.ok_latency_s.push_back(latency);
        report.messages_sent += sent;
      } else {
        const StatusCode code = answer.status().code();
        ++report.errors[code];
        report.first_message.emplace(code, answer.status().message());
      }
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(options.concurrency));
  for (int t = 0; t < options.concurrency; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::sort(report.ok_latency_s.begin(), report.ok_latency_s.end());
  return report;
}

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
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](auto* out) {
      return i + 1 < args.size() && ParseNumber(args[++i], out);
    };
    bool good = true;
    if (a == "--sessions") {
      good = value(&options.sessions);
    } else if (a == "--concurrency") {
      good = value(&options.concurrency);
    } else if (a == "--duration") {
      good = value(&options.duration_s);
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
  for (const Status& s : {options.Validate(), generated.Validate()}) {
    if (!s.ok()) {
      std::cerr << "roomcat load: " << s.message() << "\n";
      return kExitUsage;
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
  const LoadReport report = RunLoad(**client, rooms, options);
  PrintLoadReport(report, options, std::cout);
  return report.ok > 0 ? kExitOk : kExitFailed;
}

}  // namespace roomcat::client
