# The batch job (zonotrace batch, issue 16) as a Kubernetes Indexed Job: one shard of the candidate face
# pairs per completion index, the same split as `zonotrace batch --shard I/N` and as the tasks of
# `python -m zonotrace.cluster` (pair k goes to shard k mod N). Then zonotrace-batch-merge.yaml joins the
# shards into one JSON Lines file, the records of the single-process job in its order:
#   kubectl apply -f docker/k8s/zonotrace-batch-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/zonotrace-batch
#   kubectl apply -f docker/k8s/zonotrace-batch-merge.yaml
# Checked offline by tools/k8s/validate (strict schemas, Kubernetes 1.34 and 1.37; ctest K8s.Manifest).
#
# Image: docker/Dockerfile.batch (the `zonotrace` CLI built with the batch job: OCCT, CGAL, OpenSubdiv),
# same user and read-only root as the server image. Models and outputs live on one ReadWriteMany volume:
# /data/models/A.step, /data/models/B.step (copy them in first), /data/out/ (the shards and the merge).
#
# Retries: a pod that fails (node lost, OOM-killed) is retried for its index alone (backoffLimitPerIndex),
# and --resume continues the index's shard file (its finished pairs are kept, a record cut off by the kill
# is redone), so every pair is done once. The merge refuses a face pair present twice and reports missing
# ones (exit 2). activeDeadlineSeconds bounds the whole job; --pair-time-limit bounds each face pair.
# Resources: --threads 2 per pod, CPU-bound, so 2 CPUs; memory: the models, the broad phase and two face
# pairs at a time (screw.step x moved copy peaks at 60 MiB, linkrods' self-check at about 100 MiB).
# Scaling (bench/README.md, "Distributed batch"): N = completions shards, `parallelism` pods at a time.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: zonotrace-batch-data
  labels:
    app.kubernetes.io/name: zonotrace-batch
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: zonotrace-batch
  labels:
    app.kubernetes.io/name: zonotrace-batch
spec:
  completionMode: Indexed
  completions: 16                 # N shards: keep in step with --shard .../16 below and the merge
  parallelism: 8
  backoffLimitPerIndex: 3
  maxFailedIndexes: 0             # one index out of retries fails the job (its pairs would be missing)
  activeDeadlineSeconds: 86400
  ttlSecondsAfterFinished: 604800
  template:
    metadata:
      labels:
        app.kubernetes.io/name: zonotrace-batch
        app.kubernetes.io/component: shard
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
      terminationGracePeriodSeconds: 30   # SIGTERM: the CLI writes its finished pairs and a summary (exit 143)
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: zonotrace-batch
          image: zonotrace-batch:0.1.0
          imagePullPolicy: IfNotPresent
          # JOB_COMPLETION_INDEX is set by the Job controller in every pod of an Indexed Job.
          command:
            - /usr/local/bin/zonotrace
          args:
            - batch
            - /data/models/A.step
            - /data/models/B.step
            - --shard=$(JOB_COMPLETION_INDEX)/16
            - --threads=2
            - --pair-time-limit=10
            - --progress=json
            - --resume
            - --output=/data/out/shard-$(JOB_COMPLETION_INDEX).jsonl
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
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: zonotrace-batch-data
