#include "core/rosbag/messages.h"

#include <cmath>

namespace roomcat::rosbag {
namespace {

constexpr double kNanosPerSecond = 1e9;

struct Header {
  double stamp = 0.0;
  std::string frame_id;
};

std::string StripSlash(std::string s) {
  if (!s.empty() && s.front() == '/') s.erase(0, 1);
  return s;
}

Status ReadHeader(WireReader& r, Header* h) {
  if (r.dialect() == Dialect::kRos1) {
    uint32_t seq = 0, sec = 0, nsec = 0;
    RC_RETURN_IF_ERROR(r.U32(&seq));
    RC_RETURN_IF_ERROR(r.U32(&sec));
    RC_RETURN_IF_ERROR(r.U32(&nsec));
    h->stamp = sec + nsec / kNanosPerSecond;
  } else {
    int32_t sec = 0;
    uint32_t nsec = 0;
    RC_RETURN_IF_ERROR(r.I32(&sec));
    RC_RETURN_IF_ERROR(r.U32(&nsec));
    h->stamp = sec + nsec / kNanosPerSecond;
  }
  return r.String(&h->frame_id);
}

void WriteStamp(WireWriter& w, double stamp, Dialect dialect) {
  const int64_t total = StampToNanos(stamp);
  const int64_t sec = total >= 0 ? total / 1000000000 : (total - 999999999) / 1000000000;
  const auto nsec = static_cast<uint32_t>(total - sec * 1000000000);
  if (dialect == Dialect::kRos1) {
    w.U32(static_cast<uint32_t>(sec));
  } else {
    w.I32(static_cast<int32_t>(sec));
  }
  w.U32(nsec);
}

void WriteHeader(WireWriter& w, double stamp, std::string_view frame_id, Dialect dialect) {
  if (dialect == Dialect::kRos1) w.U32(0);  // seq
  WriteStamp(w, stamp, dialect);
  w.String(frame_id);
}

double YawOf(double qx, double qy, double qz, double qw) {
  return std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
}

Status ReadPose(WireReader& r, sensor::Pose2D* pose) {
  double p[3], q[4];
  RC_RETURN_IF_ERROR(r.F64Array(p, 3));
  RC_RETURN_IF_ERROR(r.F64Array(q, 4));
  *pose = {p[0], p[1], sensor::NormalizeAngle(YawOf(q[0], q[1], q[2], q[3]))};
  return Status::Ok();
}

void WritePose(WireWriter& w, const sensor::Pose2D& pose) {
  const double p[3] = {pose.x, pose.y, 0.0};
  const double q[4] = {0.0, 0.0, std::sin(pose.yaw / 2), std::cos(pose.yaw / 2)};
  w.F64Array(p, 3);
  w.F64Array(q, 4);
}

std::string ImageFormatOf(std::string_view data) {
  if (data.size() >= 3 && static_cast<unsigned char>(data[0]) == 0xFF &&
      static_cast<unsigned char>(data[1]) == 0xD8) {
    return "jpeg";
  }
  if (data.size() >= 8 && data.substr(1, 3) == "PNG") return "png";
  return "";
}

}  // namespace

int64_t StampToNanos(double stamp) {
  // Whole seconds apart: an epoch stamp times 1e9 is beyond a double's exact
  // integers, the fraction alone is not.
  const double sec = std::floor(stamp);
  return static_cast<int64_t>(sec) * 1000000000 + std::llround((stamp - sec) * kNanosPerSecond);
}

MessageKind KindOfType(std::string_view type) {
  std::string t(type);
  if (const auto at = t.find("/msg/"); at != std::string::npos) t.erase(at, 4);
  if (t == "sensor_msgs/LaserScan") return MessageKind::kLaserScan;
  if (t == "nav_msgs/Odometry") return MessageKind::kOdometry;
  if (t == "tf2_msgs/TFMessage" || t == "tf/tfMessage") return MessageKind::kTf;
  if (t == "sensor_msgs/Image") return MessageKind::kImage;
  if (t == "sensor_msgs/CompressedImage") return MessageKind::kCompressedImage;
  return MessageKind::kOther;
}

std::string KindName(MessageKind kind) {
  switch (kind) {
    case MessageKind::kLaserScan:
      return "sensor_msgs/LaserScan";
    case MessageKind::kOdometry:
      return "nav_msgs/Odometry";
    case MessageKind::kTf:
      return "tf2_msgs/TFMessage";
    case MessageKind::kImage:
      return "sensor_msgs/Image";
    case MessageKind::kCompressedImage:
      return "sensor_msgs/CompressedImage";
    case MessageKind::kOther:
      break;
  }
  return "(other)";
}

std::string TypeName(MessageKind kind, Dialect dialect) {
  std::string name = KindName(kind);
  if (dialect == Dialect::kCdr) name.insert(name.find('/'), "/msg");
  return name;
}

Result<sensor::LaserScan> DecodeLaserScan(std::string_view bytes, Dialect dialect) {
  RC_ASSIGN_OR_RETURN(WireReader r, WireReader::Open(bytes, dialect));
  Header h;
  RC_RETURN_IF_ERROR(ReadHeader(r, &h));
  sensor::LaserScan s;
  s.stamp = h.stamp;
  s.frame_id = StripSlash(h.frame_id);
  for (float* f : {&s.angle_min, &s.angle_max, &s.angle_increment, &s.time_increment,
                   &s.scan_time, &s.range_min, &s.range_max}) {
    RC_RETURN_IF_ERROR(r.F32(f));
  }
  RC_RETURN_IF_ERROR(r.F32Sequence(&s.ranges));
  RC_RETURN_IF_ERROR(r.F32Sequence(&s.intensities));
  return s;
}

Result<sensor::Odometry> DecodeOdometry(std::string_view bytes, Dialect dialect,
                                        std::string* frame_id, std::string* child_frame_id) {
  RC_ASSIGN_OR_RETURN(WireReader r, WireReader::Open(bytes, dialect));
  Header h;
  RC_RETURN_IF_ERROR(ReadHeader(r, &h));
  std::string child;
  RC_RETURN_IF_ERROR(r.String(&child));
  sensor::Odometry o;
  o.stamp = h.stamp;
  RC_RETURN_IF_ERROR(ReadPose(r, &o.pose));
  double rest[36 + 6 + 36];  // pose covariance, twist, twist covariance
  RC_RETURN_IF_ERROR(r.F64Array(rest, std::size(rest)));
  if (frame_id) *frame_id = StripSlash(h.frame_id);
  if (child_frame_id) *child_frame_id = StripSlash(child);
  return o;
}

Result<std::vector<Transform>> DecodeTf(std::string_view bytes, Dialect dialect) {
  RC_ASSIGN_OR_RETURN(WireReader r, WireReader::Open(bytes, dialect));
  uint32_t n = 0;
  // A TransformStamped is at least 7 doubles.
  RC_RETURN_IF_ERROR(r.SequenceLength(&n, 7 * sizeof(double)));
  std::vector<Transform> out(n);
  for (auto& t : out) {
    Header h;
    RC_RETURN_IF_ERROR(ReadHeader(r, &h));
    RC_RETURN_IF_ERROR(r.String(&t.child));
    t.stamp = h.stamp;
    t.parent = StripSlash(h.frame_id);
    t.child = StripSlash(t.child);
    RC_RETURN_IF_ERROR(ReadPose(r, &t.pose));
  }
  return out;
}

Result<sensor::Image> DecodeImage(std::string_view bytes, Dialect dialect) {
  RC_ASSIGN_OR_RETURN(WireReader r, WireReader::Open(bytes, dialect));
  Header h;
  RC_RETURN_IF_ERROR(ReadHeader(r, &h));
  uint32_t height = 0, width = 0, step = 0;
  uint8_t big_endian = 0;
  sensor::Image im;
  RC_RETURN_IF_ERROR(r.U32(&height));
  RC_RETURN_IF_ERROR(r.U32(&width));
  RC_RETURN_IF_ERROR(r.String(&im.encoding));
  RC_RETURN_IF_ERROR(r.U8(&big_endian));
  RC_RETURN_IF_ERROR(r.U32(&step));
  RC_RETURN_IF_ERROR(r.Bytes(&im.data));
  im.stamp = h.stamp;
  im.height = static_cast<int>(height);
  im.width = static_cast<int>(width);
  im.step = static_cast<int>(step);
  return im;
}

Result<sensor::Image> DecodeCompressedImage(std::string_view bytes, Dialect dialect) {
  RC_ASSIGN_OR_RETURN(WireReader r, WireReader::Open(bytes, dialect));
  Header h;
  RC_RETURN_IF_ERROR(ReadHeader(r, &h));
  std::string format;
  sensor::Image im;
  RC_RETURN_IF_ERROR(r.String(&format));
  RC_RETURN_IF_ERROR(r.Bytes(&im.data));
  im.stamp = h.stamp;
  im.format = ImageFormatOf(im.data);
  if (im.format.empty()) {
    return InvalidArgumentError("CompressedImage format \"" + format +
                                "\": the payload is neither JPEG nor PNG");
  }
  return im;
}

std::string EncodeLaserScan(const sensor::LaserScan& s, Dialect dialect,
                            std::string_view frame_id) {
  WireWriter w(dialect);
  WriteHeader(w, s.stamp, frame_id, dialect);
  for (float f : {s.angle_min, s.angle_max, s.angle_increment, s.time_increment, s.scan_time,
                  s.range_min, s.range_max}) {
    w.F32(f);
  }
  w.F32Sequence(s.ranges);
  w.F32Sequence(s.intensities);
  return w.Take();
}

std::string EncodeOdometry(const sensor::Odometry& o, Dialect dialect, std::string_view frame_id,
                           std::string_view child_frame_id) {
  WireWriter w(dialect);
  WriteHeader(w, o.stamp, frame_id, dialect);
  w.String(child_frame_id);
  WritePose(w, o.pose);
  const double zeros[36 + 6 + 36] = {};
  w.F64Array(zeros, std::size(zeros));
  return w.Take();
}

std::string EncodeTf(const std::vector<Transform>& transforms, Dialect dialect) {
  WireWriter w(dialect);
  w.U32(static_cast<uint32_t>(transforms.size()));
  for (const auto& t : transforms) {
    WriteHeader(w, t.stamp, t.parent, dialect);
    w.String(t.child);
    WritePose(w, t.pose);
  }
  return w.Take();
}

std::string EncodeCompressedImage(const sensor::Image& image, double stamp, Dialect dialect,
                                  std::string_view frame_id) {
  WireWriter w(dialect);
  WriteHeader(w, stamp, frame_id, dialect);
  w.String(image.format);
  w.Bytes(image.data);
  return w.Take();
}

std::string EncodeImage(const sensor::Image& image, double stamp, Dialect dialect,
                        std::string_view frame_id) {
  WireWriter w(dialect);
  WriteHeader(w, stamp, frame_id, dialect);
  w.U32(static_cast<uint32_t>(image.height));
  w.U32(static_cast<uint32_t>(image.width));
  w.String(image.encoding);
  w.U8(0);
  w.U32(static_cast<uint32_t>(image.step));
  w.Bytes(image.data);
  return w.Take();
}

std::string Ros1Md5(MessageKind kind) {
  switch (kind) {
    case MessageKind::kLaserScan:
      return "90c7ef2dc6895d81024acba2ac42f369";
    case MessageKind::kOdometry:
      return "cd5e73d190d741a2f92e81eda573aca7";
    case MessageKind::kTf:
      return "94810edda583a504dfda3829e70d7eec";
    case MessageKind::kImage:
      return "060021388200f6f0f447d0fcd9c64743";
    case MessageKind::kCompressedImage:
      return "8f7a12909da2c9d3332d540a0977563f";
    case MessageKind::kOther:
      break;
  }
  return "*";
}

namespace {
constexpr char kHeaderDef[] =
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
constexpr char kPoseDefs[] =
    "================================================================================\n"
    "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
}  // namespace

std::string Ros1Definition(MessageKind kind) {
  switch (kind) {
    case MessageKind::kLaserScan:
      return std::string(
                 "Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
                 "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\n"
                 "float32 range_max\nfloat32[] ranges\nfloat32[] intensities\n") +
             kHeaderDef;
    case MessageKind::kOdometry:
      return std::string(
                 "Header header\nstring child_frame_id\n"
                 "geometry_msgs/PoseWithCovariance pose\n"
                 "geometry_msgs/TwistWithCovariance twist\n") +
             kHeaderDef +
             "================================================================================\n"
             "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n" +
             kPoseDefs +
             "================================================================================\n"
             "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n"
             "================================================================================\n"
             "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n"
             "================================================================================\n"
             "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
    case MessageKind::kTf:
      return std::string("geometry_msgs/TransformStamped[] transforms\n") +
             "================================================================================\n"
             "MSG: geometry_msgs/TransformStamped\nHeader header\nstring child_frame_id\n"
             "Transform transform\n" +
             kHeaderDef +
             "================================================================================\n"
             "MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n"
             "================================================================================\n"
             "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
             "================================================================================\n"
             "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
    case MessageKind::kImage:
      return std::string(
                 "Header header\nuint32 height\nuint32 width\nstring encoding\n"
                 "uint8 is_bigendian\nuint32 step\nuint8[] data\n") +
             kHeaderDef;
    case MessageKind::kCompressedImage:
      return std::string("Header header\nstring format\nuint8[] data\n") + kHeaderDef;
    case MessageKind::kOther:
      break;
  }
  return "";
}

}  // namespace roomcat::rosbag
