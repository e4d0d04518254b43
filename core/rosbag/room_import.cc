#include "core/rosbag/room_import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/categories.h"
#include "core/rosbag/messages.h"

namespace roomcat::rosbag {
namespace {

namespace fs = std::filesystem;

constexpr double kNanos = 1e9;

std::string TopicList(const BagReader& bag) {
  std::string out;
  for (const auto& t : bag.topics()) {
    if (!out.empty()) out += ", ";
    out += t.name + " (" + t.type + ")";
  }
  return out.empty() ? "none" : out;
}

const BagTopic* FindTopic(const BagReader& bag, const std::string& name) {
  for (const auto& t : bag.topics()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

Status CheckType(const BagTopic& topic, std::initializer_list<MessageKind> kinds) {
  const MessageKind k = KindOfType(topic.type);
  if (std::find(kinds.begin(), kinds.end(), k) != kinds.end()) return Status::Ok();
  std::string expected;
  for (MessageKind e : kinds) expected += (expected.empty() ? "" : " or ") + KindName(e);
  return InvalidArgumentError("topic " + topic.name + " has type " + topic.type + ", expected " +
                              expected);
}

double StampOr(double header_stamp, int64_t time_ns) {
  return header_stamp > 0 ? header_stamp : static_cast<double>(time_ns) / kNanos;
}

Status MessageError(const Status& s, const BagMessage& m) {
  return s.WithContext("topic " + std::string(m.topic) + " message " + std::to_string(m.index));
}

// Non-returns become +inf; returns how many there were.
int64_t MarkNoReturns(sensor::LaserScan* scan) {
  int64_t n = 0;
  for (int i = 0; i < scan->size(); ++i) {
    if (!scan->IsReturn(i)) {
      scan->ranges[static_cast<size_t>(i)] = std::numeric_limits<float>::infinity();
      ++n;
    }
  }
  return n;
}

// The pose at `t`, interpolated between the records around it (clamped at
// the ends), as laser::OdometryAtScans interpolates.
sensor::Pose2D PoseAt(const std::vector<sensor::Odometry>& odom, double t, size_t* k) {
  while (*k + 1 < odom.size() && odom[*k + 1].stamp <= t) ++*k;
  if (t <= odom.front().stamp) return odom.front().pose;
  if (*k + 1 >= odom.size()) return odom[*k].pose;
  const auto& a = odom[*k];
  const auto& b = odom[*k + 1];
  const double span = b.stamp - a.stamp;
  const double w = span > 0 ? std::clamp((t - a.stamp) / span, 0.0, 1.0) : 0.0;
  return {a.pose.x + w * (b.pose.x - a.pose.x), a.pose.y + w * (b.pose.y - a.pose.y),
          sensor::NormalizeAngle(a.pose.yaw + w * sensor::NormalizeAngle(b.pose.yaw - a.pose.yaw))};
}

Result<std::string> EncodeRawAsPng(const sensor::Image& im) {
  RC_RETURN_IF_ERROR(sensor::ValidateImage(im));
  const int bpp = sensor::BytesPerPixel(im.encoding);
  const int type = bpp == 1 ? CV_8UC1 : bpp == 3 ? CV_8UC3 : CV_8UC4;
  const cv::Mat view(im.height, im.width, type, const_cast<char*>(im.data.data()),
                     static_cast<size_t>(im.step));
  cv::Mat bgr;
  if (im.encoding == "rgb8") {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  } else if (im.encoding == "rgba8") {
    cv::cvtColor(view, bgr, cv::COLOR_RGBA2BGR);
  } else if (im.encoding == "bgra8") {
    cv::cvtColor(view, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = view;
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) return InternalError("cannot encode the image as PNG");
  return std::string(png.begin(), png.end());
}

// base -> laser by chaining the transforms up from the laser's frame.
std::optional<sensor::Pose2D> LaserMount(const std::map<std::string, Transform>& tree,
                                         const std::string& laser_frame,
                                         const std::string& base_frame) {
  sensor::Pose2D pose;
  std::string f = laser_frame;
  for (size_t depth = 0; depth <= tree.size(); ++depth) {
    if (f == base_frame) return pose;
    const auto it = tree.find(f);
    if (it == tree.end()) return std::nullopt;
    pose = sensor::Compose(it->second.pose, pose);
    f = it->second.parent;
  }
  return std::nullopt;  // a cycle
}

struct OdometryChoice {
  std::string source;  // "topic", "tf", "none"
  std::string topic;
};

Result<OdometryChoice> ChooseOdometry(const BagReader& bag, const ImportOptions& o) {
  if (o.odom_topic == "none") return OdometryChoice{"none", ""};
  if (const BagTopic* t = FindTopic(bag, o.odom_topic)) {
    RC_RETURN_IF_ERROR(CheckType(*t, {MessageKind::kOdometry}));
    return OdometryChoice{"topic", o.odom_topic};
  }
  if (o.odom_topic_given) {
    return NotFoundError("the bag has no odometry topic " + o.odom_topic +
                         " (topics: " + TopicList(bag) + ")");
  }
  if (const BagTopic* t = FindTopic(bag, o.tf_topic)) {
    RC_RETURN_IF_ERROR(CheckType(*t, {MessageKind::kTf}));
    return OdometryChoice{"tf", o.tf_topic};
  }
  return OdometryChoice{"none", ""};
}

Result<std::string> ChooseImages(const BagReader& bag, const ImportOptions& o) {
  if (o.image_topic == "none") return std::string();
  if (!o.image_topic.empty()) {
    const BagTopic* t = FindTopic(bag, o.image_topic);
    if (!t) {
      return NotFoundError("the bag has no image topic " + o.image_topic +
                           " (topics: " + TopicList(bag) + ")");
    }
    RC_RETURN_IF_ERROR(CheckType(*t, {MessageKind::kImage, MessageKind::kCompressedImage}));
    return o.image_topic;
  }
  std::vector<std::string> found;
  for (const auto& t : bag.topics()) {
    const MessageKind k = KindOfType(t.type);
    if (k == MessageKind::kImage || k == MessageKind::kCompressedImage) found.push_back(t.name);
  }
  return found.size() == 1 ? found[0] : std::string();
}

}  // namespace

std::string RoomIdFromBag(const fs::path& bag) {
  fs::path p = bag;
  if (p.filename().empty()) p = p.parent_path();  // "dir/"
  std::string stem = p.extension() == ".bag" || p.extension() == ".db3" ? p.stem().string()
                                                                         : p.filename().string();
  std::string id;
  for (char c : stem) {
    const auto u = static_cast<unsigned char>(c);
    id.push_back(std::isalnum(u) || c == '_' || c == '-' ? static_cast<char>(std::tolower(u))
                                                          : '-');
  }
  return id.empty() ? "bag" : id;
}

Result<ImportedRoom> ImportRoom(BagReader& bag, const std::string& room_id,
                                const std::string& bag_name, const ImportOptions& o) {
  if (!o.label.empty()) {
    if (auto c = CategorySet::Default().Find(o.label); !c.ok()) {
      return InvalidArgumentError("--label " + o.label + ": " + c.status().message());
    }
  }
  const BagTopic* scan_topic = FindTopic(bag, o.scan_topic);
  if (!scan_topic) {
    return NotFoundError("the bag has no scan topic " + o.scan_topic + " (topics: " +
                         TopicList(bag) + ")");
  }
  RC_RETURN_IF_ERROR(CheckType(*scan_topic, {MessageKind::kLaserScan}));
  RC_ASSIGN_OR_RETURN(OdometryChoice odom, ChooseOdometry(bag, o));
  RC_ASSIGN_OR_RETURN(std::string image_topic, ChooseImages(bag, o));

  ImportedRoom room;
  std::vector<sensor::Odometry> odometry;
  std::vector<sensor::Image> images;
  const Dialect d = bag.dialect();
  std::set<std::string> wanted = {o.scan_topic};
  if (!odom.topic.empty()) wanted.insert(odom.topic);
  std::set<std::string> tf_topics;
  for (const std::string& t : {o.tf_topic, o.tf_static_topic}) {
    const BagTopic* bt = FindTopic(bag, t);
    if (bt && KindOfType(bt->type) == MessageKind::kTf) tf_topics.insert(t);
  }
  wanted.insert(tf_topics.begin(), tf_topics.end());
  // child frame -> (parent, pose): the first transform seen of each frame.
  std::map<std::string, Transform> tree;
  if (!image_topic.empty()) wanted.insert(image_topic);
  int64_t no_returns = 0, beams = 0;
  int fixed_scans = 0;
  RC_RETURN_IF_ERROR(bag.ForEach(wanted, [&](const BagMessage& m) -> Status {
    if (m.topic == o.scan_topic) {
      auto scan = DecodeLaserScan(m.data, d);
      if (!scan.ok()) return MessageError(scan.status(), m);
      scan->stamp = StampOr(scan->stamp, m.time_ns);
      const int expected = sensor::ExpectedBeamCount(*scan);
      if (scan->size() > 1 && expected > 0 && std::abs(expected - scan->size()) == 1) {
        if (fixed_scans++ == 0) room.recording.set_recorded_angle_max(scan->angle_max);
        const double span = static_cast<double>(scan->size() - 1) * scan->angle_increment;
        scan->angle_max = static_cast<float>(scan->angle_min + span);
      }
      if (Status s = sensor::ValidateLaserScan(*scan); !s.ok()) return MessageError(s, m);
      room.scans.push_back(std::move(*scan));
    } else if (m.topic == odom.topic && odom.source == "topic") {
      auto od = DecodeOdometry(m.data, d);
      if (!od.ok()) return MessageError(od.status(), m);
      od->stamp = StampOr(od->stamp, m.time_ns);
      odometry.push_back(*od);
    } else if (tf_topics.count(std::string(m.topic))) {
      auto tf = DecodeTf(m.data, d);
      if (!tf.ok()) return MessageError(tf.status(), m);
      for (const auto& t : *tf) {
        if (t.parent == o.odom_frame && t.child == o.base_frame) {
          if (m.topic == odom.topic) {
            odometry.push_back({StampOr(t.stamp, m.time_ns), t.pose, std::nullopt});
          }
        } else {
          tree.emplace(t.child, t);
        }
      }
    } else if (m.topic == image_topic) {
      const BagTopic* it = FindTopic(bag, image_topic);
      auto im = KindOfType(it->type) == MessageKind::kImage ? DecodeImage(m.data, d)
                                                            : DecodeCompressedImage(m.data, d);
      if (!im.ok()) return MessageError(im.status(), m);
      im->stamp = StampOr(im->stamp.value_or(0.0), m.time_ns);
      images.push_back(std::move(*im));
    }
    return Status::Ok();
  }));
  if (room.scans.empty()) return NotFoundError("topic " + o.scan_topic + " has no messages");
  auto by_stamp = [](const auto& a, const auto& b) { return a.stamp < b.stamp; };
  std::stable_sort(room.scans.begin(), room.scans.end(), by_stamp);
  std::stable_sort(odometry.begin(), odometry.end(), by_stamp);

  // The time range.
  const double t0 = room.scans.front().stamp;
  const double from = t0 + o.from_s.value_or(0.0);
  const double to = o.to_s ? t0 + *o.to_s : std::numeric_limits<double>::infinity();
  std::erase_if(room.scans, [&](const auto& s) { return s.stamp < from || s.stamp > to; });
  if (room.scans.empty()) {
    return InvalidArgumentError("no scan of " + o.scan_topic + " in the time range");
  }
  std::erase_if(images, [&](const auto& im) { return *im.stamp < from || *im.stamp > to; });
  for (auto& scan : room.scans) {
    beams += scan.size();
    no_returns += MarkNoReturns(&scan);
  }

  if (odom.source != "none" && odometry.empty()) {
    return NotFoundError(odom.source == "tf"
                             ? "topic " + odom.topic + " has no " + o.odom_frame + " -> " +
                                   o.base_frame + " transform"
                             : "topic " + odom.topic + " has no messages");
  }
  const std::optional<sensor::Pose2D> mount =
      LaserMount(tree, room.scans.front().frame_id, o.base_frame);
  size_t k = 0;
  for (const auto& s : room.scans) {
    sensor::Pose2D pose;
    if (!odometry.empty()) {
      pose = PoseAt(odometry, s.stamp, &k);
      if (mount) pose = sensor::Compose(pose, *mount);
    }
    room.odometry.push_back({s.stamp, pose, std::nullopt});
  }

  // Images: evenly spaced when there are more than max_images.
  auto& md = room.metadata;
  const size_t n_images = images.size();
  const size_t keep = std::min(n_images, static_cast<size_t>(std::max(o.max_images, 0)));
  for (size_t i = 0; i < keep; ++i) {
    const size_t at = (2 * i + 1) * n_images / (2 * keep);
    sensor::Image& im = images[at];
    std::string bytes = im.data;
    std::string ext = im.format == "png" ? "png" : "jpg";
    if (!im.is_encoded()) {
      auto png = EncodeRawAsPng(im);
      if (!png.ok()) return png.status().WithContext("topic " + image_topic + " image " +
                                                     std::to_string(at));
      bytes = std::move(*png);
      ext = "png";
    }
    char name[16];
    std::snprintf(name, sizeof name, "%03zu.%s", i, ext.c_str());
    md.add_images(name);
    md.add_image_sources("rosbag:" + image_topic);
    room.image_bytes.push_back(std::move(bytes));
  }

  md.set_room_id(room_id);
  md.set_category(o.label);
  // Rooms cut from one bag (time ranges) share its flat: they are correlated.
  md.set_flat_id(RoomIdFromBag(bag_name));
  md.set_source("rosbag:" + bag_name);
  md.set_scans(static_cast<int>(room.scans.size()));
  md.set_laser_file(sim::kLaserFile);
  md.set_ground_truth_file(sim::kGroundTruthFile);
  auto* tour = md.add_tours();
  tour->set_first_scan(0);
  tour->set_scans(md.scans());
  double length = 0, rotation = 0;
  for (size_t i = 1; i < room.odometry.size(); ++i) {
    const auto& a = room.odometry[i - 1].pose;
    const auto& b = room.odometry[i].pose;
    length += std::hypot(b.x - a.x, b.y - a.y);
    rotation += std::abs(sensor::NormalizeAngle(b.yaw - a.yaw));
  }
  tour->set_path_length_m(length);
  tour->set_rotation_rad(rotation);
  const double duration = room.scans.back().stamp - room.scans.front().stamp;
  if (duration > 0) tour->set_speed_mps(length / duration);

  auto& r = room.recording;
  r.set_bag(bag_name);
  r.set_bag_format(bag.format());
  r.set_scan_topic(o.scan_topic);
  r.set_scan_type(scan_topic->type);
  r.set_odometry_source(odom.source);
  r.set_odometry_topic(odom.source == "tf"
                           ? odom.topic + " " + o.odom_frame + "->" + o.base_frame
                           : odom.topic);
  r.set_odometry_messages(static_cast<int>(odometry.size()));
  r.set_laser_only(odom.source == "none");
  r.set_image_topic(image_topic);
  r.set_image_messages(static_cast<int>(n_images));
  r.set_start_stamp(room.scans.front().stamp);
  r.set_end_stamp(room.scans.back().stamp);
  const auto& first = room.scans.front();
  r.set_beams(first.size());
  r.set_angle_min(first.angle_min);
  r.set_angle_max(first.angle_max);
  r.set_angle_increment(first.angle_increment);
  r.set_range_min(first.range_min);
  r.set_range_max(first.range_max);
  r.set_beam_count_varies(std::any_of(room.scans.begin(), room.scans.end(),
                                      [&](const auto& s) { return s.size() != first.size(); }));
  r.set_no_return_beams(no_returns);
  r.set_total_beams(beams);
  r.set_angle_max_fixed_scans(fixed_scans);
  r.set_laser_frame(first.frame_id);
  if (mount && !odometry.empty()) {
    r.set_laser_mount_applied(true);
    r.set_laser_mount_x(mount->x);
    r.set_laser_mount_y(mount->y);
    r.set_laser_mount_yaw(mount->yaw);
  }
  return room;
}

Result<std::unique_ptr<DatasetWriter>> DatasetWriter::Begin(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec))) {
    return AlreadyExistsError(out.string() + " exists and is not an empty folder");
  }
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::random_device rd;
  for (int attempt = 0; attempt < 16; ++attempt) {
    const fs::path tmp =
        parent / ("." + out.filename().string() + ".importing-" + std::to_string(rd() % 1000000));
    if (fs::create_directory(tmp, ec)) {
      std::unique_ptr<DatasetWriter> w(new DatasetWriter(out, tmp));
      w->manifest_.set_format_version(1);
      w->manifest_.set_preset("rosbag");
      w->manifest_.set_source("rosbag");
      w->manifest_.set_images_source("none");
      return w;
    }
    if (ec) return InternalError(tmp.string() + ": cannot create: " + ec.message());
  }
  return InternalError("cannot create a temporary folder beside " + out.string());
}

DatasetWriter::~DatasetWriter() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

Status DatasetWriter::AddRoom(const ImportedRoom& room) {
  for (const auto& r : manifest_.rooms()) {
    if (r.room_id() == room.metadata.room_id()) {
      return AlreadyExistsError("two rooms named " + r.room_id() +
                                " (two bags with one name?)");
    }
  }
  const fs::path dir = tmp_ / sim::kRoomsDir / room.metadata.room_id();
  RC_RETURN_IF_ERROR(
      sim::WriteRoom(dir, room.metadata, room.scans, room.odometry, {}, room.image_bytes));
  RC_RETURN_IF_ERROR(sim::WriteTextProto(dir / kRecordingFile, room.recording));
  auto* e = manifest_.add_rooms();
  e->set_room_id(room.metadata.room_id());
  e->set_category(room.metadata.category());
  e->set_flat_id(room.metadata.flat_id());
  if (!room.image_bytes.empty()) manifest_.set_images_source("rosbag");
  return Status::Ok();
}

Status DatasetWriter::Commit() {
  std::map<std::string, int> counts;
  for (const auto& r : manifest_.rooms()) ++counts[r.category()];
  for (const auto& c : CategorySet::Default().categories()) {
    auto* cc = manifest_.add_category_counts();
    cc->set_category(c.name);
    cc->set_rooms(counts[c.name]);
  }
  RC_RETURN_IF_ERROR(sim::WriteTextProto(tmp_ / sim::kManifestFile, manifest_));
  std::error_code ec;
  if (fs::exists(out_, ec)) fs::remove(out_, ec);  // the empty folder Begin() accepted
  fs::rename(tmp_, out_, ec);
  if (ec) return InternalError("cannot rename " + tmp_.string() + " to " + out_.string() + ": " +
                               ec.message());
  committed_ = true;
  return Status::Ok();
}

Status ExportRoom(const sim::DatasetRoom& room, BagWriter& w, const ExportOptions& o) {
  const Dialect d = w.dialect();
  const auto& s = room.session;
  if (s.scans.empty()) return InvalidArgumentError(room.dir.string() + ": the room has no scans");
  auto ns = [](double t) { return StampToNanos(t); };
  RC_RETURN_IF_ERROR(w.AddTopic(o.scan_topic, TypeName(MessageKind::kLaserScan, d)));
  if (!s.odometry.empty()) {
    RC_RETURN_IF_ERROR(w.AddTopic(o.odom_topic, TypeName(MessageKind::kOdometry, d)));
  }
  if (!s.images.empty()) {
    RC_RETURN_IF_ERROR(w.AddTopic(o.image_topic, TypeName(MessageKind::kCompressedImage, d)));
  }
  // Merged in stamp order, odometry before a scan of the same stamp.
  size_t k = 0;
  for (const auto& scan : s.scans) {
    for (; k < s.odometry.size() && s.odometry[k].stamp <= scan.stamp; ++k) {
      RC_RETURN_IF_ERROR(w.Write(o.odom_topic, ns(s.odometry[k].stamp),
                                 EncodeOdometry(s.odometry[k], d, o.odom_frame, o.base_frame)));
    }
    RC_RETURN_IF_ERROR(
        w.Write(o.scan_topic, ns(scan.stamp), EncodeLaserScan(scan, d, o.laser_frame)));
  }
  for (; k < s.odometry.size(); ++k) {
    RC_RETURN_IF_ERROR(w.Write(o.odom_topic, ns(s.odometry[k].stamp),
                               EncodeOdometry(s.odometry[k], d, o.odom_frame, o.base_frame)));
  }
  const double t0 = s.scans.front().stamp, t1 = s.scans.back().stamp;
  for (size_t i = 0; i < s.images.size(); ++i) {
    const double t = s.images[i].stamp.value_or(
        t0 + (t1 - t0) * (static_cast<double>(i) + 0.5) / static_cast<double>(s.images.size()));
    RC_RETURN_IF_ERROR(w.Write(o.image_topic, ns(t),
                               EncodeCompressedImage(s.images[i], t, d, "camera")));
  }
  return Status::Ok();
}

}  // namespace roomcat::rosbag
