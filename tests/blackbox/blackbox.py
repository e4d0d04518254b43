"""Shared pieces of the black-box suite: real roomcatd processes on loopback,
the generated stubs, one tiny dataset and dictionary per test run, and
session messages read from the dataset's CARMEN logs.

Everything a test knows about roomcat comes from proto/ and README.md (and,
only to corrupt a store on purpose, the SQLite schema). Paths come from the
environment, set by ctest (tests/blackbox/CMakeLists.txt):
  ROOMCAT_BLACKBOX_STUBS  folder of the Python stubs generated from proto/
  ROOMCATD, ROOMCAT_CLI   the roomcatd and roomcat binaries
"""

import atexit
import gzip
import hashlib
import os
import queue
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import zlib

STUBS = os.environ.get("ROOMCAT_BLACKBOX_STUBS", "")
ROOMCATD = os.environ.get("ROOMCATD", "")
ROOMCAT_CLI = os.environ.get("ROOMCAT_CLI", "")

_IMPORT_ERROR = None
if STUBS:
    sys.path.insert(0, STUBS)
try:
    import grpc
    from google.protobuf import text_format
    from roomcat.v1 import dataset_pb2
    from roomcat.v1 import dictionary_pb2
    from roomcat.v1 import options_pb2
    from roomcat.v1 import sensor_pb2
    from roomcat.v1 import service_pb2
    from roomcat.v1 import service_pb2_grpc
    from roomcat.v1 import session_pb2
    from roomcat.v1 import training_pb2
    from grpc_health.v1 import health_pb2
    from grpc_health.v1 import health_pb2_grpc
except ImportError as e:  # reported by require()
    _IMPORT_ERROR = e

SERVICE = "roomcat.v1.RoomCategorizer"
CATEGORIES = ["living_room", "corridor", "bathroom", "kitchen", "bedroom", "toilet"]

# Every wait of the suite is bounded by one of these (seconds).
START_TIMEOUT = 60
RPC_TIMEOUT = 30
RETRAIN_TIMEOUT = 240
CLI_TIMEOUT = 300

# The server configuration every test starts from: laser tours of the tiny
# dataset (40 scans), a short drain, two compute threads (the machine's).
def config(extra="", laser=""):
    """BASE_CONFIG plus `extra` fields and `laser` fields (inside laser { })."""
    return (f"compute_threads: 2\nshutdown_grace_s: 2\nlaser {{ tour_length: 40 {laser} }}\n"
            + extra)


BASE_CONFIG = config()


def require():
    """Skips the calling module, saying why, when the suite cannot run."""
    missing = [n for n, v in (("ROOMCAT_BLACKBOX_STUBS", STUBS), ("ROOMCATD", ROOMCATD),
                              ("ROOMCAT_CLI", ROOMCAT_CLI)) if not v]
    if missing:
        raise unittest.SkipTest("black-box suite: set " + ", ".join(missing) +
                                " (ctest does; see tests/blackbox/README.md)")
    if _IMPORT_ERROR is not None:
        raise unittest.SkipTest(f"black-box suite: cannot import the stubs or grpcio from "
                                f"{STUBS}: {_IMPORT_ERROR}")
    for p in (ROOMCATD, ROOMCAT_CLI):
        if not os.access(p, os.X_OK):
            raise unittest.SkipTest(f"black-box suite: {p} is not built")


def sha256_hex(data):
    return hashlib.sha256(data).hexdigest()


# ---------------------------------------------------------------- processes


_ALL_SERVERS = []


@atexit.register
def _kill_leftover_servers():
    """A backstop: no roomcatd of the suite outlives it, even when a setUp failed."""
    for s in _ALL_SERVERS:
        if s.alive():
            s.proc.kill()
            s.proc.wait(timeout=30)


class Workdir:
    """A temporary folder; close() kills the servers made in it, then removes it."""

    def __init__(self, prefix="roomcat-bb-"):
        self.path = tempfile.mkdtemp(prefix=prefix)
        self.servers = []
        atexit.register(self.close)  # also when a setUpClass failed before its tearDown

    def file(self, name):
        return os.path.join(self.path, name)

    def write(self, name, text):
        p = self.file(name)
        with open(p, "w") as f:
            f.write(text)
        return p

    def close(self):
        for server in self.servers:
            server.kill9()
        shutil.rmtree(self.path, ignore_errors=True)


