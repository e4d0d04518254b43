#!/usr/bin/env python3
"""Sorts ThreadSanitizer reports (deploy/sanitize.sh tsan) for review.

usage: deploy/tsan_summary.py LOG...

A report is "roomcat" when the first frame of one of its accesses (or lock
acquisitions), past the sanitizer runtime and libstdc++ headers, is in
roomcat's own sources (core/, server/, storage/, client/, tests/); otherwise
it is "library" (gRPC, protobuf, abseil, OpenCV, ...). Prints the counts and
each distinct roomcat report once (kind and the two locations, with how often
it occurred), most frequent first. Exit status: 0 when there is no report at
all, 1 otherwise.
"""
import collections
import re
import sys

OURS = re.compile(r"/(core|server|storage|client|tests)/[^ :]+:\d+")
SKIP = ("libsanitizer", "libtsan", "/usr/include/c++/", "libstdc++")
HEADER = re.compile(r"^\s*(Read|Write|Atomic|Previous|Mutex)\b")


def first_owner(lines):
    for line in lines:
        m = re.match(r"\s*#\d+ (.*)", line)
        if not m:
            continue
        frame = m.group(1)
        if any(s in frame for s in SKIP):
            continue
        where = OURS.search(frame)
        return ("roomcat" if where else "library",
                re.sub(r" \(.*?\+0x[0-9a-f]+\)$", "", frame))
    return ("library", "")


def reports(text):
    for chunk in text.split("WARNING: ThreadSanitizer: ")[1:]:
        body = chunk.split("SUMMARY: ThreadSanitizer")[0]
        kind = re.sub(r" \(pid=\d+\)", "", body.split("\n", 1)[0]).strip()
        stacks, current = [], None
        for line in body.split("\n")[1:]:
            if HEADER.match(line):
                current = []
                stacks.append(current)
            elif current is not None:
                current.append(line)
        yield kind, [first_owner(s) for s in stacks[:4]]


def main(paths):
    counts = collections.Counter()
    ours = collections.Counter()
    for path in paths:
        with open(path, errors="replace") as f:
            for kind, owners in reports(f.read()):
                if any(o[0] == "roomcat" for o in owners):
                    counts["roomcat"] += 1
                    ours[(kind,) + tuple(o[1] for o in owners[:2])] += 1
                else:
                    counts["library"] += 1
    total = counts["roomcat"] + counts["library"]
    print(f"{total} TSan reports: {counts['roomcat']} touch roomcat code, "
          f"{counts['library']} lie wholly in library code")
    for key, n in ours.most_common():
        print(f"{n:5d}  {key[0]}")
        for where in key[1:]:
            print(f"         {where}")
    return 0 if total == 0 else 1


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1:]))
