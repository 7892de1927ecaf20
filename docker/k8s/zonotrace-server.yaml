# zonotrace-server on Kubernetes (issue 15): a Deployment and a ClusterIP Service.
#   kubectl apply -f docker/k8s/zonotrace-server.yaml
# The image is docker/Dockerfile (push it and set `image:` below). Checked offline by tools/k8s/validate
# (schemas of Kubernetes 1.34, strict) and by tools/k8s/check_manifest.py (the security settings and
# probes below must stay); both run as the ctest test K8s.Manifest.
#
# Security: uid/gid 10001 (the image's user), no privilege escalation, no capabilities, the runtime's
# seccomp profile, and a read-only root file system. The server writes no file (stdout/stderr only,
# shown by docker/check-readonly.sh), so there is no writable volume.
#
# Shutdown: on SIGTERM the server reports NOT_SERVING, refuses new calls and gives in-flight requests
# --shutdown-grace seconds (20 here) before cancelling them. The preStop sleep (5 s) first lets the
# endpoints controller take the pod out of the Service. terminationGracePeriodSeconds covers both plus
# a margin for the final cleanup: 5 + 20 + 5 = 30. Change the three together.
#
# TLS (--tls-cert/--tls-key, a Secret mounted read-only): kubelet's grpc probes speak plaintext only,
# so then also pass --health-listen=0.0.0.0:50052 (health only, plaintext), add containerPort 50052 and
# point the three probes at it; tools/k8s/check_manifest.py enforces that pairing.
#
# Resources: --threads 2 intersections run at once, each one CPU-bound, so 2 CPUs. Memory, measured
# (bench/README.md, "Soak"): about 45 MiB RSS through a 10-minute soak at concurrency 16 with the test
# cases; but the worst request seen, egg-crate-ill-conditioned at tolerance 1e-9 with JSON + VTP
# output and surfaces, peaks at 0.68 GiB (the files are built in full before --max-response-bytes
# discards them), two of them at once at 1.11 GiB. Hence a 2 GiB limit over a 512 MiB request. Queued
# requests are bounded by --max-queue x --max-message-bytes (256 x 1 MiB): a 24x24 rational patch is
# 20 KiB on the wire, so 1 MiB leaves a wide margin.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: zonotrace-server
  labels:
    app.kubernetes.io/name: zonotrace-server
    app.kubernetes.io/component: grpc-server
spec:
  replicas: 2
  revisionHistoryLimit: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: zonotrace-server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: zonotrace-server
        app.kubernetes.io/component: grpc-server
    spec:
      automountServiceAccountToken: false
      enableServiceLinks: false
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: zonotrace-server
          image: zonotrace-server:0.1.0
          imagePullPolicy: IfNotPresent
          # The image's ENTRYPOINT is `zonotrace-server --listen 0.0.0.0:50051`; these replace its CMD.
          args:
            - --threads=2
            - --shutdown-grace=20
            - --max-queue=256
            - --max-message-bytes=1048576
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            runAsGroup: 10001
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            privileged: false
            capabilities:
              drop:
                - ALL
            seccompProfile:
              type: RuntimeDefault
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          # grpc.health.v1 of the service itself: SERVING from start-up until SIGTERM. The health service
          # runs on gRPC's own threads, not the intersection workers, so it answers under full load
          # (about 20 ms during the soak).
          startupProbe:
            grpc:
              port: 50051
              service: zonotrace.v1.Intersector
            periodSeconds: 1
            failureThreshold: 30
          readinessProbe:
            grpc:
              port: 50051
              service: zonotrace.v1.Intersector
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 1
            successThreshold: 1
          livenessProbe:
            grpc:
              port: 50051
              service: zonotrace.v1.Intersector
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            preStop:
              sleep:
                seconds: 5
---
apiVersion: v1
kind: Service
metadata:
  name: zonotrace-server
  labels:
    app.kubernetes.io/name: zonotrace-server
    app.kubernetes.io/component: grpc-server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: zonotrace-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
