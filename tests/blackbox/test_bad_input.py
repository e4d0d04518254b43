"""Every row of README.md's "Bad input" table, through the wire: the status
code, what the message names, and after each that the store is unchanged
(ListDictionaries / GetDictionary / GetServerInfo) and a normal session still
works. The compute-queue row is in test_overload.py; the findings of issue 24
(some of them rows of this table too) in test_issue24_findings.py."""

import math
import sqlite3
import time
import unittest

import blackbox as bb
from blackbox import BlackBoxTest, Server

grpc = None


def setUpModule():
    global grpc
    bb.require()
    import grpc as _grpc
    grpc = _grpc
    bb.fixture()


def _scan_only(room, n=6):
    """start, n scans (no odometry), end."""
    msgs = room.messages(scans=n)
    return [m for m in msgs if m.WhichOneof("msg") != "odometry"]


def _before_tau(d):
    """A dictionary as trained before laser τ existed: no τ, and no recall
    balance either (the balance came later)."""
    d.laser_temperature_mean_vote = 0.0
    d.laser_temperature_best_vote = 0.0
    d.ClearField("laser_recall_balance")


def _scan_index_named(test, error, index0):
    """The message says "scan N:" for the bad scan, counted from 0 or from 1."""
    text = error.details() or ""
    test.assertTrue(f"scan {index0}:" in text or f"scan {index0 + 1}:" in text,
                    f"the message does not say 'scan {index0}:' (or {index0 + 1}): {text!r}")


class ServedCase(BlackBoxTest):
    """A server with the fixture's dictionary imported and active."""

    config = bb.BASE_CONFIG

    @classmethod
    def setUpClass(cls):
        cls.work = cls.class_workdir()
        cls.server = Server(cls.work, config=cls.config).start()
        cls.v1 = bb.import_dictionary(cls.server, bb.fixture().dictionary, activate=True).version

    def setUp(self):
        self.before = bb.store_snapshot(self.server)

    def tearDown(self):
        if self.server.alive():
            self.assertStoreUnchanged(self.server, self.before)


