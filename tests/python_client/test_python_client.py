"""roomcat_client (client/python) against real roomcatd processes on loopback.

The central check: a dataset room streamed from numpy arrays through the
module gets the answer `roomcat categorize` gets for the same room on the
same dictionary. The CLI's call goes through a recording proxy, so its
request messages and its final answer are compared at full precision (the
CLI prints two decimals).

Servers, the tiny dataset and its dictionary come from the black-box suite
(tests/blackbox/blackbox.py). Run by ctest (python_client); exits 77 with a
message when the stubs, grpcio or numpy are missing. Environment, set by
tests/python_client/CMakeLists.txt:
  ROOMCAT_BLACKBOX_STUBS  build/python: the stubs and the roomcat_client package
  ROOMCAT_BLACKBOX_DIR    tests/blackbox
  ROOMCATD, ROOMCAT_CLI   the binaries
"""

import os
import sys
import unittest

SKIP = 77


def _import_or_skip():
    stubs = os.environ.get("ROOMCAT_BLACKBOX_STUBS", "")
    suite = os.environ.get("ROOMCAT_BLACKBOX_DIR", "")
    if not stubs or not suite:
        print("SKIP: set ROOMCAT_BLACKBOX_STUBS and ROOMCAT_BLACKBOX_DIR (ctest does)")
        sys.exit(SKIP)
    sys.path[:0] = [stubs, suite]
    try:
        import numpy  # noqa: F401
        import grpc  # noqa: F401
        import roomcat_client  # noqa: F401
    except ImportError as e:
        print(f"SKIP: {e} (Debian: python3-numpy python3-grpcio python3-protobuf; "
              f"build the target roomcat_python)")
        sys.exit(SKIP)


if __name__ == "__main__":
    _import_or_skip()

import concurrent.futures  # noqa: E402
import re  # noqa: E402
import select  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
import types  # noqa: E402

import numpy as np  # noqa: E402

import blackbox as bb  # noqa: E402
import grpc  # noqa: E402
import roomcat_client as rc  # noqa: E402
from roomcat.v1 import session_pb2  # noqa: E402

MAX_IMAGES = 2  # per room, as the fixture's dictionary was trained
TOLERANCE = 1e-9


def setUpModule():
    bb.require()
    bb.fixture()


class SessionRecorder:
    """A gRPC proxy of the Session RPC that keeps every request and update
    (as bytes) on their way between a client and roomcatd."""

    METHOD = "/roomcat.v1.RoomCategorizer/Session"

    def __init__(self, upstream):
        self.requests, self.updates = [], []
        self._channel = grpc.insecure_channel(upstream)
        self._forward = self._channel.stream_stream(self.METHOD)  # bytes in, bytes out
        handler = grpc.method_handlers_generic_handler(
            "roomcat.v1.RoomCategorizer",
            {"Session": grpc.stream_stream_rpc_method_handler(self._session)})
        self._server = grpc.server(concurrent.futures.ThreadPoolExecutor(max_workers=2),
                                   handlers=[handler])
        self.address = f"127.0.0.1:{self._server.add_insecure_port('127.0.0.1:0')}"
        self._server.start()

    def _session(self, request_iterator, context):
        def forwarded():
            for r in request_iterator:
                self.requests.append(r)
                yield r
        try:
            for u in self._forward(forwarded(), timeout=bb.CLI_TIMEOUT):
                self.updates.append(u)
                yield u
        except grpc.RpcError as e:
            context.abort(e.code(), e.details())

    def request_messages(self):
        return [session_pb2.SessionRequest.FromString(r) for r in self.requests]

    def final(self):
        finals = [u.final for u in map(session_pb2.SessionUpdate.FromString, self.updates)
                  if u.WhichOneof("msg") == "final"]
        assert len(finals) == 1, f"{len(finals)} final answers recorded"
        return rc.Answer.from_proto(finals[0])

    def close(self):
        self._server.stop(grace=None)
        self._channel.close()


