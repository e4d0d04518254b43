#!/usr/bin/env python3
"""End to end (issue 26 item 3): a room exported as a ROS 1 bag is played by
`rosbag play` into roomcat_ros_bridge against a roomcatd on loopback, and the
bridge's final published answer must equal `roomcat categorize` of the same
room on the same dictionary (fused, laser and vision within 1e-6, same LMVG
and image counts). Then the same visit again with roomcatd killed (-9) and
restarted mid-visit: the bridge publishes an ERROR state, streams the visit
again, and its final answer is still the same.

Run by ctest (tests/client/ros/CMakeLists.txt), which passes the binaries:
  bridge_e2e_test.py ROOMCATD ROOMCAT BRIDGE PROBE REFERENCE
Exit 77 (skipped) when roscore or rosbag is not installed. Every wait is
bounded (ROOMCAT_ROS_E2E_TIMEOUT, default 300 s each); a loaded 2-core machine
only makes it slower. ROOMCAT_ROS_E2E_KEEP=1 keeps the work folder.
"""

import gzip
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client

TIMEOUT = float(os.environ.get("ROOMCAT_ROS_E2E_TIMEOUT", "300"))
PLAY_RATE = os.environ.get("ROOMCAT_ROS_E2E_RATE", "4")
TOLERANCE = 1e-6
SERVER_CONFIG = "compute_threads: 2\nshutdown_grace_s: 2\nlaser { tour_length: 40 }\n"


def log(msg):
    print(f"[ros-e2e +{time.monotonic() - T0:6.1f}s] {msg}", flush=True)


def fail(msg):
    log("FAIL: " + msg)
    sys.exit(1)


T0 = time.monotonic()


def free_port():
    # The port is free now; roscore binds it a moment later (no fixed port).
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Procs:
    """Every process started, killed at exit (process groups, so roscore's
    rosmaster and rosout go too)."""

    def __init__(self):
        self.procs = []

    def start(self, name, args, logdir, env, **kw):
        out = open(os.path.join(logdir, name + ".log"), "ab")
        p = subprocess.Popen(args, env=env, stderr=out, start_new_session=True,
                             stdout=kw.pop("stdout", out), **kw)
        p.log_path = out.name
        self.procs.append(p)
        return p

    def kill(self, p, sig=signal.SIGKILL):
        if p.poll() is None:
            try:
                os.killpg(p.pid, sig)
            except ProcessLookupError:
                pass
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)

    def stop_all(self):
        for p in reversed(self.procs):
            if p.stdin:
                p.stdin.close()  # the probe ends at the end of its input
            self.kill(p, signal.SIGINT if p.poll() is None else signal.SIGKILL)


def tail(path, n=4000):
    try:
        with open(path, errors="replace") as f:
            return f.read()[-n:]
    except OSError:
        return ""