class SessionStreamRows(ServedCase):
    """Rows 1-5 and 8 (pinned version) of the table."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        # A second version, not active, for the pinned-session row.
        other = bb.fixture().dictionary_variant(lambda d: setattr(d, "laser_weight", 0.25))
        cls.v2 = bb.import_dictionary(cls.server, other).version

    def room(self):
        return bb.fixture().shortest_room()

    # -- session message before `start`, or no `start`
    def test_message_before_start_is_failed_precondition(self):
        msgs = self.room().messages(scans=3)[1:]  # odometry first, no start at all
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION,
                            "the first message of a session must be", "start")

    def test_start_after_a_scan_is_failed_precondition(self):
        msgs = _scan_only(self.room(), 3)
        msgs = [msgs[1], msgs[0]] + msgs[2:]  # a scan, then start
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION,
                            "the first message of a session must be", "start")

    # -- second `start`, empty message, message after `end`
    def test_second_start_is_invalid_argument(self):
        msgs = _scan_only(self.room(), 3)
        msgs.insert(2, msgs[0])
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "start")

    def test_empty_message_is_invalid_argument(self):
        msgs = _scan_only(self.room(), 3)
        msgs.insert(2, bb.session_pb2.SessionRequest())
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "empty")

    def test_message_after_end_is_invalid_argument(self):
        msgs = _scan_only(self.room(), 3)
        msgs.append(msgs[1])
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "after", "end")

    # -- scan whose ranges disagree with its angles, NaN/inf metadata
    def test_scan_ranges_disagreeing_with_angles(self):
        msgs = _scan_only(self.room(), 5)
        del msgs[3].scan.ranges[-5:]  # scan index 2
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "ranges")
        _scan_index_named(self, err, 2)

    def test_scan_nan_angle_increment(self):
        msgs = _scan_only(self.room(), 5)
        msgs[3].scan.angle_increment = math.nan
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "angle_increment")
        _scan_index_named(self, err, 2)

    def test_scan_inf_range_max(self):
        msgs = _scan_only(self.room(), 5)
        msgs[3].scan.range_max = math.inf
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "range_max")
        _scan_index_named(self, err, 2)

    # -- scan or odometry stamps going backwards (odometry: test_issue24_findings.py)
    def test_scan_stamps_going_backwards_name_both_stamps(self):
        msgs = _scan_only(self.room(), 5)
        for i, m in enumerate(msgs[1:-1]):
            m.scan.header.stamp.sec = 1700000000 + 100 * i
            m.scan.header.stamp.nanosec = 0
        msgs[4].scan.header.stamp.sec = 1700000111  # scan 3 before scan 2 (..200)
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "1700000200", "1700000111")

    # -- corrupt or truncated image, bad raw `step`, unknown encoding
    def _image_session(self, chunks):
        msgs = _scan_only(self.room(), 2)
        return bb.session(self.server, msgs[:-1] + chunks + msgs[-1:])

    def test_corrupt_image(self):
        data = b"\x89PNG\r\n\x1a\n" + b"this is not a png" * 20
        _, err = self._image_session(bb.image_chunk_messages("img-corrupt", payload=data))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "image img-corrupt:")

    def test_truncated_image(self):
        data = bb.png_bytes(32, 32)
        _, err = self._image_session(bb.image_chunk_messages("img-cut", payload=data[:len(data) - 20]))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "image img-cut:")

    def test_corrupt_image_with_a_laser_only_dictionary(self):
        """The row does not depend on the dictionary: a corrupt image is bad
        input even when the active dictionary has no vision exemplars."""
        work = self.workdir()
        s = Server(work).start()
        bb.import_dictionary(s, bb.fixture().dictionary_variant(
            lambda d: d.ClearField("vision_exemplars")), activate=True)
        msgs = _scan_only(self.room(), 2)
        data = b"\x89PNG\r\n\x1a\n" + b"this is not a png" * 20
        _, err = bb.session(s, msgs[:-1] + bb.image_chunk_messages("img-corrupt", payload=data)
                            + msgs[-1:])
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "image img-corrupt:")

    def test_raw_image_with_a_bad_step(self):
        raw = bb.sensor_pb2.RawImage(height=4, width=4, encoding="rgb8", step=5, data=bytes(20))
        _, err = self._image_session(bb.image_chunk_messages("img-step", raw=raw))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "image img-step:", "step")

    def test_raw_image_with_an_unknown_encoding(self):
        raw = bb.sensor_pb2.RawImage(height=4, width=4, encoding="yuv422", step=8, data=bytes(32))
        _, err = self._image_session(bb.image_chunk_messages("img-enc", raw=raw))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "image img-enc:", "yuv422")

    # -- session pinned to a version that is not active
    def test_session_pinned_to_an_inactive_version(self):
        _, err = bb.session(self.server, self.room().messages(scans=3, version=self.v2))
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, self.v2, self.v1)


class UploadAndDictionaryRows(ServedCase):
    """Rows: unknown category in an upload; import with a wrong sha256, a gap,
    cut short; activate or export of a missing version; an upload with no
    scans and no images."""

    def assertUploadIdFree(self, session_id):
        """Nothing was stored under `session_id`: a good upload with it succeeds."""
        room = bb.fixture().shortest_room()
        r = bb.upload(self.server, room.messages(session_id=session_id, category=room.category),
                      timeout=120)
        self.assertEqual(r.session.session_id, session_id)
        self.assertEqual(r.session.scans, len(room.scans))

    def test_upload_with_an_unknown_category(self):
        room = bb.fixture().shortest_room()
        err = self.call_error(bb.upload, self.server,
                              room.messages(session_id="bad-cat", category="garage"))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "garage", *bb.CATEGORIES)
        self.assertUploadIdFree("bad-cat")

    def test_upload_with_no_scans_and_no_images(self):
        msgs = [bb.session_pb2.SessionRequest(start=bb.session_pb2.SessionStart(
                    robot_id="robot-1", session_id="empty-upload", category="kitchen")),
                bb.session_pb2.SessionRequest(end=bb.session_pb2.SessionEnd())]
        err = self.call_error(bb.upload, self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT,
                            "nothing to learn from, nothing was stored")
        self.assertUploadIdFree("empty-upload")

    def _import(self, chunks):
        return self.call_error(self.server.stub.ImportDictionary, iter(chunks),
                               timeout=bb.RPC_TIMEOUT)

    def test_import_with_a_wrong_sha256(self):
        data = bb.fixture().dictionary
        wrong = "0" * 64
        err = self._import(bb.import_chunks(data, sha=wrong, chunk=16 * 1024))
        self.assertRpcError(err, grpc.StatusCode.DATA_LOSS, "nothing was stored")
        text = err.details()
        self.assertTrue(wrong in text or bb.sha256_hex(data) in text,
                        f"the message names neither the expected nor the received sha256: {text!r}")

    def test_import_with_a_gap_in_offsets(self):
        err = self._import(bb.import_chunks(bb.fixture().dictionary, chunk=16 * 1024, gap=True))
        self.assertIsNotNone(err)
        self.assertIn(err.code(), (grpc.StatusCode.DATA_LOSS, grpc.StatusCode.INVALID_ARGUMENT),
                      err.details())
        self.assertIn("offset", err.details().lower())
        self.assertIn("nothing was stored", err.details())

    def test_import_cut_short(self):
        chunks = bb.import_chunks(bb.fixture().dictionary, chunk=16 * 1024, last=False)
        err = self._import(chunks[:len(chunks) // 2])
        self.assertIsNotNone(err)
        self.assertIn(err.code(), (grpc.StatusCode.DATA_LOSS, grpc.StatusCode.INVALID_ARGUMENT),
                      err.details())
        self.assertIn("nothing was stored", err.details())

    def test_activate_a_missing_version(self):
        err = self.call_error(self.server.stub.ActivateDictionary,
                              bb.service_pb2.ActivateDictionaryRequest(version="v999"),
                              timeout=bb.RPC_TIMEOUT)
        self.assertRpcError(err, grpc.StatusCode.NOT_FOUND, "v999")

    def test_export_a_missing_version(self):
        err = self.call_error(bb.export_dictionary, self.server, "v999")
        self.assertRpcError(err, grpc.StatusCode.NOT_FOUND, "v999")


class LimitRows(ServedCase):
    """Rows: image over max_image_bytes, session over its scan/image/byte
    limits, more open sessions than max_active_sessions."""

    # A normal session (40 scans, one ~17 kB image, ~130 kB) fits every limit.
    config = bb.config("""
