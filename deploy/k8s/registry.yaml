# The trainer/registry: one pod (a StatefulSet of one) holding the SQLite
# store on a persistent volume. SQLite has one writer: do not scale this
# above 1. Robots upload labelled sessions here (replicas forward theirs),
# retraining runs here, replicas watch it for new versions.
apiVersion: v1
kind: Service
metadata:
  name: roomcat-registry
  labels:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: registry
spec:
  clusterIP: None          # headless: stable DNS roomcat-registry-0.roomcat-registry
  publishNotReadyAddresses: true   # replicas may watch before a version is active
  selector:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: registry
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: roomcat-registry
  labels:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: registry
spec:
  serviceName: roomcat-registry
  replicas: 1
  podManagementPolicy: OrderedReady
  selector:
    matchLabels:
      app.kubernetes.io/name: roomcat
      app.kubernetes.io/component: registry
  template:
    metadata:
      labels:
        app.kubernetes.io/name: roomcat
        app.kubernetes.io/component: registry
    spec:
      terminationGracePeriodSeconds: 30   # > shutdown_grace_s
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: roomcatd
          image: roomcat:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/roomcat/registry.conf"]
          ports:
            - name: grpc
              containerPort: 50051
          env:
            - name: SPDLOG_LEVEL
              value: info
          # Liveness: the process answers ("" service). Readiness: a dictionary
          # is active. The registry is useful before that (uploads, retrain,
          # import), so its Service publishes not-ready addresses.
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          readinessProbe:
            grpc:
              port: 50051
              service: roomcat.v1.RoomCategorizer
            periodSeconds: 5
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 8Gi   # retraining holds the stored sessions' parts
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: store
              mountPath: /var/lib/roomcat
            - name: config
              mountPath: /etc/roomcat
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: config
          configMap:
            name: roomcat-config
        - name: tmp
          emptyDir: {}
  volumeClaimTemplates:
    - metadata:
        name: store
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 20Gi