class Server:
    """One roomcatd on 127.0.0.1:0 with its own db, config and log files."""

    _count = 0

    def __init__(self, workdir, config=BASE_CONFIG, db=None, name=None):
        Server._count += 1
        self.workdir = workdir
        self.name = name or f"roomcatd{Server._count}"
        self.config = config
        self.db = db or workdir.file(self.name + ".db")
        self.proc = None
        self.channel = None
        self.address = None
        workdir.servers.append(self)
        _ALL_SERVERS.append(self)

    def args(self):
        conf = self.workdir.write(self.name + ".conf", self.config)
        return [ROOMCATD, "--listen", "127.0.0.1:0", "--db", self.db, "--config", conf]

    def start(self, timeout=START_TIMEOUT):
        self.log_path = self.workdir.file(self.name + ".log")
        log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(self.args(), stdout=subprocess.PIPE, stderr=log,
                                     stdin=subprocess.DEVNULL)
        log.close()
        lines = queue.Queue()

        def pump(out):
            try:
                for raw in out:
                    lines.put(raw.decode(errors="replace"))
            except (OSError, ValueError):  # closed by kill9()/stop()
                pass
            lines.put(None)

        threading.Thread(target=pump, args=(self.proc.stdout,), daemon=True).start()
        deadline = time.monotonic() + timeout
        while self.address is None:
            left = deadline - time.monotonic()
            if left <= 0:
                self.kill9()
                raise AssertionError(f"{self.name} did not print its address in {timeout} s; "
                                     f"log:\n{self.log()}")
            try:
                line = lines.get(timeout=min(left, 1.0))
            except queue.Empty:
                continue
            if line is None:
                rc = self.proc.wait(timeout=10)
                raise AssertionError(f"{self.name} exited {rc} before listening; log:\n"
                                     f"{self.log()}")
            m = re.match(r"roomcatd listening on (\S+)", line)
            if m:
                self.address = m.group(1)
        self.channel = grpc.insecure_channel(self.address)
        grpc.channel_ready_future(self.channel).result(timeout=timeout)
        self.stub = service_pb2_grpc.RoomCategorizerStub(self.channel)
        self.health = health_pb2_grpc.HealthStub(self.channel)
        return self

    def log(self):
        try:
            with open(self.log_path, errors="replace") as f:
                return f.read()[-6000:]
        except OSError:
            return ""

    def alive(self):
        return self.proc is not None and self.proc.poll() is None

    def _close_channel(self):
        if self.proc is not None and self.proc.poll() is not None and self.proc.stdout:
            self.proc.stdout.close()
        if self.channel is not None:
            self.channel.close()
            self.channel = None
        self.address = None

    def kill9(self):
        if self.alive():
            os.kill(self.proc.pid, signal.SIGKILL)
        if self.proc is not None:
            self.proc.wait(timeout=30)
        self._close_channel()

    def stop(self):
        """SIGTERM, then SIGKILL if it has not exited within 30 s."""
        if self.alive():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=30)
        self._close_channel()
        return self.proc.returncode if self.proc else None

    def restart(self):
        self.stop()
        return self.start()


def run_roomcatd(args, timeout=START_TIMEOUT):
    """Runs roomcatd expecting it to exit by itself; returns (rc, stdout, stderr).
    A process still running after `timeout` is killed and reported as rc None."""
    p = subprocess.Popen([ROOMCATD] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=subprocess.DEVNULL)
    try:
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out.decode(errors="replace"), err.decode(errors="replace")
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate(timeout=30)
        return None, out.decode(errors="replace"), err.decode(errors="replace")


def run_cli(args, timeout=CLI_TIMEOUT):
    r = subprocess.run([ROOMCAT_CLI] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=timeout)
    if r.returncode != 0:
        raise AssertionError(f"roomcat {' '.join(args)} exited {r.returncode}:\n"
                             f"{r.stdout.decode(errors='replace')}\n"
                             f"{r.stderr.decode(errors='replace')}")
    return r.stdout.decode(errors="replace")


# ---------------------------------------------------------------- dataset


def _stamp(t):
    sec = int(t)
    return sensor_pb2.Time(sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1000000000)


