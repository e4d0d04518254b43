#!/usr/bin/env bash
# What the runtime image ships, staged from a build folder (the one place
# this is decided; deploy/Dockerfile and deploy/image-test.sh both call it):
#   OUT/usr/local/bin/roomcatd, roomcat     stripped copies;
#   OUT/usr/local/lib/roomcat/              every shared library the two
#                                           binaries load (ldd: the whole
#                                           closure), under its soname, except
#                                           those of the packages in
#                                           BASE_PACKAGES (the runtime base
#                                           image has them) and glibc's;
#   OUT/etc/ld.so.conf.d/roomcat.conf       that folder, for ldconfig;
#   OUT/usr/local/share/roomcat/runtime-packages.txt
#                                           the Debian package and version
#                                           each shipped library came from
#                                           (ldd, then dpkg -S).
# Why files and not `apt-get install` of those packages: Debian's OpenCV
# packages depend on far more than they load (imgcodecs on GDAL's data,
# highgui on Mesa's drivers and LLVM): 593 MB installed against ~210 MB of
# libraries loaded. Rebuild the image to take up Debian's security updates.
# Run it where the build ran (the image's build stage, or a Debian 12 host
# for a host build): the libraries must be installed there.
#
#   deploy/stage-runtime.sh BUILD_DIR OUT_DIR [BASE_PACKAGES]
#   BASE_PACKAGES: a file of package names, one a line (dpkg-query -W of
#   the runtime base); without it only glibc is left to the base.
set -euo pipefail
[ $# -ge 2 ] && [ $# -le 3 ] || {
  echo "usage: deploy/stage-runtime.sh BUILD_DIR OUT_DIR [BASE_PACKAGES]" >&2; exit 2; }
build=$1 out=$2 base=${3:-}
die() { echo "[stage-runtime] ERROR: $*" >&2; exit 1; }
bins=("$build/server/roomcatd" "$build/client/roomcat")
for b in "${bins[@]}"; do [ -x "$b" ] || die "$b missing: build first"; done
declare -A in_base=([libc6]=1)
if [ -n "$base" ]; then
  while read -r p; do [ -n "$p" ] && in_base[${p%%:*}]=1; done <"$base"
fi

rm -rf "$out"
install -d "$out/usr/local/bin" "$out/usr/local/lib/roomcat" "$out/etc/ld.so.conf.d" \
  "$out/usr/local/share/roomcat"
for b in "${bins[@]}"; do
  install -m 0755 "$b" "$out/usr/local/bin/"
  strip --strip-unneeded "$out/usr/local/bin/$(basename "$b")"
done
echo /usr/local/lib/roomcat >"$out/etc/ld.so.conf.d/roomcat.conf"

if ldd "${bins[@]}" | grep -q 'not found'; then
  ldd "${bins[@]}" | grep 'not found' >&2
  die "unresolved shared libraries"
fi
mapfile -t libs < <(ldd "${bins[@]}" | awk '/=> \// { print $3 }' | sort -u)
# The package of each library, from one dpkg -S over every spelling of its
# path: dpkg records the path it unpacked, which on a merged-/usr system may
# be the /lib or the /usr/lib spelling of what ldd printed.
declare -A owner_of
candidates=()
for lib in "${libs[@]}"; do
  real=$(readlink -f "$lib")
  for p in "$lib" "$real"; do candidates+=("$p" "${p#/usr}" "/usr${p#/usr}"); done
done
while IFS= read -r line; do
  pkg=${line%%: *}; path=${line#*: }
  pkg=${pkg%%,*}; pkg=${pkg%%:*}
  owner_of[$path]=$pkg
done < <(dpkg -S "${candidates[@]}" 2>/dev/null | grep -v '^diversion ')
: >"$out/packages.tmp"
for lib in "${libs[@]}"; do
  real=$(readlink -f "$lib")
  pkg=""
  for p in "$lib" "$real"; do
    for q in "$p" "${p#/usr}" "/usr${p#/usr}"; do
      [ -z "$pkg" ] && pkg=${owner_of[$q]:-}
    done
  done
  [ -n "$pkg" ] || die "no Debian package holds $lib ($real)"
  [ -n "${in_base[$pkg]:-}" ] && continue
  cp -L "$lib" "$out/usr/local/lib/roomcat/$(basename "$lib")"
  echo "$pkg" >>"$out/packages.tmp"
done
sort -u "$out/packages.tmp" | xargs dpkg-query -W -f='${Package} ${Version}\n' >"$out/packages.ver"
mv "$out/packages.ver" "$out/packages.tmp"
sort -u "$out/packages.tmp" >"$out/usr/local/share/roomcat/runtime-packages.txt"
rm -f "$out/packages.tmp"
echo "[stage-runtime] binaries $(du -sh "$out/usr/local/bin" | cut -f1);" \
  "$(find "$out/usr/local/lib/roomcat" -type f | wc -l) libraries ($(du -sh "$out/usr/local/lib/roomcat" | cut -f1))" \
  "from $(wc -l <"$out/usr/local/share/roomcat/runtime-packages.txt") packages"
