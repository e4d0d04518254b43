#!/usr/bin/env bash
# Installs a build into a temporary prefix (cmake --install) and checks what
# lands there: both programs, the example config, the systemd unit whose
# ExecStart names the installed roomcatd and config, and that the installed
# roomcatd prints its configuration. Run by ctest (install_prefix).
#
#   deploy/check-install.sh BUILD_DIR
set -euo pipefail

build=${1:?usage: deploy/check-install.sh BUILD_DIR}
p=$(mktemp -d)
trap 'rm -rf "$p"' EXIT
fail() { echo "[check-install] $*" >&2; exit 1; }

cmake --install "$build" --prefix "$p" >"$p.log" 2>&1 || { cat "$p.log" >&2; rm -f "$p.log"; fail "cmake --install failed"; }
rm -f "$p.log"

for f in bin/roomcatd bin/roomcat; do
  [ -x "$p/$f" ] || fail "$f missing or not executable"
done
for f in etc/roomcat/roomcatd.conf lib/systemd/system/roomcatd.service share/doc/roomcat/README.md; do
  [ -f "$p/$f" ] || fail "$f missing"
done

unit=$p/lib/systemd/system/roomcatd.service
exec_start=$(grep '^ExecStart=' "$unit") || fail "no ExecStart in the unit"
[ "$exec_start" = "ExecStart=$p/bin/roomcatd --config $p/etc/roomcat/roomcatd.conf --db /var/lib/roomcat/roomcat.db" ] \
  || fail "unit does not start the installed roomcatd with the installed config: $exec_start"

"$p/bin/roomcatd" --print-config >/dev/null || fail "installed roomcatd --print-config failed"
# The unit's command line, minus the store (the unit's state directory).
"$p/bin/roomcatd" --config "$p/etc/roomcat/roomcatd.conf" --print-config | grep -q '0.0.0.0:50051' \
  || fail "installed roomcatd does not read the installed config"
"$p/bin/roomcat" --help >/dev/null || fail "installed roomcat --help failed"
echo "[check-install] installed into a temporary prefix: bin/, etc/roomcat/, lib/systemd/system/, share/doc/roomcat/ as expected"
