"""A room visit as numpy arrays, and the Session stream messages it becomes.

Laser scans follow sensor_msgs/LaserScan (proto/roomcat/v1/sensor.proto): a
range outside [range_min, range_max], NaN or inf is "no return". Odometry is
planar (x, y in metres, theta in radians, odometry frame). Stamps are seconds
(float). Images are HxWx3 uint8 arrays (rgb8 unless `image_encoding` says
bgr8; HxW is mono8, HxWx4 rgba8), or JPEG / PNG bytes.
"""

import dataclasses
import math
from typing import List, Optional, Sequence, Union

import numpy as np

from roomcat_client._stubs import sensor_pb2, session_pb2

# Bytes per image chunk: images may exceed a gRPC message's size limit, so
# they are streamed in slices (proto ImageChunk); the CLI uses the same.
DEFAULT_IMAGE_CHUNK_BYTES = 64 * 1024

# The RawImage encoding of an array by its channels (HxW: one channel).
_ARRAY_ENCODINGS = {1: "mono8", 3: "rgb8", 4: "rgba8"}


def to_time(seconds):
    """Seconds as builtin_interfaces/Time, nanoseconds rounded half away
    from zero (as the C++ client rounds them, so both send the same stamps)."""
    sec = math.floor(seconds)
    nanos = int(math.floor((seconds - sec) * 1e9 + 0.5))
    if nanos >= 1_000_000_000:
        sec += 1
        nanos -= 1_000_000_000
    return sensor_pb2.Time(sec=int(sec), nanosec=nanos)


def _time_ns(t):
    return t.sec * 1_000_000_000 + t.nanosec


def _per_scan(value, n, name):
    """A scalar or one value per scan, as n floats."""
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name}: one value for all scans or one per scan ({n}), "
                         f"got shape {a.shape}")
    return a


def sniff_image_format(data):
    """"png" or "jpeg" from the payload's magic bytes; None when neither."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return "png"
    if data[:3] == b"\xff\xd8\xff":
        return "jpeg"
    return None


def image_message(image, stamp=None, encoding=None, image_format=None):
    """A sensor_pb2.Image from an HxW[xC] uint8 array, JPEG / PNG bytes, or a
    sensor_pb2.Image (returned as is, stamped when `stamp` is given)."""
    if isinstance(image, sensor_pb2.Image):
        msg = sensor_pb2.Image()
        msg.CopyFrom(image)
    elif isinstance(image, (bytes, bytearray, memoryview)):
        data = bytes(image)
        fmt = image_format or sniff_image_format(data)
        if fmt is None:
            raise ValueError("image bytes are neither PNG nor JPEG: pass image_format=")
        msg = sensor_pb2.Image(encoded=sensor_pb2.EncodedImage(format=fmt, data=data))
    else:
        a = np.asarray(image)
        if a.dtype != np.uint8 or a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (3, 4)):
            raise ValueError(f"an image array must be HxW, HxWx3 or HxWx4 uint8, got "
                             f"{a.dtype} {a.shape}")
        channels = 1 if a.ndim == 2 else a.shape[2]
        enc = encoding or _ARRAY_ENCODINGS[channels]
        a = np.ascontiguousarray(a)
        msg = sensor_pb2.Image(raw=sensor_pb2.RawImage(
            height=a.shape[0], width=a.shape[1], encoding=enc, step=a.shape[1] * channels,
            data=a.tobytes()))
    if stamp is not None:
        msg.header.stamp.CopyFrom(to_time(stamp))
    return msg


def image_chunks(image_id, image, chunk_bytes=DEFAULT_IMAGE_CHUNK_BYTES):
    """A sensor_pb2.Image as ImageChunk session requests: the first carries
    the metadata (payload bytes empty) and the announced size."""
    if chunk_bytes <= 0:
        raise ValueError("chunk_bytes must be > 0")
    meta = sensor_pb2.Image()
    meta.CopyFrom(image)
    payload = meta.raw if meta.HasField("raw") else meta.encoded
    data = payload.data
    payload.data = b""
    out = []
    offset = 0
    while True:
        piece = data[offset:offset + chunk_bytes]
        chunk = sensor_pb2.ImageChunk(image_id=image_id, offset=offset, data=piece,
                                      last=offset + len(piece) >= len(data))
        if offset == 0:
            chunk.metadata.CopyFrom(meta)
            chunk.total_bytes = len(data)
        out.append(session_pb2.SessionRequest(image_chunk=chunk))
        offset += len(piece)
        if offset >= len(data):
            return out


def scan_message(ranges, stamp, angle_min, angle_increment, range_min, range_max,
                 angle_max=None, scan_time=0.0, time_increment=0.0, intensities=None,
                 frame_id=""):
    """One sensor_pb2.LaserScan; angle_max defaults to the last beam's angle."""
    r = np.asarray(ranges, dtype=np.float32).ravel()
    if angle_max is None:
        angle_max = angle_min + angle_increment * (len(r) - 1)
    msg = sensor_pb2.LaserScan(
        header=sensor_pb2.Header(stamp=to_time(stamp), frame_id=frame_id),
        angle_min=angle_min, angle_max=angle_max, angle_increment=angle_increment,
        time_increment=time_increment, scan_time=scan_time, range_min=range_min,
        range_max=range_max)
    msg.ranges.extend(r.tolist())
    if intensities is not None:
        msg.intensities.extend(np.asarray(intensities, dtype=np.float32).ravel().tolist())
    return msg


