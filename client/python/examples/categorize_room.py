#!/usr/bin/python3
"""Categorizes dataset rooms (`roomcat dataset build` or `import-rosbag`
output) against a running roomcatd and prints the laser, vision and fused
distributions.

    PYTHONPATH=build/python /usr/bin/python3 client/python/examples/categorize_room.py \\
        --server 127.0.0.1:50051 rooms/rooms/ki-001 [ROOM_DIR...]

Exit codes: 0 answered, 1 a call failed (the status and roomcatd's message
are printed), 2 usage or an unreadable room.
"""

import argparse
import sys

import roomcat_client as rc


def print_distribution(name, d):
    if not d.available:
        print(f"  {name:7s} no answer: {d.reason}")
        return
    probs = "  ".join(f"{c} {p:.3f}" for c, p in d.probabilities.items())
    print(f"  {name:7s} {d.map_category:12s} {probs}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rooms", nargs="+", metavar="ROOM_DIR")
    p.add_argument("--server", default="127.0.0.1:50051", help="roomcatd's host:port")
    p.add_argument("--token", help="bearer token (roomcatd's auth.robot_tokens)")
    p.add_argument("--tls-ca", help="PEM CA of the server's certificate: TLS on")
    p.add_argument("--robot-id", default="python-example")
    p.add_argument("--max-images", type=int, default=None, help="images sent per room")
    p.add_argument("--timeout", type=float, default=rc.client.DEFAULT_SESSION_TIMEOUT_S,
                   help="seconds per room")
    args = p.parse_args()

    try:
        rooms = [rc.read_room(d, max_images=args.max_images) for d in args.rooms]
    except (OSError, rc.DatasetError) as e:
        print(f"categorize_room: {e}", file=sys.stderr)
        return 2
    with rc.Client(args.server, token=args.token, tls_ca=args.tls_ca,
                   session_timeout=args.timeout) as client:
        for room in rooms:
            try:
                result = client.categorize(room, robot_id=args.robot_id)
            except rc.RoomcatError as e:
                print(f"categorize_room: room {room.name}: {e}", file=sys.stderr)
                return 1
            a = result.final
            truth = f" (truth {room.category})" if room.category else ""
            print(f"{room.name}{truth}: {a.category}  [dictionary {a.dictionary_version}, "
                  f"{a.lmvgs} LMVGs, {a.images} images, {len(result.progress)} progressive "
                  f"answers, {a.latency_ms:.0f} ms after end]")
            for name in ("laser", "vision", "fused"):
                print_distribution(name, getattr(a, name))
            for w in a.warnings:
                print(f"  warning: {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
