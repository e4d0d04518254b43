# The fleet of deploy/k8s as containers on one machine: a registry roomcatd
# (the only store, uploads, retraining) and two replicas following it
# (upstream_address), the same image, configs and probes as the Kubernetes
# manifests.
#
#   deploy/image-test.sh                    # or: docker build ... -t roomcat:0.1.0
#   docker-compose -f deploy/compose.yaml -p roomcat up -d
#   docker-compose -f deploy/compose.yaml -p roomcat port replica1 50051
#   docker-compose -f deploy/compose.yaml -p roomcat down -v
#
# - configs: deploy/k8s/registry.conf and replica.conf, the files the
#   Kubernetes ConfigMap is generated from. replica.conf names the registry
#   by its StatefulSet DNS name, roomcat-registry-0.roomcat-registry; here
#   that is the registry's alias on the fleet network.
# - probes: Compose has no gRPC probe and one health check per container, so
#   each runs the image's CLI: the registry's is liveness (grpc health ""; it
#   is useful before any version exists, as its Service publishes not-ready
#   pods), a replica's is readiness (roomcat.v1.RoomCategorizer SERVING: a
#   dictionary is active), what decides traffic in Kubernetes.
# - stores: the registry's on the named volume registry-store (the PVC); a
#   replica's on the image's anonymous /var/lib/roomcat volume (the emptyDir:
#   a cache refilled from the registry, gone with `down -v`).
# - ports: each server's 50051 is published on a free loopback port
#   (`docker-compose port SERVICE 50051` tells which); robots of a real fleet
#   use the replicas, operators the registry.
# - security: uid 10001, read-only root, /tmp a tmpfs, no capabilities, as the
#   pods' securityContext.
# - ROOMCAT_REPLICA_CONF overrides the replicas' config file (compose-test
#   adds a metrics_address to replica.conf to read roomcat_follower_behind).
# deploy/compose-test.sh runs the fleet's faults against this file.

x-roomcatd: &roomcatd
  image: ${ROOMCAT_IMAGE:-roomcat:0.1.0}
  user: "10001:10001"
  read_only: true
  tmpfs:
    - /tmp
  cap_drop:
    - ALL
  security_opt:
    - no-new-privileges:true
  environment:
    SPDLOG_LEVEL: info
  stop_signal: SIGTERM
  stop_grace_period: 30s   # > shutdown_grace_s: calls drain
  restart: "no"            # the tests kill and restart on purpose

services:
  registry:
    <<: *roomcatd
    command: ["--config", "/etc/roomcat/registry.conf"]
    volumes:
      - registry-store:/var/lib/roomcat
      - ./k8s/registry.conf:/etc/roomcat/registry.conf:ro
    networks:
      fleet:
        aliases:
          - roomcat-registry-0.roomcat-registry
    ports:
      - "127.0.0.1::50051"
    healthcheck:   # liveness, as the StatefulSet's livenessProbe
      test: ["CMD", "roomcat", "--server", "127.0.0.1:50051", "--deadline", "3", "health"]
      interval: 10s
      timeout: 5s
      retries: 3
      start_period: 5s

  replica1: &replica
    <<: *roomcatd
    command: ["--config", "/etc/roomcat/replica.conf"]
    volumes:
      - ${ROOMCAT_REPLICA_CONF:-./k8s/replica.conf}:/etc/roomcat/replica.conf:ro
    networks:
      - fleet
    ports:
      - "127.0.0.1::50051"
    depends_on:
      - registry
    healthcheck:   # readiness, as the Deployment's readinessProbe
      test: ["CMD-SHELL", "roomcat --server 127.0.0.1:50051 --deadline 3 health | grep -q '^categorizer *SERVING'"]
      interval: 5s
      timeout: 5s
      retries: 2
      start_period: 60s

  replica2: *replica

volumes:
  registry-store:

networks:
  fleet:
