# roomcatd and the roomcat CLI on Debian 12 (bookworm), in two stages:
#   build   - the same scripts a developer runs (deploy/install-deps.sh,
#             deploy/build.sh), tests off;
#   runtime - only the shared libraries the two binaries link (found with ldd
#             in the build stage, so the list cannot drift from the build),
#             a non-root user and a gRPC health check.
#
#   docker build -f deploy/Dockerfile -t roomcat:0.1.0 .
#   docker run --rm -p 50051:50051 -v roomcat-data:/var/lib/roomcat roomcat:0.1.0
#
# The store lives in /var/lib/roomcat (a volume); the config in
# /etc/roomcat/roomcatd.conf (replace it with a bind mount or a ConfigMap).

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# Dependencies first, so a source change does not reinstall them.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN bash deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build build-* \
 && bash deploy/build.sh -DROOMCAT_BUILD_TESTS=OFF -DROOMCAT_BUILD_BENCHMARKS=OFF \
 && install -D -m 0755 build/server/roomcatd /out/usr/local/bin/roomcatd \
 && install -D -m 0755 build/client/roomcat /out/usr/local/bin/roomcat \
 && strip --strip-unneeded /out/usr/local/bin/roomcatd /out/usr/local/bin/roomcat \
 && for lib in $(ldd /out/usr/local/bin/roomcatd /out/usr/local/bin/roomcat \
                 | awk '/=> \//{print $3}' | sort -u); do \
      dpkg -S "$(readlink -f "$lib")" | cut -d: -f1; \
    done | sort -u > /out/runtime-packages.txt \
 && echo "runtime packages: $(wc -l < /out/runtime-packages.txt)"

FROM debian:bookworm-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update -q \
 && xargs -a /tmp/runtime-packages.txt apt-get install -y -q --no-install-recommends \
 && apt-get install -y -q --no-install-recommends ca-certificates \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt
COPY --from=build /out/usr/local/bin/ /usr/local/bin/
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