session_limits {
  max_scans: 45
  max_images: 3
  max_image_bytes: 43210
  max_session_bytes: 300000
}
""")

    def room(self):
        return bb.fixture().shortest_room()

    def test_image_over_max_image_bytes(self):
        msgs = _scan_only(self.room(), 1)
        chunks = bb.image_chunk_messages("big", payload=bytes(50000), chunk_bytes=10000)
        _, err = bb.session(self.server, msgs[:-1] + chunks + msgs[-1:])
        self.assertRpcError(err, grpc.StatusCode.RESOURCE_EXHAUSTED, "43210")

    def test_session_over_max_scans(self):
        msgs = _scan_only(self.room(), 1)
        scan = msgs[1].scan
        small = []
        for i in range(46):
            s = bb.sensor_pb2.LaserScan()
            s.CopyFrom(scan)
            del s.ranges[10:]
            s.angle_max = s.angle_min + 9 * s.angle_increment
            s.header.stamp.sec = scan.header.stamp.sec + i + 1
            small.append(bb.session_pb2.SessionRequest(scan=s))
        _, err = bb.session(self.server, msgs[:1] + small + msgs[-1:])
        self.assertRpcError(err, grpc.StatusCode.RESOURCE_EXHAUSTED, "45")

    def test_session_over_max_images(self):
        msgs = _scan_only(self.room(), 1)
        png = bb.png_bytes(4, 4)
        chunks = []
        for i in range(4):
            chunks += bb.image_chunk_messages(f"i{i}", payload=png)
        _, err = bb.session(self.server, msgs[:-1] + chunks + msgs[-1:])
        self.assertRpcError(err, grpc.StatusCode.RESOURCE_EXHAUSTED, "image")
        self.assertRegex(err.details(), r"\b3\b")

    def test_session_over_max_session_bytes(self):
        # 20 scans (< max_scans) of 4 x 682 ranges with intensities: ~436 kB > 300000.
        msgs = _scan_only(self.room(), 20)
        for m in msgs[1:-1]:
            s = m.scan
            n = len(s.ranges) * 4
            ranges = [r for r in s.ranges for _ in range(4)]
            del s.ranges[:]
            s.ranges.extend(ranges)
            s.intensities.extend([1.0] * n)
            s.angle_increment = (s.angle_max - s.angle_min) / (n - 1)
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.RESOURCE_EXHAUSTED, "300000")


class SessionCountRow(ServedCase):
    """Row: more open sessions than session_limits.max_active_sessions."""

    config = bb.config("session_limits { max_active_sessions: 1 }\n")

    def tearDown(self):
        # Sessions this test cancelled free their slot when the server notices.
        self.assertEqual(bb.store_snapshot(self.server), self.before, "the store changed")
        self.assertSessionWorks(self.server, busy_wait=30)

    def test_more_open_sessions_than_max_active_sessions(self):
        room = bb.fixture().shortest_room()
        # Open the one session; the previous test's last session may still
        # hold the slot for a moment (see the next test), so retry, bounded.
        give_up = time.monotonic() + 30
        while True:
            feeder = bb.Feeder(idle=60)
            feeder.send(room.messages(scans=0)[0])
            it = self.server.stub.Session(feeder, timeout=bb.RPC_TIMEOUT)
            try:
                first = next(it)
                break
            except grpc.RpcError as e:
                feeder.close()
                if e.code() != grpc.StatusCode.RESOURCE_EXHAUSTED or time.monotonic() > give_up:
                    raise
                time.sleep(0.2)
        try:
            self.assertEqual(first.WhichOneof("msg"), "accepted_dictionary_version")
            _, err = bb.session(self.server, room.messages(scans=2))
            self.assertRpcError(err, grpc.StatusCode.RESOURCE_EXHAUSTED, "max_active_sessions")
            self.assertRegex(err.details(), r"\b1\b")
        finally:
            it.cancel()
            feeder.close()

    def test_a_session_that_has_ended_is_not_counted_as_open(self):
        """Sessions one after the other, each waiting for the previous one's
        final answer and OK: none is open when the next starts."""
        room = bb.fixture().shortest_room()
        refused = []
        for i in range(10):
            _, err = bb.session(self.server, room.messages(robot_id=f"seq-{i}"))
            if err is not None:
                refused.append((i, err.code().name, err.details()))
        self.assertEqual(refused, [], "sessions refused while no other session was open")


class NoActiveDictionaryRow(BlackBoxTest):
    def test_session_without_an_active_dictionary(self):
        work = self.workdir()
        server = Server(work).start()
        before = bb.store_snapshot(server)
        _, err = bb.session(server, bb.fixture().shortest_room().messages(scans=2))
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, "active")
        self.assertEqual(bb.store_snapshot(server), before)


class RetrainRows(BlackBoxTest):
    """Rows: a second concurrent retrain; an incremental retrain with no
    stored session new to the active version; one whose stack cannot be
    compressed within its limit."""

    def setUp(self):
        self.work = self.workdir()

    def served(self, config=bb.BASE_CONFIG):
        s = Server(self.work, config=config).start()
        v = bb.import_dictionary(s, bb.fixture().dictionary, activate=True).version
        return s, v

    def upload_rooms(self, server, n=6, prefix="up"):
        for i, room in enumerate(bb.fixture().rooms[:n]):
            bb.upload(server, room.messages(session_id=f"{prefix}-{i}", category=room.category),
                      timeout=120)

    def test_incremental_retrain_with_nothing_new(self):
        s, _ = self.served()
        self.upload_rooms(s, n=2)
        v2 = bb.retrain(s, activate=True)[-1].new_version  # v2 has learned both uploads
        before = bb.store_snapshot(s)
        self.assertEqual(before["active_version"], v2)
        err = self.call_error(bb.retrain, s)
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, v2, "retrain from scratch")
        self.assertStoreUnchanged(s, before)

    def test_second_concurrent_retrain_is_aborted(self):
        s, _ = self.served()
        self.upload_rooms(s, n=len(bb.fixture().rooms))
        first = s.stub.Retrain(bb.training_pb2.RetrainRequest(from_scratch=True),
                               timeout=bb.RETRAIN_TIMEOUT)
        next(first)  # the first retrain is running
        before = bb.store_snapshot(s)
        err = self.call_error(bb.retrain, s, from_scratch=True)
        self.assertRpcError(err, grpc.StatusCode.ABORTED, "already running")
        done = list(first)
        self.assertTrue(done and done[-1].new_version, "the first retrain did not finish")
        after = bb.store_snapshot(s)
        # Only the first retrain's version was added.
        self.assertEqual(len(after["versions"]), len(before["versions"]) + 1)

    def test_incremental_retrain_that_cannot_be_compressed(self):
        # 6 (one per category) is the least the config accepts; the fixture has 9.
        s, _ = self.served(bb.config("learning { max_laser_exemplars: 6 }\n"))
        self.upload_rooms(s)
        before = bb.store_snapshot(s)
        err = self.call_error(bb.retrain, s)
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, "max_laser_exemplars")
        self.assertStoreUnchanged(s, before)


TOKENS = {"robot-7": "secret-token-7", "robot-8": "secret-token-8"}
OPERATOR = ("ops", "secret-operator-token")  # may import and activate (README, roles)


def _bearer(robot):
    return (("authorization", "Bearer " + TOKENS[robot]),)


def _operator():
    return (("authorization", "Bearer " + OPERATOR[1]),)


class AuthRows(BlackBoxTest):
    """Rows: no, malformed or unknown bearer token; a session or upload for
    another robot than the token's."""

    @classmethod
    def setUpClass(cls):
        cls.work = cls.class_workdir()
        conf = bb.BASE_CONFIG + "auth {\n" + "".join(
            f'  robot_tokens {{ key: "{k}" value: "{v}" }}\n' for k, v in TOKENS.items()) + (
            f'  operator_tokens {{ key: "{OPERATOR[0]}" value: "{OPERATOR[1]}" }}\n') + "}\n"
        cls.server = Server(cls.work, config=conf).start()
        info = cls.server.stub.ImportDictionary(iter(bb.import_chunks(bb.fixture().dictionary)),
                                                timeout=bb.RPC_TIMEOUT, metadata=_operator())
        cls.server.stub.ActivateDictionary(
            bb.service_pb2.ActivateDictionaryRequest(version=info.version),
            timeout=bb.RPC_TIMEOUT, metadata=_operator())

    def snapshot(self):
        s = self.server.stub
        md = _bearer("robot-7")
        lst = s.ListDictionaries(bb.service_pb2.ListDictionariesRequest(), timeout=bb.RPC_TIMEOUT,
                                 metadata=md)
        info = s.GetServerInfo(bb.service_pb2.GetServerInfoRequest(), timeout=bb.RPC_TIMEOUT,
                               metadata=md)
        return lst.SerializeToString(deterministic=True), info.active_dictionary

    def setUp(self):
        self.before = self.snapshot()

    def tearDown(self):
        self.assertEqual(self.snapshot(), self.before)
        _, err = bb.session(self.server, bb.fixture().shortest_room().messages(robot_id="robot-7"),
                            metadata=_bearer("robot-7"))
        self.assertIsNone(err, err and err.details())

    def list_with(self, metadata):
        return self.call_error(self.server.stub.ListDictionaries,
                               bb.service_pb2.ListDictionariesRequest(), timeout=bb.RPC_TIMEOUT,
                               metadata=metadata)

    def assertNoToken(self, err):
        for t in list(TOKENS.values()) + ["malformed-credential-x", "unknown-token-123"]:
            self.assertNotIn(t, err.details() or "")

    def test_no_token(self):
        err = self.list_with(None)
        self.assertRpcError(err, grpc.StatusCode.UNAUTHENTICATED, "authorization")
        self.assertNoToken(err)

    def test_malformed_token(self):
        err = self.list_with((("authorization", "Basic malformed-credential-x"),))
        self.assertRpcError(err, grpc.StatusCode.UNAUTHENTICATED, "bearer")
        self.assertNoToken(err)

    def test_unknown_token(self):
        err = self.list_with((("authorization", "Bearer unknown-token-123"),))
        self.assertRpcError(err, grpc.StatusCode.UNAUTHENTICATED)
        self.assertNoToken(err)

    def test_session_for_another_robot(self):
        _, err = bb.session(self.server, bb.fixture().shortest_room().messages(robot_id="robot-8"),
                            metadata=_bearer("robot-7"))
        self.assertRpcError(err, grpc.StatusCode.PERMISSION_DENIED, "robot-7", "robot-8")
        self.assertNoToken(err)

    def test_upload_for_another_robot(self):
        room = bb.fixture().shortest_room()
        err = self.call_error(bb.upload, self.server,
                              room.messages(robot_id="robot-8", session_id="other",
                                            category=room.category),
                              metadata=_bearer("robot-7"))
        self.assertRpcError(err, grpc.StatusCode.PERMISSION_DENIED, "robot-7", "robot-8")