class Room:
    """A dataset room as session messages (odometry + scan per CARMEN line pair)."""

    def __init__(self, room_dir):
        self.dir = room_dir
        self.id = os.path.basename(room_dir)
        meta = dataset_pb2.RoomMetadata()
        with open(os.path.join(room_dir, "room.textproto")) as f:
            text_format.Parse(f.read(), meta, allow_unknown_field=True)
        self.category = meta.category
        self.flat_id = meta.flat_id
        self.odometry, self.scans = self._read_carmen(os.path.join(room_dir, "laser.clf.gz"))
        self.images = [os.path.join(room_dir, "images", f) for f in meta.images]

    @staticmethod
    def _read_carmen(path):
        odometry, scans = [], []
        with gzip.open(path, "rt") as f:
            for line in f:
                w = line.split()
                if not w:
                    continue
                if w[0] == "ODOM":
                    x, y, th = float(w[1]), float(w[2]), float(w[3])
                    odometry.append(sensor_pb2.Odometry(
                        header=sensor_pb2.Header(stamp=_stamp(float(w[7])), frame_id="odom"),
                        pose=sensor_pb2.Pose2D(x=x, y=y, yaw=th)))
                elif w[0] == "ROBOTLASER1":
                    # type start fov resolution max_range accuracy remission_mode n r1..rn ...
                    start, res, max_range = float(w[2]), float(w[4]), float(w[5])
                    n = int(w[8])
                    ranges = [float(r) for r in w[9:9 + n]]
                    rest = w[9 + n:]
                    nrem = int(rest[0])
                    rest = rest[1 + nrem:]
                    # laser pose (3), robot pose (3), tv rv fwd side turn, timestamp host logger
                    t = float(rest[11])
                    ranges = [float("inf") if r >= max_range else r for r in ranges]
                    scans.append(sensor_pb2.LaserScan(
                        header=sensor_pb2.Header(stamp=_stamp(t), frame_id="laser"),
                        angle_min=start, angle_max=start + (n - 1) * res, angle_increment=res,
                        scan_time=0.1, range_min=0.02, range_max=max_range, ranges=ranges))
        return odometry, scans

    def messages(self, robot_id="robot-1", session_id="", category="", version="",
                 scans=None, images=0):
        """start, (odometry, scan) pairs, `images` of the room's images, end."""
        out = [session_pb2.SessionRequest(start=session_pb2.SessionStart(
            robot_id=robot_id, session_id=session_id, category=category,
            dictionary_version=version, flat_id=self.flat_id if category else ""))]
        n = len(self.scans) if scans is None else scans
        for odo, scan in list(zip(self.odometry, self.scans))[:n]:
            out.append(session_pb2.SessionRequest(odometry=odo))
            out.append(session_pb2.SessionRequest(scan=scan))
        last = out[-1].scan.header.stamp if n else None
        for i, path in enumerate(self.images[:images]):
            with open(path, "rb") as f:
                out += image_chunk_messages(f"{self.id}-{i}", payload=f.read(), stamp=last,
                                            chunk_bytes=16 * 1024)
        out.append(session_pb2.SessionRequest(end=session_pb2.SessionEnd()))
        return out

    def recorded(self, robot_id="robot-1", session_id="", category=""):
        return session_pb2.RecordedSession(
            start=session_pb2.SessionStart(robot_id=robot_id, session_id=session_id,
                                           category=category),
            scans=self.scans, odometry=self.odometry)


