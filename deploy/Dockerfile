# roomcatd and the roomcat CLI on Debian 12 (bookworm), in two stages:
#   build   - the same scripts a developer runs (deploy/install-deps.sh,
#             deploy/build.sh), tests off; or binaries built on the host
#             (ROOMCAT_BINARIES=staged, below);
#   runtime - Debian 12 slim with only the shared libraries the two binaries
#             load (deploy/stage-runtime.sh: the ldd closure, and the Debian
#             package of each in /usr/local/share/roomcat/runtime-packages.txt,
#             so nothing drifts from the build), a non-root user and a gRPC
#             health check. No apt in this stage: no network needed.
#
#   docker build -f deploy/Dockerfile -t roomcat:0.1.0 .
#   docker run --rm -p 50051:50051 -v roomcat-data:/var/lib/roomcat roomcat:0.1.0
#
# The store lives in /var/lib/roomcat (a volume); the config in
# /etc/roomcat/roomcatd.conf (replace it with a bind mount or a ConfigMap).
# An engine with no registry to pull debian:bookworm from: deploy/base-image.sh.

# The packages of the runtime base: their libraries are not shipped again.
FROM debian:bookworm-slim AS base-packages
RUN dpkg-query -W -f='${Package}\n' > /base-packages.txt

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
# The classic builder keeps each build stage as an untagged image: this label
# lets deploy/image-test.sh remove its own.
LABEL org.roomcat.stage=build
# Where the binaries come from:
#   source (default) - compiled here, with the scripts a developer runs;
#   staged           - already compiled: the build context is a folder that
#                      deploy/stage-runtime.sh filled from a Debian 12 host
#                      build (deploy/image-test.sh does this, so the test
#                      command compiles nothing twice), with staged/ in it.
# Both end in /out, staged by the same deploy/stage-runtime.sh. (A shell
# switch, not a stage chosen by FROM: the classic builder, all an engine
# without buildx has, runs every stage before the target.)
ARG ROOMCAT_BINARIES=source
WORKDIR /src
# Dependencies first, so a source change does not reinstall them.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN if [ "$ROOMCAT_BINARIES" = source ]; then \
      bash deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*; fi
COPY . .
COPY --from=base-packages /base-packages.txt /tmp/base-packages.txt
RUN case "$ROOMCAT_BINARIES" in \
      source) rm -rf build build-* \
        && bash deploy/build.sh -DROOMCAT_BUILD_TESTS=OFF -DROOMCAT_BUILD_BENCHMARKS=OFF \
        && bash deploy/stage-runtime.sh build /out /tmp/base-packages.txt ;; \
      staged) test -s staged/usr/local/share/roomcat/runtime-packages.txt && cp -a staged /out ;; \
      *) echo "ROOMCAT_BINARIES must be source or staged, not $ROOMCAT_BINARIES" >&2; exit 1 ;; \
    esac \
 && echo "libraries from $(wc -l < /out/usr/local/share/roomcat/runtime-packages.txt) packages"

FROM debian:bookworm-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
RUN groupadd --system --gid 10001 roomcat \
 && useradd --system --uid 10001 --gid roomcat --home-dir /var/lib/roomcat \
      --shell /usr/sbin/nologin roomcat \
 && install -d -o roomcat -g roomcat -m 0750 /var/lib/roomcat \
 && install -d -m 0755 /etc/roomcat \
 && printf '%s\n' \
      '# roomcat.v1.ServerOptions (proto/roomcat/v1/options.proto documents every field).' \
      'listen_address: "0.0.0.0:50051"' \
      'database_path: "/var/lib/roomcat/roomcat.db"' \
      > /etc/roomcat/roomcatd.conf
# Last, so a new build only adds these layers: the binaries, the libraries
# they load and where ldconfig finds them, the packages those came from.
COPY --from=build /out/ /
RUN ldconfig && roomcatd --print-config >/dev/null
USER roomcat:roomcat
WORKDIR /var/lib/roomcat
VOLUME ["/var/lib/roomcat"]
EXPOSE 50051
# Liveness through grpc.health.v1 (the "" service): `roomcat health` exits 0
# only when it answers SERVING. Readiness ("roomcat.v1.RoomCategorizer",
# SERVING once a dictionary is active) is for a load balancer to probe; the
# Kubernetes manifests in deploy/k8s probe both.
HEALTHCHECK --interval=15s --timeout=5s --start-period=20s --retries=3 \
  CMD ["roomcat", "--server", "127.0.0.1:50051", "--deadline", "3", "health"]
# SIGTERM: health goes NOT_SERVING, calls drain for shutdown_grace_s.
STOPSIGNAL SIGTERM
ENTRYPOINT ["roomcatd"]
CMD ["--config", "/etc/roomcat/roomcatd.conf"]
