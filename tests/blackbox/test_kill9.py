"""The kill -9 matrix: roomcatd is killed with SIGKILL during Retrain,
ImportDictionary (mid-stream), UploadSession and ActivateDictionary, then
restarted on the same database. The store must be consistent: every listed
version is complete and exports with its sha256, the active version is one
that existed, an upload is either fully there or absent, and the server
serves again."""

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


class Kill9Matrix(BlackBoxTest):

    def setUp(self):
        self.work = self.workdir()
        self.server = Server(self.work).start()
        self.v1 = bb.import_dictionary(self.server, bb.fixture().dictionary, activate=True).version

    def versions(self):
        lst = self.server.stub.ListDictionaries(bb.service_pb2.ListDictionariesRequest(),
                                                timeout=bb.RPC_TIMEOUT)
        return {d.version: d.content_sha256 for d in lst.dictionaries}, lst.active_version

    def assertConsistent(self, before, allowed_new=0, allowed_active=None):
        """Every version before is still there, unchanged; at most
        `allowed_new` were added; each exports completely with its sha256;
        the active version is listed (and one of `allowed_active`)."""
        versions, active = self.versions()
        for v, sha in before.items():
            self.assertEqual(versions.get(v), sha, f"version {v} changed or vanished")
        added = set(versions) - set(before)
        self.assertLessEqual(len(added), allowed_new, f"unexpected versions {added}")
        for v, sha in versions.items():
            first, data = bb.export_dictionary(self.server, v)
            self.assertEqual(bb.sha256_hex(data), sha, f"{v} exports bytes of another sha256")
            self.assertEqual(first.info.content_sha256, sha)
            d = bb.dictionary_pb2.Dictionary()
            d.ParseFromString(data)
            self.assertTrue(d.categories, f"{v} exports a dictionary without categories")
            info = self.server.stub.GetDictionary(bb.service_pb2.GetDictionaryRequest(version=v),
                                                  timeout=bb.RPC_TIMEOUT)
            self.assertEqual(info.content_sha256, sha)
        self.assertIn(active, versions, "the active version is not a listed version")
        if allowed_active is not None:
            self.assertIn(active, allowed_active)
        info = self.server.stub.GetServerInfo(bb.service_pb2.GetServerInfoRequest(),
                                              timeout=bb.RPC_TIMEOUT)
        self.assertEqual(info.active_dictionary, active)
        self.assertEqual(bb.health(self.server, bb.SERVICE),
                         bb.health_pb2.HealthCheckResponse.SERVING)
        self.assertSessionWorks(self.server)
        return versions, active

    def kill_and_restart(self):
        self.server.kill9()
        self.server.start()

    def test_kill_during_retrain(self):
        """Killed at the first progress message, in the middle, and at the
        last one before the new version is stored and activated."""
        for i, room in enumerate(bb.fixture().rooms):
            bb.upload(self.server, room.messages(session_id=f"k-{i}", category=room.category,
                                                 images=2), timeout=120)
        versions, _ = self.versions()
        # "fusion" is the last stage before "store" (training.proto).
        for stage in ("load", "vision dictionary", "fusion"):
            with self.subTest(killed_at=stage):
                it = self.server.stub.Retrain(
                    bb.training_pb2.RetrainRequest(from_scratch=True, activate=True),
                    timeout=bb.RETRAIN_TIMEOUT)
                seen = []
                for p in it:  # until the stage is reached (the stream ends by itself otherwise)
                    seen.append(p.stage)
                    if p.stage == stage:
                        break
                self.assertIn(stage, seen, "the retrain never reported the stage")
                self.kill_and_restart()
                versions, _ = self.assertConsistent(versions, allowed_new=1)
        # No retrain is left "running" after the restarts: a new one completes.
        done = bb.retrain(self.server, from_scratch=True, activate=True)
        self.assertTrue(done[-1].new_version)
        self.assertConsistent(versions, allowed_new=1, allowed_active={done[-1].new_version})

    def test_kill_during_import_mid_stream(self):
        before, _ = self.versions()
        data = bb.fixture().dictionary_variant(lambda d: setattr(d, "laser_weight", 0.3))
        chunks = bb.import_chunks(data, chunk=max(1, len(data) // 4))
        self.assertGreater(len(chunks), 2)
        feeder = bb.Feeder(idle=60)
        wait = bb.call_in_thread(self.server.stub.ImportDictionary, feeder,
                                 timeout=bb.RPC_TIMEOUT)
        feeder.send(*chunks[:2])  # half of it, never the last chunk
        time.sleep(0.5)           # let the server read them (not a timing assertion)
        self.kill_and_restart()
        feeder.close()
        _, err = wait()
        self.assertIsNotNone(err, "the import succeeded without its last chunk")
        self.assertConsistent(before, allowed_new=0, allowed_active={self.v1})
        # The same import, whole, now stores a new version.
        info = bb.import_dictionary(self.server, data)
        self.assertEqual(info.content_sha256, bb.sha256_hex(data))

    def _upload_messages(self, session_id):
        room = bb.fixture().room(1)
        return room, room.messages(robot_id="robot-k", session_id=session_id,
                                   category=room.category)

    def test_kill_during_upload_mid_stream(self):
        before, _ = self.versions()
        room, msgs = self._upload_messages("kill-upload-1")
        feeder = bb.Feeder(idle=60)
        wait = bb.call_in_thread(self.server.stub.UploadSession, feeder, timeout=120)
        feeder.send(*msgs[:len(msgs) // 2])  # no end
        time.sleep(0.5)
        self.kill_and_restart()
        feeder.close()
        _, err = wait()
        self.assertIsNotNone(err, "the upload succeeded without its end")
        self.assertConsistent(before, allowed_new=0, allowed_active={self.v1})
        # Absent: the same session uploads now, whole.
        r = bb.upload(self.server, msgs, timeout=120)
        self.assertEqual(r.session.session_id, "kill-upload-1")
        self.assertEqual(r.session.scans, len(room.scans))

    def test_kill_right_after_an_upload_ends(self):
        before, _ = self.versions()
        room, msgs = self._upload_messages("kill-upload-2")
        feeder = bb.Feeder(idle=60)
        wait = bb.call_in_thread(self.server.stub.UploadSession, feeder, timeout=120)
        feeder.send(*msgs)
        feeder.close()
        time.sleep(0.05)
        self.kill_and_restart()
        first, _ = wait()
        self.assertConsistent(before, allowed_new=0, allowed_active={self.v1})
        # Either fully there (the id is taken) or absent (it uploads whole now).
        try:
            r = bb.upload(self.server, msgs, timeout=120)
            self.assertEqual(r.session.scans, len(room.scans))
            stored = "absent, uploaded again"
        except grpc.RpcError as e:
            self.assertEqual(e.code(), grpc.StatusCode.ALREADY_EXISTS, e.details())
            stored = "there"
        if first is not None:
            self.assertEqual(stored, "there", "an upload acknowledged before the kill was lost")

    def test_kill_during_activate(self):
        data = bb.fixture().dictionary_variant(lambda d: setattr(d, "laser_weight", 0.4))
        v2 = bb.import_dictionary(self.server, data).version
        for delay in (0.0, 0.01, 0.1):
            before, active_before = self.versions()
            wait = bb.call_in_thread(self.server.stub.ActivateDictionary,
                                     bb.service_pb2.ActivateDictionaryRequest(
                                         version=v2 if active_before != v2 else self.v1),
                                     timeout=bb.RPC_TIMEOUT)
            time.sleep(delay)
            self.kill_and_restart()
            wait()
            self.assertConsistent(before, allowed_new=0, allowed_active={self.v1, v2})


if __name__ == "__main__":
    unittest.main()
