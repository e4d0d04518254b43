"""roomcat_client: stream a room to roomcatd from Python.

    import roomcat_client as rc
    room = rc.read_room("rooms/rooms/ki-001")        # or rc.Room(ranges=..., ...)
    with rc.Client("127.0.0.1:50051", token=None) as client:
        result = client.categorize(room, robot_id="robot-1")
    print(result.final.fused.probabilities)

Needs grpcio and the stubs generated from proto/ at build time
(client/python/README.md).
"""

from roomcat_client import ros
from roomcat_client.answers import Answer, Distribution, SessionResult
from roomcat_client.client import Client, LiveSession
from roomcat_client.dataset import DatasetError, read_room, room_dirs
from roomcat_client.errors import RoomcatError
from roomcat_client.room import Room

__all__ = ["Answer", "Client", "DatasetError", "Distribution", "LiveSession", "Room",
           "RoomcatError", "SessionResult", "read_room", "room_dirs", "ros"]