def png_bytes(width=8, height=8, rgb=(200, 120, 40)):
    """A valid RGB8 PNG, written by hand (zlib + CRCs)."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff))
    rows = b"".join(b"\x00" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def image_chunk_messages(image_id, payload=None, raw=None, fmt="png", stamp=None,
                         total_bytes=None, chunk_bytes=None):
    """An image as ImageChunk session messages: a first chunk with the metadata
    (payload bytes empty), then the bytes."""
    if raw is not None:
        meta = sensor_pb2.Image(raw=raw)
        data = raw.data
        meta.raw.data = b""
    else:
        meta = sensor_pb2.Image(encoded=sensor_pb2.EncodedImage(format=fmt))
        data = payload
    if stamp is not None:
        meta.header.stamp.CopyFrom(stamp)
    step = chunk_bytes or max(1, len(data))
    pieces = [data[i:i + step] for i in range(0, len(data), step)] or [b""]
    out = []
    offset = 0
    for i, piece in enumerate(pieces):
        c = sensor_pb2.ImageChunk(image_id=image_id, offset=offset, data=piece,
                                  last=(i == len(pieces) - 1))
        if i == 0:
            c.metadata.CopyFrom(meta)
            c.total_bytes = len(data) if total_bytes is None else total_bytes
        offset += len(piece)
        out.append(session_pb2.SessionRequest(image_chunk=c))
    return out


class Fixture:
    """One tiny dataset (12 procedural rooms, 2 per category, 40-scan tours,
    generated images) and one dictionary trained on it (2 images per room),
    made once per process with the roomcat CLI."""

    def __init__(self):
        self.work = Workdir("roomcat-bb-fixture-")
        t0 = time.monotonic()
        self.dataset = self.work.file("dataset")
        run_cli(["dataset", "build", "--preset", "procedural", "--seed", "3",
                 "--rooms-per-category", "2", "--scans-per-tour", "40", "--images", "generated",
                 "--threads", "2", "--out", self.dataset])
        dict_path = self.work.file("dictionary.pb")
        run_cli(["train", "--dataset", self.dataset, "--threads", "2", "--max-images-per-room",
                 "2", "--out", dict_path])
        with open(dict_path, "rb") as f:
            self.dictionary = f.read()
        rooms_dir = os.path.join(self.dataset, "rooms")
        self.rooms = [Room(os.path.join(rooms_dir, d)) for d in sorted(os.listdir(rooms_dir))]
        self.seconds = time.monotonic() - t0

    def dictionary_variant(self, edit):
        """The dictionary's bytes after `edit(dictionary_pb2.Dictionary)`."""
        d = dictionary_pb2.Dictionary()
        d.ParseFromString(self.dictionary)
        edit(d)
        return d.SerializeToString(deterministic=True)

    def room(self, i=0):
        return self.rooms[i % len(self.rooms)]

    def shortest_room(self):
        return min(self.rooms, key=lambda r: len(r.scans))


_fixture = None


def fixture():
    global _fixture
    if _fixture is None:
        _fixture = Fixture()
    return _fixture


# ---------------------------------------------------------------- calls


def import_chunks(data, sha=None, chunk=64 * 1024, last=True, gap=False):
    sha = sha256_hex(data) if sha is None else sha
    pieces = [data[i:i + chunk] for i in range(0, len(data), chunk)]
    out, offset = [], 0
    for i, piece in enumerate(pieces):
        c = dictionary_pb2.DictionaryChunk(data=piece, offset=offset + (7 if gap and i == 1 else 0),
                                           last=last and i == len(pieces) - 1)
        if i == 0:
            c.info.content_sha256 = sha
        out.append(c)
        offset += len(piece)
    return out


def import_dictionary(server, data, activate=False):
    info = server.stub.ImportDictionary(iter(import_chunks(data)), timeout=RPC_TIMEOUT)
    if activate:
        server.stub.ActivateDictionary(service_pb2.ActivateDictionaryRequest(
            version=info.version), timeout=RPC_TIMEOUT)
    return info


def export_dictionary(server, version):
    data = b""
    first = None
    for c in server.stub.ExportDictionary(service_pb2.ExportDictionaryRequest(version=version),
                                          timeout=RPC_TIMEOUT):
        if first is None:
            first = c
        data += c.data
    return first, data


def session(server, messages, timeout=RPC_TIMEOUT, metadata=None):
    """Runs one Session stream; returns (updates, error or None)."""
    updates = []
    try:
        for u in server.stub.Session(iter(messages), timeout=timeout, metadata=metadata):
            updates.append(u)
        return updates, None
    except grpc.RpcError as e:
        return updates, e


def upload(server, messages, timeout=RPC_TIMEOUT, metadata=None):
    return server.stub.UploadSession(iter(messages), timeout=timeout, metadata=metadata)


def retrain(server, timeout=RETRAIN_TIMEOUT, **kw):
    """Runs Retrain to its end; returns the progress messages."""
    return list(server.stub.Retrain(training_pb2.RetrainRequest(**kw), timeout=timeout))


def health(server, service=""):
    return server.health.Check(health_pb2.HealthCheckRequest(service=service),
                               timeout=RPC_TIMEOUT).status


def store_snapshot(server):
    """What the store looks like through the wire: every listed version's
    info, the active version as ListDictionaries, GetDictionary("") and
    GetServerInfo see it."""
    lst = server.stub.ListDictionaries(service_pb2.ListDictionariesRequest(),
                                       timeout=RPC_TIMEOUT)
    info = server.stub.GetServerInfo(service_pb2.GetServerInfoRequest(), timeout=RPC_TIMEOUT)
    versions = []
    for d in lst.dictionaries:
        got = server.stub.GetDictionary(service_pb2.GetDictionaryRequest(version=d.version),
                                        timeout=RPC_TIMEOUT)
        versions.append((d.SerializeToString(deterministic=True),
                         got.SerializeToString(deterministic=True)))
    try:
        active = server.stub.GetDictionary(service_pb2.GetDictionaryRequest(),
                                           timeout=RPC_TIMEOUT).version
    except grpc.RpcError:
        active = None
    return {"versions": versions, "active_version": lst.active_version,
            "server_info_active": info.active_dictionary, "get_active": active}


