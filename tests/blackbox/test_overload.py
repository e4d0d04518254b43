"""A small overload run on loopback: 8 concurrent Session streams (each 40
scans and 2 images) with 3 s deadlines, twice, against a server with one
compute thread; once with a short compute queue (mostly RESOURCE_EXHAUSTED),
once with a long one (deadlines expire). Every stream must end with OK,
RESOURCE_EXHAUSTED or DEADLINE_EXCEEDED (never another code, never a hang);
a RESOURCE_EXHAUSTED names the capacity or the limit; afterwards the server
is healthy and answers a session. Bounded: each call has its deadline and
every join and retry a timeout."""

import threading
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


STREAMS = 8
DEADLINE_S = 3.0


class OverloadTest(BlackBoxTest):

    def setUp(self):
        self.work = self.workdir()
        self.server = None

    def serve(self, max_queued_tasks):
        self.server = Server(self.work, config=f"""
compute_threads: 1
max_queued_tasks: {max_queued_tasks}
shutdown_grace_s: 2
laser {{ tour_length: 40 }}
""").start()
        bb.import_dictionary(self.server, bb.fixture().dictionary, activate=True)

    def wave(self):
        rooms = sorted(bb.fixture().rooms, key=lambda r: -len(r.scans))
        results = [None] * STREAMS

        def run(i):
            room = rooms[i % len(rooms)]
            updates, err = bb.session(self.server, room.messages(robot_id=f"load-{i}", images=2),
                                      timeout=DEADLINE_S)
            results[i] = (grpc.StatusCode.OK, "") if err is None else (err.code(), err.details())

        threads = [threading.Thread(target=run, args=(i,), daemon=True) for i in range(STREAMS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(DEADLINE_S + 30)
            self.assertFalse(t.is_alive(), "a Session stream did not end after its deadline")
        return results

    def overload(self):
        allowed = {grpc.StatusCode.OK, grpc.StatusCode.RESOURCE_EXHAUSTED,
                   grpc.StatusCode.DEADLINE_EXCEEDED}
        seen = []
        for _ in range(2):
            seen += self.wave()
        for code, text in seen:
            self.assertIn(code, allowed, f"{code.name}: {text!r}")
            if code == grpc.StatusCode.RESOURCE_EXHAUSTED:
                # README: "at capacity (compute queue full): retry later", admission
                # ("at capacity", the estimate, "retry in N s" or "retry in a few
                # seconds"), or a session limit.
                capacity = "at capacity" in text and ("retry later" in text or "retry in" in text)
                limit = "max_active_sessions" in text
                self.assertTrue(capacity or limit, f"RESOURCE_EXHAUSTED names no limit: {text!r}")
        counts = {}
        for code, _ in seen:
            counts[code.name] = counts.get(code.name, 0) + 1
        print(f"\noverload: {counts}", flush=True)
        S = bb.health_pb2.HealthCheckResponse
        self.assertEqual(bb.health(self.server, ""), S.SERVING)
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.SERVING)
        # Tasks of streams whose deadline expired still run to their end (README,
        # known gaps) and may hold their session until then: retry "retry later"
        # answers for a bounded time, as a client would.
        self.assertSessionWorks(self.server, busy_wait=120)

    def test_a_short_queue_refuses_cleanly(self):
        self.serve(max_queued_tasks=4)
        self.overload()

    def test_a_long_queue_lets_deadlines_expire_cleanly(self):
        self.serve(max_queued_tasks=256)
        self.overload()


if __name__ == "__main__":
    unittest.main()
