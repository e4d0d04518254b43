"""Issue 24's remaining findings, through the wire: roles, session ids unique
per robot, reflection v1, a damaged page and a damaged stored session.
Run by the blackbox_issue24_findings ctest entry."""

import os
import sqlite3
import unittest

import blackbox as bb
from blackbox import BlackBoxTest, Server

import grpc

TOKENS = {"robot-a": "token-of-robot-a", "robot-b": "token-of-robot-b"}
OPERATOR = "token-of-the-operator"


def _as(robot=None):
    token = OPERATOR if robot is None else TOKENS[robot]
    return (("authorization", "Bearer " + token),)


class RolesAndSessionIds(BlackBoxTest):

    @classmethod
    def setUpClass(cls):
        bb.require()
        cls.work = cls.class_workdir()
        conf = bb.BASE_CONFIG + "auth {\n" + "".join(
            f'  robot_tokens {{ key: "{k}" value: "{v}" }}\n' for k, v in TOKENS.items()) + (
            f'  operator_tokens {{ key: "ops" value: "{OPERATOR}" }}\n') + "}\n"
        cls.server = Server(cls.work, config=conf).start()

    def test_a_robot_token_cannot_change_the_model_of_every_robot(self):
        err = self.call_error(self.server.stub.ImportDictionary,
                              iter(bb.import_chunks(bb.fixture().dictionary)),
                              timeout=bb.RPC_TIMEOUT, metadata=_as("robot-a"))
        self.assertRpcError(err, grpc.StatusCode.PERMISSION_DENIED, "operator")
        listed = self.server.stub.ListDictionaries(bb.service_pb2.ListDictionariesRequest(),
                                                   timeout=bb.RPC_TIMEOUT, metadata=_as())
        self.assertEqual(len(listed.dictionaries), 0, "nothing was stored")
        info = self.server.stub.ImportDictionary(iter(bb.import_chunks(bb.fixture().dictionary)),
                                                 timeout=bb.RPC_TIMEOUT, metadata=_as())
        err = self.call_error(self.server.stub.ActivateDictionary,
                              bb.service_pb2.ActivateDictionaryRequest(version=info.version),
                              timeout=bb.RPC_TIMEOUT, metadata=_as("robot-b"))
        self.assertRpcError(err, grpc.StatusCode.PERMISSION_DENIED, "operator")

    def test_session_ids_are_unique_per_robot_not_globally(self):
        room = bb.fixture().room(0)
        for robot in ("robot-a", "robot-b"):
            with self.subTest(robot=robot):
                bb.upload(self.server, room.messages(robot_id=robot, session_id="sec-4",
                                                     category=room.category, images=1),
                          metadata=_as(robot))
        err = self.call_error(bb.upload, self.server,
                              room.messages(robot_id="robot-a", session_id="sec-4",
                                            category=room.category, images=1),
                              metadata=_as("robot-a"))
        self.assertRpcError(err, grpc.StatusCode.ALREADY_EXISTS, "sec-4")


class ReflectionV1(BlackBoxTest):

    def test_reflection_v1_lists_the_service(self):
        bb.require()
        from grpc_reflection.v1 import reflection_pb2, reflection_pb2_grpc
        work = self.workdir()
        server = Server(work).start()
        stub = reflection_pb2_grpc.ServerReflectionStub(server.channel)
        answers = list(stub.ServerReflectionInfo(
            iter([reflection_pb2.ServerReflectionRequest(list_services=""),
                  reflection_pb2.ServerReflectionRequest(
                      file_containing_symbol="roomcat.v1.RoomCategorizer")]),
            timeout=bb.RPC_TIMEOUT))
        names = [s.name for s in answers[0].list_services_response.service]
        self.assertIn("roomcat.v1.RoomCategorizer", names)
        self.assertIn("grpc.reflection.v1.ServerReflection", names)
        self.assertGreater(len(answers[1].file_descriptor_response.file_descriptor_proto), 0)


class DamagedStores(BlackBoxTest):

    def setUp(self):
        bb.require()
        self.work = self.workdir()

    def _store_with_sessions(self):
        db = self.work.file("store.db")
        s = Server(self.work, db=db).start()
        bb.import_dictionary(s, bb.fixture().dictionary, activate=True)
        for i, room in enumerate(bb.fixture().rooms):
            bb.upload(s, room.messages(session_id=f"d-{i}", category=room.category, images=2),
                      timeout=120)
        s.stop()
        return db

    def test_garbage_over_a_middle_page_exits_2(self):
        db = self._store_with_sessions()
        size = os.path.getsize(db)
        self.assertGreater(size, 64 * 4096, "the store should span many pages")
        with open(db, "r+b") as f:
            f.seek((size // 2) // 4096 * 4096)
            f.write(os.urandom(4096))
        rc, out, err = bb.run_roomcatd(["--listen", "127.0.0.1:0", "--db", db], timeout=30)
        self.assertEqual(rc, 2, f"stdout {out!r} stderr {err[-2000:]!r}")

    def test_a_stored_session_with_flipped_bytes_is_never_learned(self):
        db = self._store_with_sessions()
        with sqlite3.connect(db) as c:
            (blob,) = c.execute("SELECT recorded FROM training_sessions WHERE session_id = 'd-3'"
                                ).fetchone()
            damaged = bytearray(blob)
            for i in range(len(damaged) // 2, len(damaged) // 2 + 16):
                damaged[i] ^= 0x5A
            c.execute("UPDATE training_sessions SET recorded = ? WHERE session_id = 'd-3'",
                      (bytes(damaged),))
        s = Server(self.work, db=db).start()
        try:
            done = bb.retrain(s, from_scratch=True, activate=False)
            n = len(bb.fixture().rooms)
            self.assertIn(f"trained on {n - 1} sessions", done[-1].message)
            self.assertIn("d-3", s.log())
        finally:
            s.kill9()


if __name__ == "__main__":
    unittest.main()