def odometry_message(stamp, x, y, theta, covariance=None, frame_id=""):
    msg = sensor_pb2.Odometry(header=sensor_pb2.Header(stamp=to_time(stamp), frame_id=frame_id),
                              pose=sensor_pb2.Pose2D(x=x, y=y, yaw=theta))
    if covariance is not None:
        msg.covariance.extend(np.asarray(covariance, dtype=np.float64).ravel().tolist())
    return msg


def start_request(robot_id, session_id="", dictionary_version="", flat_id=""):
    """The `start` of a categorization session (no category: the server must
    not see the answer)."""
    return session_pb2.SessionRequest(start=session_pb2.SessionStart(
        robot_id=robot_id, session_id=session_id, dictionary_version=dictionary_version,
        flat_id=flat_id))


@dataclasses.dataclass
class Room:
    """One room visit. `ranges` is N x beams (or a list of N 1-D arrays when
    the beam count changes); angle_min, angle_increment, range_min,
    range_max, angle_max (default: the last beam's) are one value for all
    scans or one per scan. Odometry may be empty (laser only: the server
    registers scans alone). `name`, `category` and `flat_id` come from a
    dataset; the category is never sent to the server."""

    ranges: Union[np.ndarray, Sequence[np.ndarray]]
    scan_stamps: Sequence[float]
    angle_min: Union[float, Sequence[float]]
    angle_increment: Union[float, Sequence[float]]
    range_min: Union[float, Sequence[float]]
    range_max: Union[float, Sequence[float]]
    odometry_stamps: Sequence[float] = ()
    x: Sequence[float] = ()
    y: Sequence[float] = ()
    theta: Sequence[float] = ()
    images: List[object] = dataclasses.field(default_factory=list)
    image_stamps: Optional[Sequence[float]] = None
    image_encoding: Optional[str] = None  # for arrays: "bgr8" when they are BGR
    angle_max: Optional[Union[float, Sequence[float]]] = None
    scan_time: float = 0.0
    name: str = ""
    category: str = ""
    flat_id: str = ""

    def scan_count(self):
        return len(self.ranges)

    def scan_messages(self):
        n = self.scan_count()
        stamps = _per_scan(self.scan_stamps, n, "scan_stamps")
        geometry = {k: _per_scan(getattr(self, k), n, k)
                    for k in ("angle_min", "angle_increment", "range_min", "range_max")}
        angle_max = None if self.angle_max is None else _per_scan(self.angle_max, n, "angle_max")
        out = []
        for i in range(n):
            out.append(scan_message(
                self.ranges[i], float(stamps[i]),
                *(float(geometry[k][i]) for k in ("angle_min", "angle_increment",
                                                  "range_min", "range_max")),
                angle_max=None if angle_max is None else float(angle_max[i]),
                scan_time=self.scan_time))
        return out

    def odometry_messages(self):
        stamps = np.asarray(self.odometry_stamps, dtype=np.float64)
        poses = [np.asarray(v, dtype=np.float64) for v in (self.x, self.y, self.theta)]
        if any(p.shape != stamps.shape for p in poses) or stamps.ndim != 1:
            raise ValueError(f"odometry: stamps, x, y and theta must have the same length, got "
                             f"{[len(v) for v in (stamps, *poses)]}")
        return [odometry_message(float(t), float(x), float(y), float(th))
                for t, x, y, th in zip(stamps, *poses)]

    def image_messages(self):
        if self.image_stamps is not None and len(self.image_stamps) != len(self.images):
            raise ValueError(f"{len(self.image_stamps)} image stamps for "
                             f"{len(self.images)} images")
        stamps = self.image_stamps if self.image_stamps is not None else [None] * len(self.images)
        return [image_message(im, None if t is None else float(t), encoding=self.image_encoding)
                for im, t in zip(self.images, stamps)]

    def requests(self, robot_id, session_id="", dictionary_version="",
                 chunk_bytes=DEFAULT_IMAGE_CHUNK_BYTES):
        """The whole Session stream: start, scans and odometry merged by stamp
        (odometry first at a tie), each stamped image after the sensor data up
        to its stamp, unstamped images last, end."""
        start = start_request(robot_id, session_id, dictionary_version, self.flat_id)
        return [start] + self.sensor_requests(chunk_bytes) + [
            session_pb2.SessionRequest(end=session_pb2.SessionEnd())]

    def sensor_requests(self, chunk_bytes=DEFAULT_IMAGE_CHUNK_BYTES):
        # (stamp ns, order at a tie, index, request): odometry 0, scan 1, image 2.
        timed = []
        for i, m in enumerate(self.odometry_messages()):
            timed.append((_time_ns(m.header.stamp), 0, i, [session_pb2.SessionRequest(odometry=m)]))
        for i, m in enumerate(self.scan_messages()):
            timed.append((_time_ns(m.header.stamp), 1, i, [session_pb2.SessionRequest(scan=m)]))
        last = []
        for i, m in enumerate(self.image_messages()):
            chunks = image_chunks(f"img{i}", m, chunk_bytes)
            if m.HasField("header"):
                timed.append((_time_ns(m.header.stamp), 2, i, chunks))
            else:
                last += chunks
        timed.sort(key=lambda t: t[:3])
        return [r for t in timed for r in t[3]] + last