class FollowerRow(BlackBoxTest):
    def test_retrain_on_a_follower(self):
        work = self.workdir()
        upstream = Server(work).start()
        follower = None
        bb.import_dictionary(upstream, bb.fixture().dictionary, activate=True)
        follower = Server(work, config=bb.BASE_CONFIG +
                          f'upstream_address: "{upstream.address}"\n').start()
        err = self.call_error(bb.retrain, follower, from_scratch=True)
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, upstream.address)


class StartupRows(BlackBoxTest):
    """Rows: a bad config; a database newer than the build or not a roomcat
    database; an active dictionary the laser options cannot use."""

    def setUp(self):
        self.work = self.workdir()

    def start_with(self, config_text, db=None):
        conf = self.work.write("bad.conf", config_text)
        return bb.run_roomcatd(["--listen", "127.0.0.1:0", "--db", db or self.work.file("r.db"),
                                "--config", conf], timeout=30)

    def assertExit2Naming(self, result, *needles):
        rc, out, err = result
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")
        for n in needles:
            self.assertIn(n, err, f"stderr does not name {n!r}: {err[-2000:]!r}")

    def test_config_unknown_field(self):
        self.assertExit2Naming(self.start_with('# roomcatd\nlisten_adress: "127.0.0.1:0"\n'),
                               "bad.conf", ":2:", "listen_adress")

    def test_config_wrong_type(self):
        self.assertExit2Naming(self.start_with('# a\n# b\ncompute_threads: "two"\n'),
                               "bad.conf", ":3:", "compute_threads")

    def test_config_out_of_range_value(self):
        self.assertExit2Naming(self.start_with("# a\nlaser_weight: 1.5\n"),
                               "bad.conf", "laser_weight")

    def test_config_out_of_range_value_names_the_line(self):
        self.assertExit2Naming(self.start_with("# a\nlaser_weight: 1.5\n"), ":2:")

    def make_store(self):
        db = self.work.file("store.db")
        s = Server(self.work, db=db).start()
        bb.import_dictionary(s, bb.fixture().dictionary, activate=True)
        s.stop()
        return db

    def test_database_newer_than_the_build(self):
        db = self.make_store()
        with sqlite3.connect(db) as c:
            c.execute("UPDATE meta SET value = '99' WHERE key IN "
                      "('schema_version', 'compatible_version')")
        self.assertExit2Naming(self.start_with(bb.BASE_CONFIG, db=db), "99")

    def test_not_a_roomcat_database(self):
        db = self.work.file("other.db")
        with sqlite3.connect(db) as c:
            c.execute("CREATE TABLE accounts(id INTEGER PRIMARY KEY, name TEXT)")
            c.execute("INSERT INTO accounts(name) VALUES ('x')")
        self.assertExit2Naming(self.start_with(bb.BASE_CONFIG, db=db), "roomcat database")

    def store_with_active(self, data):
        db = self.work.file("active.db")
        s = Server(self.work, db=db).start()
        v = bb.import_dictionary(s, data, activate=True).version
        s.stop()
        return db, v

    def test_temperature_on_with_a_dictionary_without_tau_active_at_start(self):
        data = bb.fixture().dictionary_variant(_before_tau)
        db, v = self.store_with_active(data)
        self.assertExit2Naming(self.start_with(bb.config(laser="temperature: true"), db=db),
                               v, "retrain it, or turn laser.temperature off")

    def test_balance_on_with_a_dictionary_without_balance_active_at_start(self):
        data = bb.fixture().dictionary_variant(lambda d: d.ClearField("laser_recall_balance"))
        db, v = self.store_with_active(data)
        self.assertExit2Naming(self.start_with(bb.config(laser="balance: true"), db=db),
                               "retrain it, or turn laser.balance off")