class BlackBoxTest(unittest.TestCase):
    """Assertions shared by the suite's test cases."""

    maxDiff = 4000

    def workdir(self):
        """A Workdir for this test, closed when it ends (its servers killed,
        its folder removed), whether it passed, failed or errored."""
        work = Workdir()
        self.addCleanup(work.close)
        return work

    @classmethod
    def class_workdir(cls):
        """A Workdir for the whole class, closed after its last test (or when
        setUpClass fails part-way)."""
        work = Workdir()
        cls.addClassCleanup(work.close)
        return work

    def assertRpcError(self, error, code, *needles):
        """`error` is a grpc.RpcError with `code` whose message contains every needle."""
        self.assertIsNotNone(error, f"expected {code.name}, the call succeeded")
        self.assertIsInstance(error, grpc.RpcError)
        self.assertEqual(error.code(), code, f"message: {error.details()!r}")
        for n in needles:
            self.assertIn(n.lower(), (error.details() or "").lower(),
                          f"the {code.name} message does not name {n!r}")

    def call_error(self, fn, *args, **kw):
        try:
            fn(*args, **kw)
        except grpc.RpcError as e:
            return e
        return None

    def assertSessionWorks(self, server, room=None, busy_wait=0, **kw):
        """A normal session gets its final answer. With busy_wait > 0, a
        RESOURCE_EXHAUSTED ("retry later") is retried for up to busy_wait
        seconds, as a client would after sessions it cancelled or whose
        deadline expired (their slots are freed when the server notices)."""
        room = room or fixture().shortest_room()
        kw.setdefault("images", 1)
        give_up = time.monotonic() + busy_wait
        while True:
            updates, err = session(server, room.messages(**kw))
            if (err is None or err.code() != grpc.StatusCode.RESOURCE_EXHAUSTED
                    or time.monotonic() > give_up):
                break
            time.sleep(0.2)
        self.assertIsNone(err, f"a normal session failed: {err and err.code()} "
                               f"{err and err.details()}")
        finals = [u for u in updates if u.WhichOneof("msg") == "final"]
        self.assertEqual(len(finals), 1, f"updates: {updates}")
        self.assertTrue(finals[0].final.fused.map_category)
        return finals[0].final

    def assertStoreUnchanged(self, server, before):
        self.assertEqual(store_snapshot(server), before, "the store changed")
        self.assertSessionWorks(server)


class Feeder:
    """A request iterator fed by the test: send() messages, close() to end the
    stream. A feeder left open ends itself after `idle` seconds (the call is
    then cancelled by grpcio), so no stream can hang the suite."""

    def __init__(self, idle=120):
        self.q = queue.Queue()
        self.idle = idle

    def __iter__(self):
        return self

    def __next__(self):
        try:
            m = self.q.get(timeout=self.idle)
        except queue.Empty:
            raise StopIteration
        if m is None:
            raise StopIteration
        return m

    def send(self, *messages):
        for m in messages:
            self.q.put(m)

    def close(self):
        self.q.put(None)


def call_in_thread(fn, *args, **kw):
    """Runs fn in a daemon thread; returns a function that waits for it (with a
    timeout) and returns (result, grpc error or None)."""
    box = {}

    def run():
        try:
            r = fn(*args, **kw)
            if hasattr(r, "__iter__") and not isinstance(r, (bytes, str)) and \
                    not hasattr(r, "SerializeToString"):
                r = list(r)
            box["result"] = r
        except grpc.RpcError as e:
            box["error"] = e
        except Exception as e:  # noqa: BLE001 -- reported by the waiter
            box["exception"] = e

    t = threading.Thread(target=run, daemon=True)
    t.start()

    def wait(timeout=RPC_TIMEOUT * 2):
        t.join(timeout)
        if t.is_alive():
            raise AssertionError(f"call did not end within {timeout} s")
        if "exception" in box:
            raise box["exception"]
        return box.get("result"), box.get("error")

    return wait
