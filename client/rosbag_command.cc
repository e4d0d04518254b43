#include "client/rosbag_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>
#include <set>

#include "client/parse_number.h"
#include "core/rosbag/ros1_bag.h"
#include "core/rosbag/room_import.h"
#include "core/sim/dataset.h"
#include "storage/rosbag2.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

constexpr char kImportUsage[] =
    "usage: roomcat dataset import-rosbag [--label CAT] [--from S] [--to S] BAG... --out DIR\n"
    "         [--scan-topic T] [--odom-topic T|none] [--tf-topic T] [--odom-frame F]\n"
    "         [--base-frame F] [--image-topic T|none] [--max-images N]\n"
    "  One room per BAG: a ROS 1 bag (format 2.0) or a rosbag2 sqlite3 bag (its folder\n"
    "  or .db3). --label, --from and --to (seconds from the bag's first scan; --to end)\n"
    "  apply to the bags after them, so one bag named twice gives two rooms (ids -2,\n"
    "  -3, ...); no --label = unknown category. Defaults: --scan-topic /scan,\n"
    "  --odom-topic /odom (when absent: the --odom-frame odom -> --base-frame base_link\n"
    "  transforms of --tf-topic /tf; when absent too: laser-only), images from the\n"
    "  bag's only image topic, at most --max-images 50.\n";

constexpr char kExportUsage[] =
    "usage: roomcat dataset export-rosbag ROOM_DIR|DATASET_DIR... --out BAG [--format ros2|ros1]\n"
    "  One room: BAG is the bag (ros2: a folder with metadata.yaml and a .db3; ros1: a\n"
    "  .bag file). Several rooms: BAG is a folder with one bag per room. Topics /scan\n"
    "  (sensor_msgs/LaserScan), /odom (nav_msgs/Odometry), /camera/image_raw/compressed.\n";

Result<std::unique_ptr<rosbag::BagReader>> OpenBag(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path.string() + ": no such file or folder");
  if (fs::is_regular_file(path, ec) && rosbag::LooksLikeRos1Bag(path)) {
    RC_ASSIGN_OR_RETURN(auto r, rosbag::Ros1BagReader::Open(path));
    return std::unique_ptr<rosbag::BagReader>(std::move(r));
  }
  if (storage::LooksLikeRosbag2(path)) {
    RC_ASSIGN_OR_RETURN(auto r, storage::Rosbag2Reader::Open(path));
    return std::unique_ptr<rosbag::BagReader>(std::move(r));
  }
  return InvalidArgumentError(path.string() +
                              ": neither a ROS 1 bag (#ROSBAG) nor a rosbag2 bag "
                              "(a folder with metadata.yaml, or a .db3)");
}

struct BagArg {
  fs::path path;
  std::string label;
  std::optional<double> from, to;
};

int Fail(const std::string& what, const Status& s) {
  std::fprintf(stderr, "roomcat dataset %s: %s\n", what.c_str(), s.ToString().c_str());
  return 1;
}

}  // namespace

