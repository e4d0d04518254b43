#!/usr/bin/env bash
# Incremental vs from-scratch Retrain through roomcatd (issue 9 measurement).
set -euo pipefail
b=${BUILD_DIR:-build}
w=$(mktemp -d /tmp/retrain-measure.XXXX)
$b/client/roomcat dataset build --preset procedural --seed 3 --rooms-per-category 6 --out $w/ds >/dev/null
$b/client/roomcat train --dataset $w/ds --test-every 3 --out $w/d1.pb >/dev/null
printf 'listen_address: "127.0.0.1:0"\ndatabase_path: "%s/r.db"\n' $w > $w/conf
$b/server/roomcatd --config $w/conf >$w/server.log 2>&1 &
pid=$!
for i in $(seq 100); do grep -q "roomcatd listening on" $w/server.log && break; sleep 0.2; done
addr=$(sed -n "s/^roomcatd listening on \([0-9.:]*\).*/\1/p" $w/server.log | head -1)
rc() { $b/client/roomcat --server "$addr" --deadline 1800 "$@"; }
rc dict import $w/d1.pb >/dev/null; rc dict activate v1 >/dev/null
rooms=$(find $w/ds/rooms -mindepth 1 -maxdepth 1 -type d | sort)
rc upload $rooms >/dev/null 2>&1
echo "uptime before: $(uptime)"
t0=$(date +%s.%N); rc retrain 2>/dev/null | tail -1; t1=$(date +%s.%N)
rc retrain --from-scratch 2>/dev/null | tail -1; t2=$(date +%s.%N)
echo "uptime after: $(uptime)"
awk -v a=$t0 -v b=$t1 -v c=$t2 'BEGIN{printf "incremental %.1f s, from scratch %.1f s\n", b-a, c-b}'
rc dict list
kill $pid; wait $pid || true
