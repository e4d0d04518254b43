#!/usr/bin/env bash
# Fails when a tracked text file names an absolute path of the developers'
# machine (issue 30): readers have neither our checkout's folder nor the notes
# or data folders beside it. Run by ctest (repo_machine_paths).
#
#   deploy/check-paths.sh [CHECKOUT]     (default: the checkout holding this script)
#   deploy/check-paths.sh --self-test    (shows that a new path fails the check)
#
# Paths looked for, as fixed strings: the checkout's own absolute folder and
# the folder it lives in (computed here, so a clone elsewhere checks its own
# machine's names; not when that folder is /, /tmp or /var/tmp, where README
# examples legitimately live), $HOME, and /work/ and /root/ (where ours
# live). Use a path relative to the project root, or $ROOMCAT_SHARED_DATA
# (default ../shared/data) for the shared data. /tmp/... examples are fine.
# Exits 0 clean, 1 with the offending lines listed, 77 (skipped) outside git.
set -euo pipefail

# The allow-list: "file<TAB>text", a hit in file whose line contains text is
# tolerated. Keep it short; each entry says why.
allowed=(
  # This script: its own patterns and examples.
  "deploy/check-paths.sh	/"
)

if [ "${1:-}" = --self-test ]; then
  t=$(mktemp -d)
  trap 'rm -rf "$t"' EXIT
  git -C "$t" init -q
  printf 'plain text, /tmp/ds is an example path\n' >"$t/ok.md"
  git -C "$t" add ok.md
  bash "$0" "$t" >/dev/null || { echo "[check-paths] self-test: clean tree reported" >&2; exit 1; }
  printf 'see %s/notes/x.md\n' "$t" >"$t/own.md"
  printf 'log in /work/notes/s4.log\n' >"$t/work.md"
  printf 'cp x /root/y\n' >"$t/root.md"
  git -C "$t" add own.md work.md root.md
  out=$(bash "$0" "$t" 2>&1) && { echo "[check-paths] self-test: new paths not caught" >&2; exit 1; }
  for f in own.md work.md root.md; do
    grep -q "^$f:1:" <<<"$out" || { echo "[check-paths] self-test: $f not listed" >&2; exit 1; }
  done
  echo "[check-paths] self-test: a new checkout, /work/ and /root/ path each fail the check"
  exit 0
fi

root=${1:-$(dirname "${BASH_SOURCE[0]}")/..}
root=$(git -C "$root" rev-parse --show-toplevel 2>/dev/null) || {
  echo "[check-paths] $root is not a git checkout: nothing to check"; exit 77; }
parent=$(dirname "$root")

patterns=(-e "$root" -e /work/ -e /root/)
# The folder holding the checkout (notes folders beside it), unless it is a
# single top-level name such as /src or /opt: "/src/" also occurs inside
# relative paths (imgproc/src/...), and the checkout's own path is matched
# above anyway.
case "$parent" in /tmp/* | /var/tmp/* | /*/*) patterns+=(-e "$parent/") ;; esac
case "${HOME:-/}" in /|/tmp|/var/tmp) ;; *) patterns+=(-e "${HOME%/}/") ;; esac

found=0
while IFS= read -r hit; do
  file=${hit%%:*}
  ok=0
  for entry in "${allowed[@]}"; do
    [ "$file" = "${entry%%	*}" ] && [[ "${hit#*:*:}" == *"${entry#*	}"* ]] && { ok=1; break; }
  done
  [ $ok = 1 ] && continue
  [ $found = 0 ] && echo "[check-paths] absolute paths of this machine in tracked files:" >&2
  echo "$hit" >&2
  found=1
done < <(git -C "$root" grep -nIF "${patterns[@]}" || true)

if [ $found = 1 ]; then
  echo "[check-paths] use a path relative to the project root (or \$ROOMCAT_SHARED_DATA)" >&2
  exit 1
fi
echo "[check-paths] no absolute path of this machine in tracked files of $root"
