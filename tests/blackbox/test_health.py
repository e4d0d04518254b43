"""The standard gRPC health service through the standard stubs
(grpc_health.v1, generated from proto/grpc_health/v1/health.proto):
liveness "" SERVING while the process accepts calls, readiness
"roomcat.v1.RoomCategorizer" SERVING only once a dictionary is active."""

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


class HealthTest(BlackBoxTest):

    def setUp(self):
        self.work = self.workdir()
        self.server = Server(self.work).start()

    def test_standard_stubs_do_not_shadow_grpcio(self):
        import grpc_health.v1.health_pb2 as h
        self.assertTrue(hasattr(grpc, "insecure_channel"), "grpc is not grpcio")
        self.assertEqual(h.DESCRIPTOR.package, "grpc.health.v1")

    def test_readiness_follows_activation(self):
        S = bb.health_pb2.HealthCheckResponse
        self.assertEqual(bb.health(self.server, ""), S.SERVING)
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.NOT_SERVING)
        info = bb.import_dictionary(self.server, bb.fixture().dictionary)
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.NOT_SERVING,
                         "ready with a dictionary imported but not active")
        self.server.stub.ActivateDictionary(
            bb.service_pb2.ActivateDictionaryRequest(version=info.version), timeout=bb.RPC_TIMEOUT)
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.SERVING)
        self.assertEqual(bb.health(self.server, ""), S.SERVING)
        # Restarted on the same store, it is ready at once.
        self.server.restart()
        self.assertEqual(bb.health(self.server, bb.SERVICE), S.SERVING)

    def test_watch_sends_the_current_status_then_the_change(self):
        S = bb.health_pb2.HealthCheckResponse
        stream = self.server.health.Watch(bb.health_pb2.HealthCheckRequest(service=bb.SERVICE),
                                          timeout=bb.RPC_TIMEOUT)
        self.assertEqual(next(stream).status, S.NOT_SERVING)
        bb.import_dictionary(self.server, bb.fixture().dictionary, activate=True)
        self.assertEqual(next(stream).status, S.SERVING)
        stream.cancel()

    def test_unknown_service_is_not_found(self):
        err = self.call_error(bb.health, self.server, "no.such.Service")
        self.assertRpcError(err, grpc.StatusCode.NOT_FOUND)


if __name__ == "__main__":
    unittest.main()
