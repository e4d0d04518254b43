"""Rooms of a roomcat dataset folder (core/sim/DATASET.md): what `roomcat
dataset build` and `roomcat dataset import-rosbag` write, read the way the
`roomcat` CLI reads it, so a room streamed from Python is the room
`roomcat categorize` streams."""

import gzip
import os

import numpy as np
from google.protobuf import text_format

from roomcat_client._stubs import dataset_pb2
from roomcat_client.room import Room

# ROBOTLASER1: type start fov resolution max_range accuracy remission_mode
# n r1..rn m i1..im, then laser pose (3), robot pose (3), tv rv
# forward_safety side_safety turn_axis, timestamp [host logger_timestamp].
_ROBOTLASER_HEADER = 9
_ROBOTLASER_STAMP_AFTER_REMISSIONS = 11
_ROBOTLASER_ROBOT_POSE_AFTER_REMISSIONS = 3
# ODOM x y theta tv rv accel timestamp [host logger_timestamp].
_ODOM_STAMP = 7


class DatasetError(ValueError):
    """A dataset file that does not follow core/sim/DATASET.md."""


def room_dirs(dataset_dir):
    """The room folders of a dataset, in manifest order."""
    manifest = dataset_pb2.DatasetManifest()
    path = os.path.join(dataset_dir, "manifest.textproto")
    try:
        with open(path) as f:
            text_format.Parse(f.read(), manifest)
    except FileNotFoundError:
        raise DatasetError(f"{path}: no manifest (not a dataset, or an unfinished build)") from None
    return [os.path.join(dataset_dir, "rooms", r.room_id) for r in manifest.rooms]


def read_room(room_dir, max_images=None):
    """A Room from a dataset room folder: scans and odometry of its CARMEN
    log, its images as encoded bytes (at most `max_images`)."""
    meta = dataset_pb2.RoomMetadata()
    with open(os.path.join(room_dir, "room.textproto")) as f:
        text_format.Parse(f.read(), meta)
    log = _read_carmen(os.path.join(room_dir, meta.laser_file or "laser.clf.gz"))
    if meta.scans and len(log["ranges"]) != meta.scans:
        raise DatasetError(f"{room_dir}: the log has {len(log['ranges'])} scans, "
                           f"room.textproto says {meta.scans}")
    names = list(meta.images)[:max_images]
    images = []
    for n in names:
        with open(os.path.join(room_dir, "images", n), "rb") as f:
            images.append(f.read())
    ranges = log.pop("ranges")
    if ranges and all(len(r) == len(ranges[0]) for r in ranges):
        ranges = np.stack(ranges)
    return Room(ranges=ranges, images=images, name=meta.room_id or os.path.basename(room_dir),
                category=meta.category, flat_id=meta.flat_id, **log)


def _read_carmen(path):
    """The ODOM and ROBOTLASER1 lines of a (gzipped) CARMEN log as arrays.
    A reading at or beyond the maximum range is no return (+inf); without
    ODOM lines the laser lines' robot poses are the odometry."""
    cols = {k: [] for k in ("ranges", "scan_stamps", "angle_min", "angle_increment",
                            "range_max", "odometry_stamps", "x", "y", "theta")}
    laser_odometry = []
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        for number, line in enumerate(f, 1):
            w = line.split()
            if not w or w[0].startswith("#") or w[0] in ("PARAM", "NEFF"):
                continue
            try:
                if w[0] == "ODOM":
                    for k, v in zip(("x", "y", "theta"), w[1:4]):
                        cols[k].append(float(v))
                    cols["odometry_stamps"].append(float(w[_ODOM_STAMP]))
                elif w[0] == "ROBOTLASER1":
                    laser_odometry.append(_robot_laser(w, cols))
                else:
                    raise DatasetError(f"{w[0]} lines are not part of the dataset format")
            except (IndexError, ValueError) as e:
                raise DatasetError(f"{path}:{number}: {e}") from None
    if not cols["odometry_stamps"]:
        for stamp, (x, y, theta) in laser_odometry:
            for k, v in zip(("odometry_stamps", "x", "y", "theta"), (stamp, x, y, theta)):
                cols[k].append(v)
    # The dataset's logs carry no minimum range: every reading below the
    # maximum is a return (the CLI's reader does the same).
    cols["range_min"] = 0.0
    return cols


def _robot_laser(w, cols):
    start, resolution, max_range = float(w[2]), float(w[4]), float(w[5])
    n = int(w[8])
    readings = np.array(w[_ROBOTLASER_HEADER:_ROBOTLASER_HEADER + n], dtype=np.float64)
    if len(readings) != n:
        raise DatasetError(f"ROBOTLASER1 announces {n} readings, has {len(readings)}")
    remissions = int(w[_ROBOTLASER_HEADER + n])
    tail = w[_ROBOTLASER_HEADER + n + 1 + remissions:]
    stamp = float(tail[_ROBOTLASER_STAMP_AFTER_REMISSIONS])
    pose = _ROBOTLASER_ROBOT_POSE_AFTER_REMISSIONS
    robot_pose = tuple(float(v) for v in tail[pose:pose + 3])
    readings[readings >= max_range] = np.inf
    cols["ranges"].append(readings.astype(np.float32))
    cols["scan_stamps"].append(stamp)
    cols["angle_min"].append(start)
    cols["angle_increment"].append(resolution)
    cols["range_max"].append(max_range)
    return stamp, robot_pose