def ros_messages(room):
    """The room as duck-typed ROS 2 messages: LaserScan, Odometry (yaw as a
    quaternion), CompressedImage."""
    ns = types.SimpleNamespace
    out = []
    for req in room.sensor_requests():
        kind = req.WhichOneof("msg")
        if kind == "scan":
            s = req.scan
            out.append(ns(header=ns(stamp=ns(sec=s.header.stamp.sec,
                                             nanosec=s.header.stamp.nanosec), frame_id="laser"),
                          angle_min=s.angle_min, angle_max=s.angle_max,
                          angle_increment=s.angle_increment, time_increment=0.0,
                          scan_time=s.scan_time, range_min=s.range_min, range_max=s.range_max,
                          ranges=list(s.ranges), intensities=[]))
        elif kind == "odometry":
            o = req.odometry
            q = ns(x=0.0, y=0.0, z=np.sin(o.pose.yaw / 2), w=np.cos(o.pose.yaw / 2))
            out.append(ns(header=ns(stamp=ns(sec=o.header.stamp.sec,
                                             nanosec=o.header.stamp.nanosec), frame_id="odom"),
                          pose=ns(pose=ns(position=ns(x=o.pose.x, y=o.pose.y, z=0.0),
                                          orientation=q))))
    stamp = out[-1].header.stamp
    for data in room.images:
        out.append(ns(header=ns(stamp=stamp, frame_id="camera"), format="png", data=data))
    return out


