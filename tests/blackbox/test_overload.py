"""A small overload run on loopback: 8 concurrent Session streams with short
deadlines against a server with one compute thread and a short queue. Every
stream must end with OK, RESOURCE_EXHAUSTED or DEADLINE_EXCEEDED (never
another code, never a hang); a RESOURCE_EXHAUSTED names the capacity or the
limit; afterwards the server is healthy and answers a session. Bounded: 8
streams, 2 waves, each call with its deadline and every join with a timeout."""

import re
import threading
import unittest

import blackbox as bb
from blackbox import BlackBoxTest, Server, Workdir

grpc = None


def setUpModule():
    global grpc
    bb.require()
    import grpc as _grpc
    grpc = _grpc
    bb.fixture()


STREAMS = 8
DEADLINE_S = 3.0


class OverloadTest(BlackBoxTest):

    def setUp(self):
        self.work = Workdir()
        self.server = Server(self.work, config="""
compute_threads: 1
max_queued_tasks: 2
shutdown_grace_s: 2
laser { tour_length: 40 }
session_limits { max_active_sessions: 6 }
""").start()
        bb.import_dictionary(self.server, bb.fixture().dictionary, activate=True)

    def tearDown(self):
        self.server.kill9()
        self.work.close()

    def wave(self):
        rooms = sorted(bb.fixture().rooms, key=lambda r: -len(r.scans))
        results = [None] * STREAMS

        def run(i):
            room = rooms[i % len(rooms)]
            updates, err = bb.session(self.server, room.messages(robot_id=f"load-{i}"),
                                      timeout=DEADLINE_S)
            results[i] = (grpc.StatusCode.OK, "") if err is None else (err.code(), err.details())

        threads = [threading.Thread(target=run, args=(i,), daemon=True) for i in range(STREAMS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(DEADLINE_S + 30)
            self.assertFalse(t.is_alive(), "a Session stream did not end after its deadline")
        return results

    def test_overload_ends_every_stream_cleanly(self):
        allowed = {grpc.StatusCode.OK, grpc.StatusCode.RESOURCE_EXHAUSTED,
                   grpc.StatusCode.DEADLINE_EXCEEDED}
        seen = []
        for _ in range(2):
            seen += self.wave()
        for code, text in seen:
            self.assertIn(code, allowed, f"{code.name}: {text!r}")
            if code == grpc.StatusCode.RESOURCE_EXHAUSTED:
                # README: "at capacity: retry later" (the server says "roomcatd is at
                # capacity (compute queue full): retry later"), or the session limit.
                capacity = "at capacity" in text and "retry later" in text
                limit = "max_active_sessions" in text and re.search(r"\b6\b", text)
                self.assertTrue(capacity or limit, f"RESOURCE_EXHAUSTED names no limit: {text!r}")
        counts = {}
        for code, _ in seen:
            counts[code.name] = counts.get(code.name, 0) + 1
        print(f"\noverload: {counts}", flush=True)
        S = bb.health_pb2.HealthCheckResponse
        self.assertEqual(bb.health(self.server, ""), S.SERVING)
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.SERVING)
        updates, err = bb.session(self.server, bb.fixture().shortest_room().messages(), timeout=120)
        self.assertIsNone(err, err and f"{err.code()} {err.details()}")


if __name__ == "__main__":
    unittest.main()
