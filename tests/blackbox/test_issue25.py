"""Issue 25 through the wire: a lost beam is no return whatever a driver
writes for it, and a session whose laser gives nothing is OK and says why.
Run by the blackbox_issue24_findings ctest entry."""

import unittest

import blackbox as bb
from blackbox import BlackBoxTest, Server, Workdir


def _with_ranges(messages, edit):
    for m in messages:
        if m.WhichOneof("msg") == "scan":
            edit(m.scan.ranges)
    return messages


class MissingReturns(BlackBoxTest):

    @classmethod
    def setUpClass(cls):
        bb.require()
        cls.work = Workdir()
        cls.server = Server(cls.work).start()
        bb.import_dictionary(cls.server, bb.fixture().dictionary, activate=True)

    @classmethod
    def tearDownClass(cls):
        cls.server.kill9()
        cls.work.close()

    def _final(self, messages):
        updates, err = bb.session(self.server, messages)
        self.assertIsNone(err, err and f"{err.code()} {err.details()}")
        finals = [u.final for u in updates if u.WhichOneof("msg") == "final"]
        self.assertEqual(len(finals), 1)
        return updates, finals[0]

    def test_every_seventh_range_lost_still_answers(self):
        room = bb.fixture().room(0)
        _, clean = self._final(room.messages())
        self.assertGreater(clean.lmvgs, 0)
        for bad in (float("inf"), float("nan"), float("-inf"), -1.0, 1e6):
            with self.subTest(value=bad):
                def every_seventh(ranges):
                    for i in range(0, len(ranges), 7):
                        ranges[i] = bad
                _, final = self._final(_with_ranges(room.messages(), every_seventh))
                self.assertEqual(final.lmvgs, clean.lmvgs)
                self.assertTrue(final.laser.available)
                self.assertTrue(final.fused.map_category)

    def test_a_blinded_laser_is_ok_and_says_why(self):
        room = bb.fixture().room(0)
        def blind(ranges):
            for i in range(len(ranges)):
                ranges[i] = float("inf")
        updates, final = self._final(_with_ranges(room.messages(), blind))
        self.assertEqual(final.lmvgs, 0)
        self.assertFalse(final.laser.available)
        self.assertIn("too few valid ranges", final.laser.reason)
        self.assertFalse(final.fused.map_category)
        self.assertTrue(final.fused.reason)
        warned = [w for u in updates if u.WhichOneof("msg") == "progress"
                  for w in u.progress.warnings]
        self.assertTrue(warned, "a progress message warns before the final answer")
        self.assertIn("too few valid ranges", warned[0])


if __name__ == "__main__":
    unittest.main()
