"""The stubs generated from proto/ at build time (target roomcat_python_stubs,
folder build/python), imported once with a message that says where they come
from when they are not on sys.path."""

try:
    import grpc
    from grpc_health.v1 import health_pb2, health_pb2_grpc
    from roomcat.v1 import dataset_pb2, sensor_pb2, service_pb2, service_pb2_grpc, session_pb2
except ImportError as e:  # pragma: no cover -- the message is the point
    raise ImportError(
        f"roomcat_client needs grpcio (Debian: python3-grpcio) and the stubs generated "
        f"from proto/ (cmake --build build --target roomcat_python, then "
        f"PYTHONPATH=build/python): {e}") from e

SERVICE = "roomcat.v1.RoomCategorizer"

__all__ = ["grpc", "health_pb2", "health_pb2_grpc", "dataset_pb2", "sensor_pb2", "service_pb2",
           "service_pb2_grpc", "session_pb2", "SERVICE"]
