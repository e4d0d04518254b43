# N stateless categorization replicas. Each follows the registry
# (upstream_address in replica.conf): it watches for new versions, imports
# and activates them, and forwards labelled uploads upstream. Any replica can
# be killed or added at any time; its store is an emptyDir cache refilled
# from the registry on start. Readiness turns SERVING once it has activated a
# version, so a fresh replica takes no sessions before it can answer them.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: roomcat-replica
  labels:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: replica
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: roomcat
      app.kubernetes.io/component: replica
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: roomcat
        app.kubernetes.io/component: replica
    spec:
      terminationGracePeriodSeconds: 30   # > shutdown_grace_s: sessions drain
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      affinity:
        podAntiAffinity:   # spread replicas over machines
          preferredDuringSchedulingIgnoredDuringExecution:
            - weight: 100
              podAffinityTerm:
                topologyKey: kubernetes.io/hostname
                labelSelector:
                  matchLabels:
                    app.kubernetes.io/name: roomcat
                    app.kubernetes.io/component: replica
      containers:
        - name: roomcatd
          image: roomcat:0.1.0
          imagePullPolicy: IfNotPresent
          args: ["--config", "/etc/roomcat/replica.conf"]
          ports:
            - name: grpc
              containerPort: 50051
          env:
            - name: SPDLOG_LEVEL
              value: info
          startupProbe:      # the first import of a large dictionary takes a while
            grpc:
              port: 50051
              service: ""
            periodSeconds: 2
            failureThreshold: 30
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            periodSeconds: 10
            failureThreshold: 3
          readinessProbe:
            grpc:
              port: 50051
              service: roomcat.v1.RoomCategorizer
            periodSeconds: 5
            failureThreshold: 2
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: cache
              mountPath: /var/lib/roomcat
            - name: config
              mountPath: /etc/roomcat
              readOnly: true
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: cache
          emptyDir: {}
        - name: config
          configMap:
            name: roomcat-config
        - name: tmp
          emptyDir: {}
---
# Headless: DNS returns every ready replica's pod IP, so robots balance
# sessions themselves (gRPC "dns:///roomcat:50051" with the round_robin
# policy). A session is one long stream: connection-level balancing behind a
# ClusterIP would pin all of a robot's sessions to one pod.
apiVersion: v1
kind: Service
metadata:
  name: roomcat
  labels:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: replica
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: roomcat
    app.kubernetes.io/component: replica
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
