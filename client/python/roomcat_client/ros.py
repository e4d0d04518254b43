"""ROS messages to roomcat's, by their fields alone: any object shaped like
sensor_msgs/LaserScan, nav_msgs/Odometry, sensor_msgs/Image or
sensor_msgs/CompressedImage (ROS 1 or ROS 2, rospy / rclpy / a bag reader's
classes). Nothing ROS is imported.

proto/roomcat/v1/sensor.proto mirrors sensor_msgs field for field; odometry
keeps the planar part: x, y and the yaw of the orientation quaternion.
Odometry from /tf (odom -> base_link) is the ROS bridge's job
(client/ros/README.md)."""

import math

import numpy as np

from roomcat_client._stubs import sensor_pb2
from roomcat_client.room import Room, sniff_image_format, to_time


def stamp_seconds(stamp):
    """A ROS time as seconds: ROS 2 (sec, nanosec), ROS 1 (secs, nsecs), an
    object with to_sec(), or a number."""
    if hasattr(stamp, "nanosec"):
        return stamp.sec + stamp.nanosec * 1e-9
    if hasattr(stamp, "nsecs"):
        return stamp.secs + stamp.nsecs * 1e-9
    if hasattr(stamp, "to_sec"):
        return stamp.to_sec()
    return float(stamp)


def _header(msg):
    h = msg.header
    s = h.stamp
    # Integer fields are copied as they are: no rounding on the way.
    if hasattr(s, "nanosec"):
        stamp = sensor_pb2.Time(sec=s.sec, nanosec=s.nanosec)
    elif hasattr(s, "nsecs"):
        stamp = sensor_pb2.Time(sec=s.secs, nanosec=s.nsecs)
    else:
        stamp = to_time(stamp_seconds(s))
    return sensor_pb2.Header(stamp=stamp, frame_id=getattr(h, "frame_id", ""))


def is_laser_scan(msg):
    return hasattr(msg, "ranges") and hasattr(msg, "angle_increment")


def is_odometry(msg):
    return hasattr(msg, "pose") and hasattr(getattr(msg.pose, "pose", None), "orientation")


def is_raw_image(msg):
    return all(hasattr(msg, f) for f in ("encoding", "height", "width", "step", "data"))


def is_compressed_image(msg):
    return hasattr(msg, "format") and hasattr(msg, "data") and not hasattr(msg, "encoding")


def laser_scan(msg):
    """sensor_msgs/LaserScan -> sensor_pb2.LaserScan (every field)."""
    out = sensor_pb2.LaserScan(
        header=_header(msg), angle_min=msg.angle_min, angle_max=msg.angle_max,
        angle_increment=msg.angle_increment, time_increment=msg.time_increment,
        scan_time=msg.scan_time, range_min=msg.range_min, range_max=msg.range_max)
    out.ranges.extend(np.asarray(msg.ranges, dtype=np.float32).tolist())
    out.intensities.extend(np.asarray(getattr(msg, "intensities", ()), dtype=np.float32).tolist())
    return out


def yaw_of(q):
    """The yaw (rotation about z) of a quaternion with x, y, z, w."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def odometry(msg):
    """nav_msgs/Odometry -> sensor_pb2.Odometry: x, y and yaw of pose.pose."""
    p = msg.pose.pose
    return sensor_pb2.Odometry(header=_header(msg), pose=sensor_pb2.Pose2D(
        x=p.position.x, y=p.position.y, yaw=yaw_of(p.orientation)))


def image(msg):
    """sensor_msgs/Image or CompressedImage -> sensor_pb2.Image."""
    data = bytes(msg.data)
    if is_raw_image(msg):
        return sensor_pb2.Image(header=_header(msg), raw=sensor_pb2.RawImage(
            height=msg.height, width=msg.width, encoding=msg.encoding,
            is_bigendian=getattr(msg, "is_bigendian", 0), step=msg.step, data=data))
    # CompressedImage.format: "jpeg", "png", or image_transport's
    # "bgr8; jpeg compressed bgr8"; the bytes decide when it says neither.
    fmt = msg.format.lower()
    named = "png" if "png" in fmt else "jpeg" if ("jpeg" in fmt or "jpg" in fmt) else None
    return sensor_pb2.Image(header=_header(msg), encoded=sensor_pb2.EncodedImage(
        format=named or sniff_image_format(data) or msg.format, data=data))


def convert(msg):
    """("scan" | "odometry" | "image", the roomcat message) for a ROS message;
    TypeError for any other."""
    if is_laser_scan(msg):
        return "scan", laser_scan(msg)
    if is_odometry(msg):
        return "odometry", odometry(msg)
    if is_raw_image(msg) or is_compressed_image(msg):
        return "image", image(msg)
    raise TypeError(f"{type(msg).__name__} is not a LaserScan, Odometry, Image or "
                    f"CompressedImage (by its fields)")


def room_from_messages(messages, name=""):
    """A Room (numpy arrays) from ROS messages of one visit, in any order of
    kinds; each kind in stamp order. Stamps become float seconds (about
    0.2 us of resolution at today's epoch); images keep their headers."""
    scans, odom, images = [], [], []
    for m in messages:
        kind, out = convert(m)
        {"scan": scans, "odometry": odom, "image": images}[kind].append(out)

    def t(h):
        return h.stamp.sec + h.stamp.nanosec * 1e-9

    geometry = {f: np.array([getattr(s, f) for s in scans], dtype=np.float32)
                for f in ("angle_min", "angle_max", "angle_increment", "range_min", "range_max")}
    ranges = [np.array(s.ranges, dtype=np.float32) for s in scans]
    if ranges and all(len(r) == len(ranges[0]) for r in ranges):
        ranges = np.stack(ranges)
    return Room(
        ranges=ranges, scan_stamps=[t(s.header) for s in scans],
        angle_min=geometry["angle_min"], angle_increment=geometry["angle_increment"],
        range_min=geometry["range_min"], range_max=geometry["range_max"],
        angle_max=geometry["angle_max"],
        scan_time=float(scans[0].scan_time) if scans else 0.0,
        odometry_stamps=[t(o.header) for o in odom], x=[o.pose.x for o in odom],
        y=[o.pose.y for o in odom], theta=[o.pose.yaw for o in odom],
        images=images, name=name)
