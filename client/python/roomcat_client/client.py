"""A connection to roomcatd: health, server info and room sessions."""

import os
import queue
import threading

from google.protobuf import json_format

from roomcat_client import ros
from roomcat_client._stubs import (SERVICE, grpc, health_pb2, health_pb2_grpc, service_pb2,
                                   service_pb2_grpc, session_pb2)
from roomcat_client.answers import Answer, SessionResult
from roomcat_client.errors import RoomcatError
from roomcat_client.room import (DEFAULT_IMAGE_CHUNK_BYTES, image_chunks, image_message,
                                 odometry_message, scan_message, start_request)

# Seconds a short call (health, server info) may take, and a session from
# `start` to its final answer; None is no deadline. A session has none by
# default, as the CLI's long calls: a robot may stay in a room for minutes.
DEFAULT_TIMEOUT_S = 10.0
DEFAULT_SESSION_TIMEOUT_S = None
# Session messages queued ahead of the network: a robot that produces faster
# than the link carries waits in send(), never grows memory without bound.
SEND_QUEUE_MESSAGES = 256
# How often a blocked send() looks whether the call has ended meanwhile (s).
_SEND_POLL_S = 0.5


class Client:
    """roomcatd at `address` (host:port).

    token             sent as `authorization: Bearer TOKEN` on every call
    tls_ca            PEM file (path) or bytes of the CA that signed the
                      server's certificate: TLS on (like `roomcat --tls-ca`)
    tls               True: TLS with the system's CA certificates
    timeout           seconds per short call
    session_timeout   seconds per session (start to final answer); None (the
                      default): no deadline
    """

    def __init__(self, address="127.0.0.1:50051", token=None, tls_ca=None, tls=False,
                 timeout=DEFAULT_TIMEOUT_S, session_timeout=DEFAULT_SESSION_TIMEOUT_S):
        if ":" not in address:
            raise ValueError(f"address must be host:port, got {address!r}")
        self.address = address
        self.timeout = timeout
        self.session_timeout = session_timeout
        self._metadata = (("authorization", "Bearer " + token),) if token else None
        options = [("grpc.max_receive_message_length", -1)]  # the server bounds what it sends
        if tls_ca is not None or tls:
            roots = tls_ca
            if isinstance(tls_ca, (str, os.PathLike)):
                with open(tls_ca, "rb") as f:
                    roots = f.read()
            creds = grpc.ssl_channel_credentials(root_certificates=roots)
            self._channel = grpc.secure_channel(address, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(address, options=options)
        self._stub = service_pb2_grpc.RoomCategorizerStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _call(self, rpc, fn, request, timeout):
        try:
            return fn(request, timeout=timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise RoomcatError.from_rpc_error(e, rpc, self.address) from None

    def health(self, service=""):
        """grpc.health.v1 status name: "SERVING", "NOT_SERVING", or
        "SERVICE_UNKNOWN". "" is liveness; SERVICE ("roomcat.v1.RoomCategorizer")
        readiness, SERVING once a dictionary is active."""
        try:
            r = self._health.Check(health_pb2.HealthCheckRequest(service=service),
                                   timeout=self.timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            if e.code() == grpc.StatusCode.NOT_FOUND:
                return "SERVICE_UNKNOWN"
            raise RoomcatError.from_rpc_error(e, "health check", self.address) from None
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    def ready(self):
        """True when roomcatd answers sessions (a dictionary is active)."""
        return self.health(SERVICE) == "SERVING"

    def server_info(self):
        """GetServerInfo as a dict (version, active_dictionary, live_rpcs, ...)."""
        info = self._call("GetServerInfo", self._stub.GetServerInfo,
                          service_pb2.GetServerInfoRequest(), self.timeout)
        return json_format.MessageToDict(info, preserving_proto_field_name=True)

    def session(self, robot_id, session_id="", dictionary_version="", on_progress=None,
                timeout=None, flat_id=""):
        """A live Session: send scans, odometry and images as they come, then
        end() for the final answer. `on_progress(Answer)` is called from the
        reader thread after each LMVG and image."""
        start = start_request(robot_id, session_id, dictionary_version, flat_id)
        return LiveSession(self, start, on_progress,
                           self.session_timeout if timeout is None else timeout)

    def categorize(self, room, robot_id, session_id="", dictionary_version="", on_progress=None,
                   timeout=None, chunk_bytes=DEFAULT_IMAGE_CHUNK_BYTES):
        """Streams a whole Room (roomcat_client.Room) through one Session and
        returns its SessionResult. Raises RoomcatError when the call fails and
        ValueError when the room's arrays disagree (before anything is sent)."""
        requests = room.sensor_requests(chunk_bytes)
        s = self.session(robot_id, session_id, dictionary_version, on_progress, timeout,
                         flat_id=room.flat_id)
        for r in requests:
            if not s._put(r):
                break  # the call ended early; end() raises why
        return s.end()


class LiveSession:
    """One Session stream in flight. Not thread-safe: one producer."""

    def __init__(self, client, start, on_progress, timeout):
        self._client = client
        self._on_progress = on_progress
        self._queue = queue.Queue(maxsize=SEND_QUEUE_MESSAGES)
        self._done = threading.Event()
        self._error = None
        self._session_id = start.start.session_id
        self._accepted = ""
        self._progress = []
        self._final = None
        self._images = 0
        self._ended = False
        self._queue.put(start)
        self._call = client._stub.Session(self._requests(), timeout=timeout,
                                          metadata=client._metadata)
        self._reader = threading.Thread(target=self._read, name="roomcat-session", daemon=True)
        self._reader.start()

    def _requests(self):
        while True:
            m = self._queue.get()
            if m is None:
                return
            yield m

    def _read(self):
        try:
            for u in self._call:
                kind = u.WhichOneof("msg")
                if u.session_id:
                    self._session_id = u.session_id
                if kind == "accepted_dictionary_version":
                    self._accepted = u.accepted_dictionary_version
                elif kind == "progress":
                    a = Answer.from_proto(u.progress)
                    self._progress.append(a)
                    if self._on_progress is not None:
                        self._on_progress(a)
                elif kind == "final":
                    self._final = Answer.from_proto(u.final)
        except grpc.RpcError as e:
            self._error = RoomcatError.from_rpc_error(e, "Session", self._client.address)
        except Exception as e:  # noqa: BLE001 -- on_progress raised: end() re-raises it
            self._error = e
            self._call.cancel()
        finally:
            self._done.set()
            try:  # frees grpcio's request thread if it waits on an empty queue
                self._queue.put_nowait(None)
            except queue.Full:
                pass

    def _put(self, item):
        """Queues one request (None: half-close); False when the call has
        already ended."""
        while not self._done.is_set():
            try:
                self._queue.put(item, timeout=_SEND_POLL_S)
                return True
            except queue.Full:
                continue
        return False

    def _send(self, request):
        if self._ended:
            raise RuntimeError("the session has ended: open another one")
        if not self._put(request):
            self.end()  # raises the call's error
            raise RoomcatError(grpc.StatusCode.INTERNAL, "the session ended before `end`",
                               "Session")

    def scan(self, ranges, stamp, angle_min, angle_increment, range_min, range_max, **kw):
        """One laser scan (keyword arguments: angle_max, scan_time,
        time_increment, intensities, frame_id)."""
        self._send(session_pb2.SessionRequest(scan=scan_message(
            ranges, stamp, angle_min, angle_increment, range_min, range_max, **kw)))

    def odometry(self, stamp, x, y, theta, **kw):
        self._send(session_pb2.SessionRequest(odometry=odometry_message(stamp, x, y, theta, **kw)))

    def image(self, image, stamp=None, encoding=None, chunk_bytes=DEFAULT_IMAGE_CHUNK_BYTES):
        """An HxWx3 uint8 array (rgb8, or `encoding`="bgr8"), JPEG / PNG bytes,
        or a sensor_pb2.Image."""
        msg = image_message(image, stamp, encoding=encoding)
        for r in image_chunks(f"img{self._images}", msg, chunk_bytes):
            self._send(r)
        self._images += 1

    def ros(self, msg):
        """A ROS LaserScan, Odometry, Image or CompressedImage (roomcat_client.ros)."""
        kind, m = ros.convert(msg)
        if kind == "image":
            self.image(m)
        else:
            self._send(session_pb2.SessionRequest(**{kind: m}))

    def end(self):
        """Sends `end`, waits for the final answer; a SessionResult, or
        RoomcatError with the call's status (or what on_progress raised)."""
        if not self._ended:
            self._ended = True
            self._put(session_pb2.SessionRequest(end=session_pb2.SessionEnd()))
            self._put(None)  # half-close: the server's OK status waits for it
        self._reader.join()
        if self._error is not None:
            raise self._error
        if self._final is None:
            raise RoomcatError(grpc.StatusCode.INTERNAL,
                               "the session ended without a final answer", "Session")
        return SessionResult(self._session_id, self._accepted, list(self._progress), self._final)

    def cancel(self):
        """Abandons the session (the server drops its queued work)."""
        self._ended = True
        self._call.cancel()
        self._reader.join()