def run(args, env, what, timeout=TIMEOUT):
    t = time.monotonic()
    r = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        fail(f"{what} exited {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    log(f"{what}: {time.monotonic() - t:.1f} s")
    return r.stdout


def start_roomcatd(procs, roomcatd, work, env, listen="127.0.0.1:0", name="roomcatd"):
    conf = os.path.join(work, "roomcatd.conf")
    with open(conf, "w") as f:
        f.write(SERVER_CONFIG)
    p = procs.start(name, [roomcatd, "--listen", listen, "--db", os.path.join(work, "store.db"),
                           "--config", conf], work, env, stdout=subprocess.PIPE,
                    stdin=subprocess.DEVNULL)
    found = []
    done = threading.Event()

    def pump():
        for raw in p.stdout:
            m = re.match(r"roomcatd listening on (\S+)", raw.decode(errors="replace"))
            if m and not found:
                found.append(m.group(1))
                done.set()
        done.set()  # exited
    threading.Thread(target=pump, daemon=True).start()
    if not done.wait(TIMEOUT) or not found:
        fail(f"{name} did not listen in {TIMEOUT} s:\n{tail(p.log_path)}")
    return p, found[0]


def wait_master(uri):
    deadline = time.monotonic() + TIMEOUT
    master = xmlrpc.client.ServerProxy(uri)
    while time.monotonic() < deadline:
        try:
            code, _, _ = master.getPid("/roomcat_ros_e2e")
            if code == 1:
                return
        except (OSError, xmlrpc.client.Error):
            pass
        time.sleep(0.2)
    fail(f"roscore at {uri} did not answer in {TIMEOUT} s")


class Probe:
    """bridge_probe: one command per line, one answer line each."""

    def __init__(self, procs, binary, work, env):
        self.p = procs.start("probe", [binary, "--timeout", str(TIMEOUT)], work, env,
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def ask(self, command, expect):
        self.p.stdin.write((command + "\n").encode())
        self.p.stdin.flush()
        while True:  # ROS logging shares stdout: the answer starts with "probe: "
            line = self.p.stdout.readline().decode(errors="replace")
            if not line or line.startswith("probe: "):
                break
        line = line[len("probe: "):].strip()
        if not line.startswith(expect + " "):
            fail(f"probe: '{command}' answered '{line}'; probe log:\n{tail(self.p.log_path)}")
        return line[len(expect) + 1:]


def compare(bridge, reference, what):
    for key in ("lmvgs", "images", "dictionary_version"):
        if bridge[key] != reference[key]:
            fail(f"{what}: {key} {bridge[key]} from the bridge, {reference[key]} from categorize")
    worst = 0.0
    for modality in ("laser", "vision", "fused"):
        b, r = bridge[modality], reference[modality]
        if b["available"] != r["available"] or b["map_category"] != r["map_category"]:
            fail(f"{what}: {modality} {b} from the bridge, {r} from categorize")
        if set(b["probabilities"]) != set(r["probabilities"]):
            fail(f"{what}: {modality} categories differ: {b} vs {r}")
        for c, p in r["probabilities"].items():
            d = abs(b["probabilities"][c] - p)
            worst = max(worst, d)
            if d > TOLERANCE:
                fail(f"{what}: {modality} P({c}) {b['probabilities'][c]!r} from the bridge, "
                     f"{p!r} from categorize (|diff| {d:.3g} > {TOLERANCE})")
    log(f"{what}: equal to categorize (largest difference {worst:.3g}; fused "
        f"{bridge['fused']['map_category']}, {bridge['lmvgs']} LMVGs, {bridge['images']} images, "
        f"attempt {bridge['attempt']}, {bridge['progress_messages']} progressive answers, "
        f"end to answer {bridge['end_to_answer_ms']:.0f} ms)")


def shifted_room(src, dst, offset_s=100.0):
    """A copy of a dataset room with every CARMEN stamp `offset_s` later.
    The procedural rooms start at stamp 0, and ROS 1's rosbag refuses
    messages at bag time 0 ("Index entry for topic /scan contains invalid
    time. This message will not be loaded."), so `rosbag play` of their
    export skips the first scan and odometry; both sides of the comparison
    use this copy."""
    shutil.copytree(src, dst)
    path = os.path.join(dst, "laser.clf.gz")
    with gzip.open(path, "rt") as f:
        lines = f.read().splitlines()
    out = []
    for line in lines:
        t = line.split()
        if t and t[0] in ("ODOM", "ROBOTLASER1"):
            # ... timestamp hostname logger_timestamp
            t[-3] = f"{float(t[-3]) + offset_s:.6f}"
            t[-1] = f"{float(t[-1]) + offset_s:.6f}"
            line = " ".join(t)
        out.append(line)
    with gzip.open(path, "wt") as f:
        f.write("\n".join(out) + "\n")
    return dst


def cli_rows(out, room_id):
    """The laser and vision rows `roomcat categorize` prints for the room."""
    for line in out.splitlines():
        if line.startswith(room_id + " "):
            return line
    fail(f"roomcat categorize printed no row for {room_id}:\n{out}")


def main():
    if len(sys.argv) != 6:
        print(__doc__)
        return 2
    roomcatd, roomcat, bridge_bin, probe_bin, reference_bin = sys.argv[1:]
    for tool in ("roscore", "rosbag"):
        if shutil.which(tool) is None:
            print(f"SKIP: {tool} not installed (deploy/install-deps.sh --ros)")
            return 77
    work = tempfile.mkdtemp(prefix="roomcat-ros-e2e-")
    procs = Procs()
    try:
        return scenario(work, procs, roomcatd, roomcat, bridge_bin, probe_bin, reference_bin)
    finally:
        procs.stop_all()
        if os.environ.get("ROOMCAT_ROS_E2E_KEEP") == "1":
            log(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


def scenario(work, procs, roomcatd, roomcat, bridge_bin, probe_bin, reference_bin):
    env = dict(os.environ)
    port = free_port()
    master = f"http://127.0.0.1:{port}"
    env.update(ROS_MASTER_URI=master, ROS_IP="127.0.0.1", ROS_HOME=os.path.join(work, "ros"),
               ROS_LOG_DIR=os.path.join(work, "ros", "log"))
    env.pop("ROS_HOSTNAME", None)

    # A tiny procedural dataset and a dictionary, as tests/blackbox makes them.
    dataset = os.path.join(work, "dataset")
    run([roomcat, "dataset", "build", "--preset", "procedural", "--seed", "3",
         "--rooms-per-category", "2", "--scans-per-tour", "40", "--images", "generated",
         "--threads", "2", "--out", dataset], env, "roomcat dataset build")
    dictionary = os.path.join(work, "dictionary.pb")
    run([roomcat, "train", "--dataset", dataset, "--threads", "2", "--max-images-per-room", "2",
         "--out", dictionary], env, "roomcat train")

    server, address = start_roomcatd(procs, roomcatd, work, env)
    cli = [roomcat, "--server", address]
    imported = run(cli + ["dict", "import", dictionary], env, "roomcat dict import")
    version = re.search(r"imported as (\S+)", imported).group(1)
    run(cli + ["dict", "activate", version], env, "roomcat dict activate")

    rooms = sorted(os.listdir(os.path.join(dataset, "rooms")))
    room_id = rooms[0]
    room = shifted_room(os.path.join(dataset, "rooms", room_id), os.path.join(work, room_id))
    bag = os.path.join(work, room_id + ".bag")
    run([roomcat, "dataset", "export-rosbag", room, "--format", "ros1", "--out", bag], env,
        "roomcat dataset export-rosbag --format ros1")
    reference = json.loads(run([reference_bin, address, room], env, "categorize (every digit)"))
    printed = cli_rows(run(cli + ["categorize", room], env, "roomcat categorize"), room_id)
    log(f"room {room_id}: {reference['scans']} scans, {reference['images_sent']} images; "
        f"roomcat categorize: {printed.split()[2]}")
    if not reference["laser"]["available"] or reference["lmvgs"] < 1:
        fail(f"the reference room gives no laser answer: {reference}")
    # The CLI's own output, to its two decimals, agrees with the digits compared below.
    for modality in ("laser", "vision"):
        d = reference[modality]
        if d["available"]:
            row = " ".join(f"{p:.2f}" for p in d["probabilities"].values())
            if row not in printed:
                fail(f"roomcat categorize printed '{printed}', expected {modality} '{row}'")

    roscore = procs.start("roscore", ["roscore", "-p", str(port)], work, env,
                          stdin=subprocess.DEVNULL)
    wait_master(master)
    log(f"roscore on port {port}")
    bridge = procs.start("bridge", [
        bridge_bin, "__name:=roomcat_ros_bridge", f"_server_address:={address}",
        "_robot_id:=e2e-robot", "_scan_topic:=/scan", "_odom_topic:=/odom",
        "_compressed_image_topic:=/camera/image_raw/compressed", "_session_attempts:=60",
        "_retry_backoff_s:=0.5", "_max_backoff_s:=2", "_room_timeout_s:=0",
        "_odom_wait_s:=5",
        # every photo, as `roomcat categorize` sends them (the default sends
        # one per 3 s of stamps, as a camera's frame rate would need)
        "_image_period_s:=0"], work, env, stdin=subprocess.DEVNULL)
    probe = Probe(procs, probe_bin, work, env)
    # Kept alive past the bag's end (-k) and stopped once the bridge has every
    # message: a player that exits at once can lose its last message.
    play = ["rosbag", "play", "-q", "-k", "--wait-for-subscribers", "-d", "1", "-r", PLAY_RATE,
            bag]
    counts = f"{reference['scans']} {reference['images_sent']}"

    # 1. A visit as a robot makes it.
    probe.ask("start kitchen e2e-1", "started")
    t = time.monotonic()
    player = procs.start("play1", play, work, env, stdin=subprocess.DEVNULL)
    answer = json.loads(probe.ask(f"end {counts}", "final"))
    procs.kill(player, signal.SIGINT)
    log(f"visit 1: start_room to final answer {time.monotonic() - t:.1f} s (rosbag play -r "
        f"{PLAY_RATE})")
    compare(answer, reference, "visit 1")

    # 2. roomcatd killed mid-visit, restarted on the same address and store.
    probe.ask("start kitchen e2e-2", "started")
    t = time.monotonic()
    player = procs.start("play2", play, work, env, stdin=subprocess.DEVNULL)
    probe.ask(f"wait-scans {max(1, reference['scans'] // 3)}", "scans")
    procs.kill(server)
    log("roomcatd killed (-9) mid-visit")
    error = probe.ask("wait-error", "error")
    log(f"the bridge published ERROR (retrying): {error}")
    if bridge.poll() is not None:
        fail(f"the bridge exited {bridge.returncode}:\n{tail(bridge.log_path)}")
    server, _ = start_roomcatd(procs, roomcatd, work, env, listen=address, name="roomcatd2")
    log("roomcatd restarted")
    answer = json.loads(probe.ask(f"end {counts}", "final"))
    procs.kill(player, signal.SIGINT)
    log(f"visit 2: start_room to final answer {time.monotonic() - t:.1f} s")
    if answer["attempt"] < 2 or answer["error_messages"] < 1:
        fail(f"visit 2 was not streamed again: {answer}")
    compare(answer, reference, "visit 2 (roomcatd killed and restarted)")
    if bridge.poll() is not None:
        fail(f"the bridge exited {bridge.returncode}:\n{tail(bridge.log_path)}")
    log(f"PASS in {time.monotonic() - T0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
