#ifndef ROOMCAT_CORE_ROSBAG_ROOM_IMPORT_H_
#define ROOMCAT_CORE_ROSBAG_ROOM_IMPORT_H_

// A bag as one room of the dataset format (core/sim/DATASET.md), and a room
// back as a bag. Scans keep their recorded geometry; beams that are no
// return as recorded (0 as the Neato driver writes them, NaN, inf, outside
// [range_min, range_max]) become +inf, the pipeline's "no return" (SPEC §2);
// a scan whose angles imply one beam more or less than it has (a 360-beam
// scan over [0, 2*pi]) gets the angle_max its ranges imply, noted in
// RoomRecording.angle_max_fixed_scans.
// Each scan gets the odometry pose at its stamp, interpolated as
// laser::OdometryAtScans does, composed with the laser's mounting when the
// bag's transforms give it (so the pose is the laser's); a bag without
// odometry gets (0, 0, 0) poses and RoomRecording.laser_only.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/rosbag/bag.h"
#include "core/sensor/sensor_types.h"
#include "core/sim/dataset.h"
#include "roomcat/v1/dataset.pb.h"
#include "roomcat/v1/recording.pb.h"

namespace roomcat::rosbag {

// DIR/rooms/<id>/recording.textproto (roomcat.v1.RoomRecording).
inline constexpr char kRecordingFile[] = "recording.textproto";

struct ImportOptions {
  std::string scan_topic = "/scan";
  // A nav_msgs/Odometry topic; "none" for no odometry. When the default is
  // absent from the bag, the odom -> base transforms of tf_topic are used,
  // and when those are absent too the bag is laser-only.
  std::string odom_topic = "/odom";
  bool odom_topic_given = false;  // an absent topic the user named is an error
  std::string tf_topic = "/tf";
  // The laser's mounting (base_frame -> the scans' frame_id) is looked up in
  // these transforms and tf_topic's; without one, poses are the base's.
  std::string tf_static_topic = "/tf_static";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  // Images: empty = the bag's only Image / CompressedImage topic, if it has
  // exactly one; "none" = no images.
  std::string image_topic;
  int max_images = 50;  // evenly spaced over the room when there are more
  std::string label;    // a category name, or empty (unknown)
  // Seconds from the first scan's stamp; the room is the scans in [from, to].
  std::optional<double> from_s;
  std::optional<double> to_s;
};

struct ImportedRoom {
  v1::RoomMetadata metadata;
  v1::RoomRecording recording;
  std::vector<sensor::LaserScan> scans;
  std::vector<sensor::Odometry> odometry;  // one per scan
  std::vector<std::string> image_bytes;    // encoded, named as metadata.images()
};

// Reads one room from `bag`. Errors name the topic (absent, wrong type, a
// message that does not decode, with its index and byte offset).
Result<ImportedRoom> ImportRoom(BagReader& bag, const std::string& room_id,
                                const std::string& bag_name, const ImportOptions& options);

// A room id from a bag's path: its file or folder name without extension,
// lower case, anything but [a-z0-9_-] replaced by '-'.
std::string RoomIdFromBag(const std::filesystem::path& bag);

// Writes a dataset into a temporary sibling of `out` and renames it to
// `out` on Commit(); a writer destroyed before Commit() removes it, so `out`
// never holds half a dataset. `out` must be absent or an empty folder.
class DatasetWriter {
 public:
  static Result<std::unique_ptr<DatasetWriter>> Begin(const std::filesystem::path& out);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  Status AddRoom(const ImportedRoom& room);
  Status Commit();

 private:
  DatasetWriter(std::filesystem::path out, std::filesystem::path tmp)
      : out_(std::move(out)), tmp_(std::move(tmp)) {}
  std::filesystem::path out_, tmp_;
  v1::DatasetManifest manifest_;
  bool committed_ = false;
};

struct ExportOptions {
  std::string scan_topic = "/scan";
  std::string odom_topic = "/odom";
  std::string image_topic = "/camera/image_raw/compressed";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string laser_frame = "laser";
};

// Writes a dataset room as a bag: a LaserScan per scan and an Odometry at
// every scan's stamp (the stored pose), then its images as CompressedImage
// spread evenly over the scans' time span; bag time = header stamp.
Status ExportRoom(const sim::DatasetRoom& room, BagWriter& writer, const ExportOptions& options);

}  // namespace roomcat::rosbag

#endif  // ROOMCAT_CORE_ROSBAG_ROOM_IMPORT_H_
