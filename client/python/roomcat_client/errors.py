"""The one exception the client raises for a failed call."""

from roomcat_client._stubs import grpc


class RoomcatError(Exception):
    """A call to roomcatd failed.

    code     grpc.StatusCode (e.g. PERMISSION_DENIED, INVALID_ARGUMENT)
    details  roomcatd's message, as it sent it (README "Bad input" says what
             each one names)
    rpc      the call that failed, e.g. "Session"
    """

    def __init__(self, code, details, rpc=""):
        self.code = code
        self.details = details or ""
        self.rpc = rpc
        where = f"{rpc}: " if rpc else ""
        super().__init__(f"{where}{code.name}: {self.details}")

    @classmethod
    def from_rpc_error(cls, error, rpc, address):
        """A RoomcatError for a grpc.RpcError; an unreachable server says so
        and names the address, whatever timer noticed it first."""
        code = error.code()
        details = error.details() or ""
        if code == grpc.StatusCode.UNAVAILABLE:
            details = f"cannot reach roomcatd at {address} ({details})"
        elif code == grpc.StatusCode.DEADLINE_EXCEEDED:
            details = (f"the call's deadline passed before roomcatd at {address} answered "
                       f"({details}): allow more with timeout=")
        return cls(code, details, rpc)