class ActivationValidationRows(BlackBoxTest):
    """Rows: temperature / balance on with a dictionary trained before they
    existed, at ActivateDictionary; a dictionary with a bad τ or balance."""

    def setUp(self):
        self.work = self.workdir()

    def activate_variant(self, edit, laser=""):
        s = Server(self.work, config=bb.config(laser=laser)).start()
        good = bb.import_dictionary(s, bb.fixture().dictionary, activate=True).version
        v = bb.import_dictionary(s, bb.fixture().dictionary_variant(edit)).version
        before = bb.store_snapshot(s)
        err = self.call_error(s.stub.ActivateDictionary,
                              bb.service_pb2.ActivateDictionaryRequest(version=v),
                              timeout=bb.RPC_TIMEOUT)
        after = bb.store_snapshot(s)
        self.assertEqual(after, before, "a refused activation changed the store")
        self.assertEqual(after["active_version"], good)
        self.assertSessionWorks(s)
        return err, v

    def test_temperature_on_with_a_dictionary_without_tau(self):
        err, v = self.activate_variant(_before_tau, "temperature: true")
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, v, "mean",
                            "retrain it, or turn laser.temperature off")

    def test_balance_on_with_a_dictionary_without_balance(self):
        err, v = self.activate_variant(lambda d: d.ClearField("laser_recall_balance"),
                                       "balance: true")
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, "mean",
                            "retrain it, or turn laser.balance off")

    def test_negative_tau(self):
        err, _ = self.activate_variant(lambda d: setattr(d, "laser_temperature_mean_vote", -1.0))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "temperature")

    def test_non_finite_tau(self):
        err, _ = self.activate_variant(lambda d: setattr(d, "laser_temperature_best_vote", math.inf))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "temperature")

    def _edit_balance(self, fn):
        def edit(d):
            self.assertTrue(d.laser_recall_balance, "the fixture's dictionary has no balance")
            fn(d.laser_recall_balance[0])
        return edit

    def test_balance_weight_not_positive(self):
        err, _ = self.activate_variant(self._edit_balance(lambda b: b.weight.__setitem__(2, 0.0)))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "weight", "bathroom")

    def test_balance_with_the_wrong_count(self):
        err, _ = self.activate_variant(self._edit_balance(lambda b: b.weight.pop()))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "weight")

    def test_balance_with_an_unknown_vote(self):
        err, _ = self.activate_variant(self._edit_balance(lambda b: setattr(b, "vote", "median")))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "vote", "median")


if __name__ == "__main__":
    unittest.main()