class SameAnswerAsTheCli(bb.BlackBoxTest):

    @classmethod
    def setUpClass(cls):
        cls.work = cls.class_workdir()
        cls.server = bb.Server(cls.work).start()
        cls.version = bb.import_dictionary(cls.server, bb.fixture().dictionary,
                                           activate=True).version
        cls.client = rc.Client(cls.server.address, timeout=bb.RPC_TIMEOUT,
                               session_timeout=bb.CLI_TIMEOUT)
        cls.addClassCleanup(cls.client.close)
        # A room with both modalities: the laser gave an answer (it may not in
        # a 40-scan tour of a tiny room) and it has images.
        cls.room_dir, cls.cli_answer, cls.cli_requests, cls.cli_stdout = None, None, None, None
        for room in bb.fixture().rooms:
            answer, requests, stdout = cls.categorize_with_cli(room.dir)
            if answer.laser.available and answer.vision.available:
                cls.room_dir, cls.cli_answer, cls.cli_requests, cls.cli_stdout = (
                    room.dir, answer, requests, stdout)
                break
        assert cls.room_dir, "no fixture room has both a laser and a vision answer"

    @classmethod
    def categorize_with_cli(cls, room_dir):
        recorder = SessionRecorder(cls.server.address)
        try:
            stdout = bb.run_cli(["--server", recorder.address, "categorize", "--max-images",
                                 str(MAX_IMAGES), room_dir])
            return recorder.final(), recorder.request_messages(), stdout
        finally:
            recorder.close()

    def numpy_room(self):
        """The room as the arrays a robot would have, built by hand from the
        dataset reader's: nothing of the reader's Room object is reused."""
        r = rc.read_room(self.room_dir, max_images=MAX_IMAGES)
        return rc.Room(ranges=np.array(r.ranges, dtype=np.float32),
                       scan_stamps=np.array(r.scan_stamps),
                       angle_min=np.array(r.angle_min), angle_increment=np.array(r.angle_increment),
                       range_min=float(r.range_min), range_max=np.array(r.range_max),
                       odometry_stamps=np.array(r.odometry_stamps), x=np.array(r.x),
                       y=np.array(r.y), theta=np.array(r.theta), images=list(r.images),
                       name=r.name, flat_id=r.flat_id)

    def assertSameDistribution(self, got, want, name, tolerance=TOLERANCE):
        self.assertEqual(got.available, want.available, name)
        self.assertEqual(got.map_category, want.map_category, name)
        self.assertEqual(list(got.probabilities), list(want.probabilities), name)
        for c, p in want.probabilities.items():
            self.assertAlmostEqual(got.probabilities[c], p, delta=tolerance,
                                   msg=f"{name} {c}")

    def assertSameAnswer(self, got, want, tolerance=TOLERANCE):
        for name in ("laser", "vision", "fused"):
            self.assertSameDistribution(getattr(got, name), getattr(want, name), name, tolerance)
        self.assertEqual((got.dictionary_version, got.lmvgs, got.images, got.warnings),
                         (want.dictionary_version, want.lmvgs, want.images, want.warnings))

    def test_numpy_room_sends_what_the_cli_sends(self):
        room = self.numpy_room()
        name = os.path.basename(self.room_dir)
        mine = room.requests(robot_id="sim", session_id=name)
        self.assertEqual(len(mine), len(self.cli_requests))
        for i, (a, b) in enumerate(zip(mine, self.cli_requests)):
            self.assertEqual(a, b, f"message {i} ({b.WhichOneof('msg')}) differs")

    def test_numpy_room_gets_the_cli_answer(self):
        progress = []
        result = self.client.categorize(self.numpy_room(), robot_id="sim",
                                        on_progress=progress.append)
        self.assertSameAnswer(result.final, self.cli_answer)
        self.assertEqual(self.cli_answer.dictionary_version, self.version)
        self.assertEqual(result.dictionary_version, self.version)
        self.assertTrue(result.session_id, "the server's session id")
        # A progressive answer per LMVG and per image, each a plain object.
        self.assertEqual(len(result.progress), result.final.lmvgs + result.final.images)
        self.assertEqual(progress, result.progress)
        self.assertIsInstance(result.final.fused.probabilities, dict)
        self.assertAlmostEqual(sum(result.final.fused.probabilities.values()), 1.0, places=9)
        # What the CLI printed (two decimals) is the answer recorded on its way.
        line = next(l for l in self.cli_stdout.splitlines()
                    if l.startswith(os.path.basename(self.room_dir)))
        self.assertIn(f"{result.final.category}", line)
        laser = " ".join(f"{p:.2f}" for p in result.final.laser.probabilities.values())
        self.assertIn(laser, line)

    def test_ros_messages_get_the_same_answer(self):
        room = rc.read_room(self.room_dir, max_images=MAX_IMAGES)
        ros_room = rc.ros.room_from_messages(ros_messages(room), name=room.name)
        ros_room.flat_id = room.flat_id
        self.assertEqual(ros_room.scan_count(), room.scan_count())
        self.assertEqual(len(ros_room.images), MAX_IMAGES)
        np.testing.assert_array_equal(np.asarray(ros_room.ranges), np.asarray(room.ranges))
        np.testing.assert_allclose(ros_room.theta, room.theta, rtol=0, atol=1e-12)
        result = self.client.categorize(ros_room, robot_id="sim")
        # The quaternion round trip moves yaw by ~1e-16 rad, no more.
        self.assertSameAnswer(result.final, self.cli_answer, tolerance=1e-6)

    def test_live_session_with_an_image_array(self):
        """Scans and odometry sent one by one as a robot would, and an
        HxWx3 uint8 array (rgb8) instead of an encoded photo."""
        room = rc.read_room(self.room_dir, max_images=0)
        rng = np.random.default_rng(26)
        photo = rng.integers(0, 256, size=(96, 128, 3), dtype=np.uint8)
        s = self.client.session(robot_id="sim")
        for i in range(room.scan_count()):
            s.odometry(room.odometry_stamps[i], room.x[i], room.y[i], room.theta[i])
            s.scan(room.ranges[i], room.scan_stamps[i], room.angle_min[i],
                   room.angle_increment[i], room.range_min, room.range_max[i])
        s.image(photo, stamp=room.scan_stamps[-1])
        result = s.end()
        self.assertEqual(result.final.images, 1)
        self.assertTrue(result.final.vision.available, result.final.vision.reason)
        self.assertEqual(result.final.lmvgs, self.cli_answer.lmvgs)
        self.assertSameDistribution(result.final.laser, self.cli_answer.laser, "laser")

    def test_a_bad_scan_raises_with_the_status_and_message(self):
        room = self.numpy_room()
        room.angle_max = room.angle_min + 1.0  # disagrees with the ranges
        with self.assertRaises(rc.RoomcatError) as cm:
            self.client.categorize(room, robot_id="sim")
        self.assertEqual(cm.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("scan 0", cm.exception.details)
        self.assertIn("INVALID_ARGUMENT", str(cm.exception))

    def test_a_failing_progress_callback_ends_the_session_with_its_error(self):
        def boom(answer):
            raise KeyError("robot code failed")
        with self.assertRaisesRegex(KeyError, "robot code failed"):
            self.client.categorize(self.numpy_room(), robot_id="sim", on_progress=boom)
        self.assertTrue(self.client.ready())

    def test_arrays_that_disagree_are_refused_before_sending(self):
        room = self.numpy_room()
        room.x = room.x[:-1]
        with self.assertRaisesRegex(ValueError, "same length"):
            self.client.categorize(room, robot_id="sim")

    def test_health_and_server_info(self):
        self.assertEqual(self.client.health(), "SERVING")
        self.assertTrue(self.client.ready())
        self.assertEqual(self.client.server_info()["active_dictionary"], self.version)
        fresh = bb.Server(self.work).start()  # no dictionary yet
        with rc.Client(fresh.address) as c:
            self.assertEqual(c.health(), "SERVING")
            self.assertEqual(c.health(rc.client.SERVICE), "NOT_SERVING")
            self.assertFalse(c.ready())
            with self.assertRaises(rc.RoomcatError) as cm:
                c.categorize(self.numpy_room(), robot_id="sim")
            self.assertEqual(cm.exception.code, grpc.StatusCode.FAILED_PRECONDITION)
        fresh.kill9()

    def test_reflection_lists_the_service(self):
        """README "On your robot": a grpcurl-style client needs no stubs."""
        from grpc_reflection.v1 import reflection_pb2, reflection_pb2_grpc
        stub = reflection_pb2_grpc.ServerReflectionStub(self.server.channel)
        replies = stub.ServerReflectionInfo(
            iter([reflection_pb2.ServerReflectionRequest(list_services="")]),
            timeout=bb.RPC_TIMEOUT)
        names = [s.name for r in replies for s in r.list_services_response.service]
        self.assertIn("roomcat.v1.RoomCategorizer", names)

    def test_an_unreachable_server_names_its_address(self):
        fresh = bb.Server(self.work).start()
        address = fresh.address
        fresh.kill9()  # nothing listens on that port any more
        with rc.Client(address, timeout=2) as c:
            with self.assertRaises(rc.RoomcatError) as cm:
                c.health()
        self.assertEqual(cm.exception.code, grpc.StatusCode.UNAVAILABLE)
        self.assertIn(address, cm.exception.details)


TOKENS = {"robot-7": "secret-token-7"}


class Tokens(bb.BlackBoxTest):
    """Token metadata: the right token works; an unknown one and a token of
    another robot raise with the status and the server's message."""

    @classmethod
    def setUpClass(cls):
        cls.work = cls.class_workdir()
        conf = bb.BASE_CONFIG + "auth {\n" + "".join(
            f'  robot_tokens {{ key: "{k}" value: "{v}" }}\n' for k, v in TOKENS.items()) + (
            '  operator_tokens { key: "ops" value: "secret-operator-token" }\n}\n')
        cls.server = bb.Server(cls.work, config=conf).start()
        operator = (("authorization", "Bearer secret-operator-token"),)
        info = cls.server.stub.ImportDictionary(iter(bb.import_chunks(bb.fixture().dictionary)),
                                                timeout=bb.RPC_TIMEOUT, metadata=operator)
        cls.server.stub.ActivateDictionary(bb.service_pb2.ActivateDictionaryRequest(
            version=info.version), timeout=bb.RPC_TIMEOUT, metadata=operator)
        cls.room = rc.read_room(bb.fixture().shortest_room().dir, max_images=1)

    def categorize(self, token, robot_id):
        with rc.Client(self.server.address, token=token, timeout=bb.RPC_TIMEOUT,
                       session_timeout=bb.CLI_TIMEOUT) as c:
            return c.categorize(self.room, robot_id=robot_id)

    def test_the_robots_token_works(self):
        result = self.categorize(TOKENS["robot-7"], "robot-7")
        self.assertTrue(result.final.fused.map_category)

    def test_an_unknown_token_is_unauthenticated(self):
        with self.assertRaises(rc.RoomcatError) as cm:
            self.categorize("unknown-token-123", "robot-7")
        self.assertEqual(cm.exception.code, grpc.StatusCode.UNAUTHENTICATED)
        self.assertEqual(cm.exception.rpc, "Session")
        self.assertTrue(cm.exception.details, "the server's message")
        self.assertNotIn("unknown-token-123", str(cm.exception))

    def test_another_robots_session_is_permission_denied(self):
        with self.assertRaises(rc.RoomcatError) as cm:
            self.categorize(TOKENS["robot-7"], "robot-8")
        self.assertEqual(cm.exception.code, grpc.StatusCode.PERMISSION_DENIED)
        for robot in ("robot-7", "robot-8"):
            self.assertIn(robot, cm.exception.details)


class Tls(bb.BlackBoxTest):
    """tls_ca=: the client checks the server's certificate against that CA."""

    @classmethod
    def setUpClass(cls):
        if shutil.which("openssl") is None:
            raise unittest.SkipTest("no openssl to make a test certificate")
        cls.work = cls.class_workdir()
        cls.cert, key = cls.work.file("cert.pem"), cls.work.file("key.pem")
        for out, k in ((cls.cert, key), (cls.work.file("other.pem"), cls.work.file("other.key"))):
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes",
                            "-keyout", k, "-out", out, "-days", "1", "-subj", "/CN=localhost",
                            "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost"],
                           check=True, capture_output=True, timeout=bb.RPC_TIMEOUT)
        server = bb.Server(cls.work, config=bb.config(
            f'tls {{ cert_path: "{cls.cert}" key_path: "{key}" }}\n'))
        # bb.Server.start() dials in plaintext: start it here, read its address.
        server.proc = subprocess.Popen(server.args(), stdout=subprocess.PIPE,
                                       stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        cls.address = cls.read_address(server.proc)

    @staticmethod
    def read_address(proc):
        deadline = time.monotonic() + bb.START_TIMEOUT
        while time.monotonic() < deadline:
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if ready:
                line = proc.stdout.readline().decode(errors="replace")
                if not line:
                    raise AssertionError(f"roomcatd with TLS exited {proc.wait(timeout=10)}")
                m = re.match(r"roomcatd listening on (\S+)", line)
                if m:
                    return m.group(1)
        raise AssertionError("roomcatd with TLS did not print its address")

    def test_tls_with_the_servers_ca(self):
        with rc.Client(self.address, tls_ca=self.cert, timeout=bb.RPC_TIMEOUT) as c:
            self.assertEqual(c.health(), "SERVING")
            self.assertIn("Session", " ".join(c.server_info()["live_rpcs"]))

    def test_plaintext_or_another_ca_cannot_connect(self):
        for kw in ({}, {"tls_ca": self.work.file("other.pem")}):
            with rc.Client(self.address, timeout=3, **kw) as c:
                with self.assertRaises(rc.RoomcatError) as cm:
                    c.health()
                self.assertEqual(cm.exception.code, grpc.StatusCode.UNAVAILABLE, kw)
                self.assertIn(self.address, cm.exception.details)


if __name__ == "__main__":
    unittest.main(verbosity=2)