int RunImportRosbag(const std::vector<std::string>& args) {
  rosbag::ImportOptions base;
  std::vector<BagArg> bags;
  fs::path out;
  std::string label;
  std::optional<double> from, to;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      bags.push_back({a, label, from, to});
      continue;
    }
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "roomcat dataset import-rosbag: %s needs a value\n%s", a.c_str(),
                   kImportUsage);
      return 2;
    }
    const std::string& v = args[++i];
    double x = 0;
    long long n = 0;
    if (a == "--out") {
      out = v;
    } else if (a == "--label") {
      label = v == "unknown" ? "" : v;
    } else if (a == "--to" && v == "end") {
      to.reset();
    } else if (a == "--from" || a == "--to") {
      if (!ParseNumber(v, &x) || x < 0) {
        std::fprintf(stderr, "roomcat dataset import-rosbag: %s must be seconds >= 0\n",
                     a.c_str());
        return 2;
      }
      (a == "--from" ? from : to) = x;
    } else if (a == "--scan-topic") {
      base.scan_topic = v;
    } else if (a == "--odom-topic") {
      base.odom_topic = v;
      base.odom_topic_given = true;
    } else if (a == "--tf-topic") {
      base.tf_topic = v;
    } else if (a == "--odom-frame") {
      base.odom_frame = v;
    } else if (a == "--base-frame") {
      base.base_frame = v;
    } else if (a == "--image-topic") {
      base.image_topic = v;
    } else if (a == "--max-images") {
      if (!ParseNumber(v, &n) || n < 0 || n > 100000) {
        std::fprintf(stderr, "roomcat dataset import-rosbag: --max-images must be 0..100000\n");
        return 2;
      }
      base.max_images = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "roomcat dataset import-rosbag: unknown option %s\n%s", a.c_str(),
                   kImportUsage);
      return 2;
    }
  }
  if (bags.empty() || out.empty()) {
    std::fprintf(stderr, "roomcat dataset import-rosbag: BAG... and --out are required\n%s",
                 kImportUsage);
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto writer = rosbag::DatasetWriter::Begin(out);
  if (!writer.ok()) return Fail("import-rosbag", writer.status());
  std::set<std::string> used_ids;
  for (const auto& b : bags) {
    const auto tb = std::chrono::steady_clock::now();
    rosbag::ImportOptions o = base;
    o.label = b.label;
    o.from_s = b.from;
    o.to_s = b.to;
    auto bag = OpenBag(b.path);
    if (!bag.ok()) return Fail("import-rosbag", bag.status());
    fs::path name = b.path.filename().empty() ? b.path.parent_path() : b.path;
    std::string room_id = rosbag::RoomIdFromBag(name);
    for (int n = 2; used_ids.count(room_id); ++n) {
      room_id = rosbag::RoomIdFromBag(name) + "-" + std::to_string(n);
    }
    used_ids.insert(room_id);
    auto room = rosbag::ImportRoom(**bag, room_id, name.filename().string(), o);
    if (!room.ok()) return Fail("import-rosbag", room.status().WithContext(b.path.string()));
    if (Status s = (*writer)->AddRoom(*room); !s.ok()) return Fail("import-rosbag", s);
    const auto& r = room->recording;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    std::printf("%s (%s) -> room %s: %d scans of %d beams (%lld of %lld beams no return), ",
                b.path.string().c_str(), r.bag_format().c_str(), room_id.c_str(),
                room->metadata.scans(), r.beams(), static_cast<long long>(r.no_return_beams()),
                static_cast<long long>(r.total_beams()));
    if (r.laser_only()) {
      std::printf("no odometry (laser-only: scan-to-map registration alone)");
    } else {
      std::printf("odometry from %s %s (%d records)", r.odometry_source().c_str(),
                  r.odometry_topic().c_str(), r.odometry_messages());
    }
    if (r.angle_max_fixed_scans() > 0) {
      std::printf(", angle_max %.6f -> %.6f in %d scans (one beam fewer than the angles gave)",
                  r.recorded_angle_max(), r.angle_max(), r.angle_max_fixed_scans());
    }
    std::printf(", %d images, label %s, %.2f s\n", room->metadata.images_size(),
                o.label.empty() ? "unknown" : o.label.c_str(), secs);
  }
  if (Status s = (*writer)->Commit(); !s.ok()) return Fail("import-rosbag", s);
  std::printf("wrote %s: %zu rooms in %.2f s\n", out.string().c_str(), bags.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

namespace {

Result<std::unique_ptr<rosbag::BagWriter>> CreateBag(const fs::path& path, const std::string& name,
                                                     bool ros1) {
  if (ros1) {
    RC_ASSIGN_OR_RETURN(auto w, rosbag::Ros1BagWriter::Create(path));
    return std::unique_ptr<rosbag::BagWriter>(std::move(w));
  }
  RC_ASSIGN_OR_RETURN(auto w, storage::Rosbag2Writer::Create(path, name));
  return std::unique_ptr<rosbag::BagWriter>(std::move(w));
}

Status ExportOne(const fs::path& room_dir, const fs::path& bag, const std::string& name,
                 bool ros1) {
  RC_ASSIGN_OR_RETURN(sim::DatasetRoom room, sim::LoadRoom(room_dir));
  RC_ASSIGN_OR_RETURN(auto w, CreateBag(bag, name, ros1));
  RC_RETURN_IF_ERROR(rosbag::ExportRoom(room, *w, {}));
  return w->Close();
}

}  // namespace

int RunExportRosbag(const std::vector<std::string>& args) {
  std::vector<fs::path> rooms;
  fs::path out;
  bool ros1 = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      // A dataset folder stands for its rooms.
      if (fs::exists(fs::path(a) / sim::kManifestFile)) {
        auto ds = sim::LoadDataset(a);
        if (!ds.ok()) return Fail("export-rosbag", ds.status());
        rooms.insert(rooms.end(), ds->room_dirs.begin(), ds->room_dirs.end());
      } else {
        rooms.emplace_back(a);
      }
      continue;
    }
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "roomcat dataset export-rosbag: %s needs a value\n%s", a.c_str(),
                   kExportUsage);
      return 2;
    }
    const std::string& v = args[++i];
    if (a == "--out") {
      out = v;
    } else if (a == "--format" && (v == "ros1" || v == "ros2")) {
      ros1 = v == "ros1";
    } else {
      std::fprintf(stderr, "roomcat dataset export-rosbag: bad option %s %s\n%s", a.c_str(),
                   v.c_str(), kExportUsage);
      return 2;
    }
  }
  if (rooms.empty() || out.empty()) {
    std::fprintf(stderr, "roomcat dataset export-rosbag: ROOM_DIR... and --out are required\n%s",
                 kExportUsage);
    return 2;
  }
  std::error_code ec;
  if (fs::exists(out, ec)) {
    return Fail("export-rosbag", AlreadyExistsError(out.string() + " exists"));
  }
  // Written beside, renamed at the end: `out` is whole or absent.
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path tmp = parent / ("." + out.filename().string() + ".exporting-" +
                                 std::to_string(std::random_device()() % 1000000));
  Status s;
  if (rooms.size() == 1) {
    s = ExportOne(rooms[0], tmp, out.filename().string(), ros1);
  } else if (fs::create_directory(tmp, ec)) {
    for (const auto& r : rooms) {
      const std::string id = r.filename().empty() ? r.parent_path().filename().string()
                                                  : r.filename().string();
      s = ExportOne(r, tmp / (ros1 ? id + ".bag" : id), id, ros1);
      if (!s.ok()) break;
    }
  } else {
    s = InternalError(tmp.string() + ": cannot create: " + ec.message());
  }
  if (s.ok()) {
    fs::rename(tmp, out, ec);
    if (ec) s = InternalError("cannot rename " + tmp.string() + " to " + out.string());
  }
  if (!s.ok()) {
    fs::remove_all(tmp, ec);
    return Fail("export-rosbag", s);
  }
  std::printf("wrote %s: %zu room%s as %s\n", out.string().c_str(), rooms.size(),
              rooms.size() == 1 ? "" : "s", ros1 ? "ROS 1 bag V2.0" : "rosbag2 sqlite3");
  return 0;
}

}  // namespace roomcat::client
