# roomcatd configuration for the fleet (roomcat.v1.ServerOptions, protobuf
# text format; proto/roomcat/v1/options.proto documents every field).
# registry.conf: the trainer/registry that owns the SQLite store.
# replica.conf:  a stateless categorization replica that follows the registry
#                (imports and activates each new version it announces).
apiVersion: v1
kind: ConfigMap
metadata:
  name: roomcat-config
  labels:
    app.kubernetes.io/name: roomcat
data:
  registry.conf: |
    listen_address: "0.0.0.0:50051"
    database_path: "/var/lib/roomcat/roomcat.db"
    compute_threads: 0        # 0 = all cores of the pod's CPU limit
    max_queued_tasks: 256
    shutdown_grace_s: 20
  replica.conf: |
    listen_address: "0.0.0.0:50051"
    # A replica's store is a cache of the registry's versions (emptyDir).
    database_path: "/var/lib/roomcat/replica.db"
    # Pod 0 of the registry StatefulSet, through its headless service.
    upstream_address: "roomcat-registry-0.roomcat-registry:50051"
    compute_threads: 0
    max_queued_tasks: 256
    shutdown_grace_s: 20
    session_limits {
      max_active_sessions: 64
    }
