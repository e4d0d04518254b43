"""The specific findings of issue 24, written to the behaviour the issue asks
for (they fail until the server is fixed):
  - two roomcatd on one database: the second exits 2 naming the holder's pid;
  - a file that is not a database: exit 2;
  - a stored dictionary whose bytes were altered: exit 2;
  - an empty robot_id: INVALID_ARGUMENT for Session, UploadSession, Categorize;
  - a message after `end`: always INVALID_ARGUMENT;
  - a stream with no messages: FAILED_PRECONDITION;
  - odometry stamps going backwards: the message names both stamps;
  - a session pinned to v999: the message says the version does not exist;
  - --print-config with tokens configured does not print them;
  - metrics count a Session whose deadline expires as DEADLINE_EXCEEDED."""

import os
import re
import socket
import sqlite3
import time
import unittest
import urllib.request

import blackbox as bb
from blackbox import BlackBoxTest, Server

grpc = None


def setUpModule():
    global grpc
    bb.require()
    import grpc as _grpc
    grpc = _grpc
    bb.fixture()


class StartupFindings(BlackBoxTest):

    def setUp(self):
        self.work = self.workdir()

    def start(self, **kw):
        return Server(self.work, **kw).start()

    def run_on(self, db, config=bb.BASE_CONFIG):
        conf = self.work.write("run.conf", config)
        # A roomcatd still running after 15 s has not refused (rc None).
        return bb.run_roomcatd(["--listen", "127.0.0.1:0", "--db", db, "--config", conf],
                               timeout=15)

    def test_second_roomcatd_on_one_db_exits_2_naming_the_holder_pid(self):
        first = self.start()
        rc, out, err = self.run_on(first.db)
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")
        self.assertIn(str(first.proc.pid), err, "the message does not name the holder's pid")
        self.assertTrue(first.alive())
        self.assertEqual(bb.health(first, ""), bb.health_pb2.HealthCheckResponse.SERVING)

    def test_a_file_that_is_not_a_database_exits_2(self):
        db = self.work.file("garbage.db")
        with open(db, "wb") as f:
            f.write(b"this is not an SQLite database\n" * 200)
        rc, out, err = self.run_on(db)
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")
        self.assertIn("garbage.db", err)

    def _store_with_altered_dictionary(self, alter_active):
        db = self.work.file("altered.db")
        s = Server(self.work, db=db).start()
        v1 = bb.import_dictionary(s, bb.fixture().dictionary, activate=True).version
        v2 = bb.import_dictionary(
            s, bb.fixture().dictionary_variant(lambda d: setattr(d, "laser_weight", 0.3))).version
        s.stop()
        victim = v1 if alter_active else v2
        with sqlite3.connect(db) as c:
            # On purpose, around the store's immutability triggers.
            c.execute("DROP TRIGGER IF EXISTS dictionaries_immutable")
            (content,) = c.execute("SELECT content FROM dictionaries WHERE version = ?",
                                   (victim,)).fetchone()
            altered = bytearray(content)
            altered[len(altered) // 2] ^= 0x01
            c.execute("UPDATE dictionaries SET content = ? WHERE version = ?",
                      (bytes(altered), victim))
        return db, victim

    def test_an_altered_active_dictionary_exits_2(self):
        db, victim = self._store_with_altered_dictionary(alter_active=True)
        rc, out, err = self.run_on(db)
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")
        self.assertIn(victim, err)

    def test_an_altered_inactive_dictionary_is_found_and_never_served(self):
        # The store stays usable (the active version is intact), so roomcatd
        # starts; the full check finds the damage, and activating the damaged
        # version is refused without touching what is active (docs/spec.md §12).
        db, victim = self._store_with_altered_dictionary(alter_active=False)
        rc, out, err = bb.run_roomcatd(["--db", db, "--check-store"], timeout=60)
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")
        self.assertIn(victim, out + err)
        s = self.start(db=db)
        before = s.stub.GetServerInfo(bb.service_pb2.GetServerInfoRequest(),
                                      timeout=bb.RPC_TIMEOUT).active_dictionary
        err = self.call_error(s.stub.ActivateDictionary,
                              bb.service_pb2.ActivateDictionaryRequest(version=victim),
                              timeout=bb.RPC_TIMEOUT)
        self.assertRpcError(err, grpc.StatusCode.DATA_LOSS, victim)
        after = s.stub.GetServerInfo(bb.service_pb2.GetServerInfoRequest(),
                                     timeout=bb.RPC_TIMEOUT).active_dictionary
        self.assertEqual(after, before)

    def test_print_config_does_not_print_tokens(self):
        conf = self.work.write("tokens.conf", """
auth {
  robot_tokens { key: "robot-7" value: "very-secret-token-7" }
}
upstream_address: "127.0.0.1:1"
upstream { token: "very-secret-upstream-token" }
""")
        rc, out, err = bb.run_roomcatd(["--config", conf, "--print-config"], timeout=30)
        self.assertEqual(rc, 0, err)
        self.assertIn("robot-7", out, "the robots with tokens should still be listed")
        for secret in ("very-secret-token-7", "very-secret-upstream-token"):
            self.assertNotIn(secret, out + err)


class SessionFindings(BlackBoxTest):

    @classmethod
    def setUpClass(cls):
        cls.work = cls.class_workdir()
        cls.server = Server(cls.work).start()
        cls.v1 = bb.import_dictionary(cls.server, bb.fixture().dictionary, activate=True).version

    def setUp(self):
        self.before = bb.store_snapshot(self.server)

    def tearDown(self):
        self.assertStoreUnchanged(self.server, self.before)

    def room(self):
        return bb.fixture().shortest_room()

    def test_empty_robot_id_in_a_session(self):
        _, err = bb.session(self.server, self.room().messages(robot_id="", scans=3))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "robot_id")

    def test_empty_robot_id_in_an_upload(self):
        room = self.room()
        err = self.call_error(bb.upload, self.server,
                              room.messages(robot_id="", session_id="anon", category=room.category))
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "robot_id")

    def test_empty_robot_id_in_categorize(self):
        err = self.call_error(self.server.stub.Categorize,
                              bb.service_pb2.CategorizeRequest(
                                  session=self.room().recorded(robot_id="")),
                              timeout=bb.RPC_TIMEOUT)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "robot_id")

    def test_a_message_after_end_is_always_invalid_argument(self):
        """Whether the session is short (no LMVG) or whole, with or without
        odometry, and whatever follows `end`."""
        room = self.room()
        cases = []
        for scans in (0, 3, None):
            for keep_odometry in (True, False):
                msgs = [m for m in room.messages(scans=scans)
                        if keep_odometry or m.WhichOneof("msg") != "odometry"]
                extras = {m.WhichOneof("msg"): m for m in (msgs[0], msgs[-1], msgs[-2])}
                for kind, extra in extras.items():  # start, end, and a scan or odometry
                    cases.append((scans, keep_odometry, kind, msgs + [extra]))
        for scans, odo, kind, msgs in cases:
            with self.subTest(scans=scans, odometry=odo, after_end=kind):
                _, err = bb.session(self.server, msgs)
                self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "after", "end")

    def test_a_stream_with_no_messages_is_failed_precondition(self):
        _, err = bb.session(self.server, [])
        self.assertRpcError(err, grpc.StatusCode.FAILED_PRECONDITION, "start")

    def test_odometry_stamps_going_backwards_name_both_stamps(self):
        msgs = [m for m in self.room().messages(scans=5) if m.WhichOneof("msg") != "scan"]
        for i, m in enumerate(msgs[1:-1]):
            m.odometry.header.stamp.sec = 1700000000 + 100 * i
            m.odometry.header.stamp.nanosec = 0
        msgs[4].odometry.header.stamp.sec = 1700000111  # odometry 3 before odometry 2
        _, err = bb.session(self.server, msgs)
        self.assertRpcError(err, grpc.StatusCode.INVALID_ARGUMENT, "1700000200", "1700000111")

    def test_a_session_pinned_to_v999_says_it_does_not_exist(self):
        _, err = bb.session(self.server, self.room().messages(scans=3, version="v999"))
        self.assertIsNotNone(err)
        self.assertIn(err.code(), (grpc.StatusCode.FAILED_PRECONDITION, grpc.StatusCode.NOT_FOUND),
                      err.details())
        self.assertIn("v999", err.details())
        self.assertIn("does not exist", err.details())


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _samples(text, name):
    """{labels-dict-as-tuple: value} of a Prometheus text metric."""
    out = {}
    for line in text.splitlines():
        m = re.match(name + r"\{([^}]*)\}\s+(\S+)", line)
        if m:
            labels = tuple(sorted(re.findall(r'(\w+)="([^"]*)"', m.group(1))))
            out[labels] = float(m.group(2))
    return out


class MetricsFinding(BlackBoxTest):

    def test_a_session_whose_deadline_expires_counts_as_deadline_exceeded(self):
        work = self.workdir()
        port = _free_port()
        server = Server(work, config=bb.BASE_CONFIG +
                        f'metrics_address: "127.0.0.1:{port}"\n').start()
        bb.import_dictionary(server, bb.fixture().dictionary, activate=True)
        feeder = bb.Feeder(idle=30)
        feeder.send(bb.fixture().shortest_room().messages(scans=0)[0])  # start only
        _, err = bb.session(server, feeder, timeout=1.0)  # never ends: the deadline expires
        feeder.close()
        self.assertRpcError(err, grpc.StatusCode.DEADLINE_EXCEEDED)
        url = f"http://127.0.0.1:{port}/metrics"
        count, text = 0.0, ""
        for _ in range(50):  # the server may record the call a little later
            with urllib.request.urlopen(url, timeout=10) as r:
                text = r.read().decode()
            count = sum(v for labels, v in _samples(text, "roomcat_rpc_requests_total").items()
                        if dict(labels).get("code") == "DEADLINE_EXCEEDED"
                        and dict(labels).get("method", "").endswith("Session")
                        and "Upload" not in dict(labels).get("method", ""))
            if count >= 1:
                break
            time.sleep(0.2)
        lines = [l for l in text.splitlines() if l.startswith("roomcat_rpc_requests_total")]
        self.assertGreaterEqual(count, 1, "no Session counted as DEADLINE_EXCEEDED:\n" +
                                "\n".join(lines))


if __name__ == "__main__":
    unittest.main()
