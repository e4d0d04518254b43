#!/usr/bin/env bash
# The Debian 12 base images deploy/Dockerfile starts FROM (debian:bookworm,
# debian:bookworm-slim), for a Docker Engine that cannot pull them (no image
# registry): builds a bookworm root with debootstrap from the Debian mirror
# the host's apt uses and `docker import`s it under those two names.
# Idempotent: an image already present is left alone (a second run takes
# well under a second). Where a registry exists this script is not needed:
# the Dockerfile is a normal Dockerfile and pulls the official images.
#
#   deploy/base-image.sh            # import what is missing
#   deploy/base-image.sh --check    # then check that apt works inside a container
#
# Environment: ROOMCAT_DEBIAN_MIRROR, ROOMCAT_DEBIAN_SECURITY_MIRROR override
# the mirrors read from the host's apt sources; ROOMCAT_BASE_FORCE=1 rebuilds
# both images even when present.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
log() { echo "[base-image] $*"; }
die() { echo "[base-image] ERROR: $*" >&2; exit 1; }

check=0
[ "${1:-}" = --check ] && check=1

command -v docker >/dev/null || die "no docker client"
docker info >/dev/null 2>&1 || die "no Docker daemon answers (docker info failed)"

present() { docker image inspect "$1" >/dev/null 2>&1; }
missing=()
for name in debian:bookworm debian:bookworm-slim; do
  if [ "${ROOMCAT_BASE_FORCE:-0}" = 1 ] || ! present "$name"; then missing+=("$name"); fi
done

# apt_uri SUITE: the first URI the host's apt sources give for SUITE
# (deb822 .sources files, then one-line .list files).
apt_uri() {
  local suite=$1 f
  {
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v suite="$suite" '
      function flush() { if (deb && uri != "" && (" " suites " ") ~ (" " suite " ")) { print uri; exit } }
      /^[[:space:]]*$/ { flush(); deb = 0; uri = ""; suites = ""; next }
      /^Types:/ { deb = ($0 ~ /[[:space:]]deb([[:space:]]|$)/) }
      /^URIs:/ { uri = $2 }
      /^Suites:/ { $1 = ""; suites = $0 }
      END { flush() }' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    sed -E 's/\[[^]]*\][[:space:]]*//' "$f" | awk -v suite="$suite" '$1 == "deb" && $3 == suite { print $2; exit }'
  done
  } | head -1
}

if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" -eq 0 ] || die "debootstrap needs root"
  if ! command -v debootstrap >/dev/null; then
    log "installing debootstrap"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap \
      || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap; }
  fi
  mirror=${ROOMCAT_DEBIAN_MIRROR:-$(apt_uri bookworm)}
  security=${ROOMCAT_DEBIAN_SECURITY_MIRROR:-$(apt_uri bookworm-security)}
  [ -n "$mirror" ] || die "no Debian bookworm mirror in the host's apt sources: set ROOMCAT_DEBIAN_MIRROR"
  root=$(mktemp -d "${TMPDIR:-/var/tmp}/roomcat-base.XXXXXX")
  trap 'rm -rf "$root"' EXIT
  log "debootstrap bookworm (minbase) from $mirror into $root (a few minutes) ..."
  start=$(date +%s)
  debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1 || {
    tail -30 "$root.log" >&2; rm -f "$root.log"; die "debootstrap failed (log above)"; }
  rm -f "$root.log"

  # apt inside the image: the same suites the official image lists.
  rm -f "$root/etc/apt/sources.list"
  {
    printf 'Types: deb\nURIs: %s\nSuites: bookworm bookworm-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' "$mirror"
    if [ -n "$security" ]; then
      printf '\nTypes: deb\nURIs: %s\nSuites: bookworm-security\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' "$security"
    fi
  } >"$root/etc/apt/sources.list.d/debian.sources"
  # What the official images set: no recommends kept in caches, no
  # translations, package caches cleaned after each install, no service
  # started by a package's postinst inside a build.
  cat >"$root/etc/apt/apt.conf.d/docker-clean" <<'EOF'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
EOF
  echo 'Acquire::Languages "none";' >"$root/etc/apt/apt.conf.d/docker-no-languages"
  echo 'Acquire::GzipIndexes "true";' >"$root/etc/apt/apt.conf.d/docker-gzip-indexes"
  printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
  chmod 0755 "$root/usr/sbin/policy-rc.d"
  # Docker provides these per container.
  : >"$root/etc/resolv.conf"
  : >"$root/etc/hostname"
  : >"$root/etc/machine-id"
  rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/*.bin "$root"/var/cache/apt/archives/*.deb \
    "$root"/var/log/*.log "$root"/var/log/apt/* "$root"/tmp/*

  import() { # NAME: imports $root as NAME
    local changes=(--change 'CMD ["bash"]'
      --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin'
      --change 'LABEL org.roomcat.base-image=debootstrap')
    tar -C "$root" --numeric-owner --xattrs -cf - . | docker import "${changes[@]}" - "$1" >/dev/null
    log "imported $1 ($(docker image inspect -f '{{.Size}}' "$1" | awk '{printf "%.0f MB", $1 / 1e6}'))"
  }
  for name in "${missing[@]}"; do
    [ "$name" = debian:bookworm ] && import debian:bookworm
  done
  for name in "${missing[@]}"; do
    [ "$name" = debian:bookworm-slim ] || continue
    # slim, as upstream's: no documentation, man pages or translations, now
    # or in any package installed later (only the copyright files stay).
    cat >"$root/etc/dpkg/dpkg.cfg.d/docker-slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
path-exclude /usr/share/lintian/*
path-exclude /usr/share/linda/*
EOF
    find "$root/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
    find "$root/usr/share/doc" -mindepth 1 -type d -empty -delete
    rm -rf "$root"/usr/share/man/* "$root"/usr/share/groff/* "$root"/usr/share/info/* \
      "$root"/usr/share/lintian/* "$root"/usr/share/linda/*
    find "$root/usr/share/locale" -mindepth 1 -maxdepth 1 -not -name locale.alias -exec rm -rf {} +
    import debian:bookworm-slim
  done
  log "done in $(( $(date +%s) - start )) s"
else
  log "debian:bookworm and debian:bookworm-slim are present"
fi

# apt inside a container, on the network builds use: the engine's default
# bridge (NAT through the host, the host's resolver copied into
# /etc/resolv.conf) unless ROOMCAT_DOCKER_NETWORK names another. Where the
# bridge cannot reach the mirror (no NAT, or a resolver on the host's
# loopback that a container cannot reach), `host` can: the test scripts then
# build with ROOMCAT_DOCKER_NETWORK=host (docker build --network host).
if [ "$check" = 1 ]; then
  apt_in() { docker run --rm --network "$1" debian:bookworm-slim \
    sh -c 'apt-get update -q >/dev/null && apt-cache policy ca-certificates | sed -n 3p'; }
  net=${ROOMCAT_DOCKER_NETWORK:-bridge}
  if apt_in "$net"; then
    log "apt works inside a container on network $net"
  elif [ "$net" != host ] && apt_in host; then
    die "apt-get update fails on network $net but works on host: set ROOMCAT_DOCKER_NETWORK=host"
  else
    die "apt-get update fails inside a container (network $net)"
  fi
fi
