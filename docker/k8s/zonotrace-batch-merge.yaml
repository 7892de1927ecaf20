# The merge after the Indexed Job zonotrace-batch (zonotrace-batch-job.yaml): `zonotrace merge` joins the
# 16 shard files into /data/out/all.jsonl (records sorted by face pair, as the single-process job writes
# them; one summary; exit 2 when a shard is missing or unfinished, 1 when two shards hold the same pair).
# Apply it once the Job is complete (kubectl wait --for=condition=complete job/zonotrace-batch).
apiVersion: batch/v1
kind: Job
metadata:
  name: zonotrace-batch-merge
  labels:
    app.kubernetes.io/name: zonotrace-batch
spec:
  completions: 1
  backoffLimit: 2
  activeDeadlineSeconds: 3600
  ttlSecondsAfterFinished: 604800
  template:
    metadata:
      labels:
        app.kubernetes.io/name: zonotrace-batch
        app.kubernetes.io/component: merge
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: zonotrace-merge
          image: zonotrace-batch:0.1.0
          imagePullPolicy: IfNotPresent
          command:
            - /usr/local/bin/zonotrace
          args:      # the 16 shards of zonotrace-batch-job.yaml, listed: no shell in the command
            - merge
            - /data/out/shard-0.jsonl
            - /data/out/shard-1.jsonl
            - /data/out/shard-2.jsonl
            - /data/out/shard-3.jsonl
            - /data/out/shard-4.jsonl
            - /data/out/shard-5.jsonl
            - /data/out/shard-6.jsonl
            - /data/out/shard-7.jsonl
            - /data/out/shard-8.jsonl
            - /data/out/shard-9.jsonl
            - /data/out/shard-10.jsonl
            - /data/out/shard-11.jsonl
            - /data/out/shard-12.jsonl
            - /data/out/shard-13.jsonl
            - /data/out/shard-14.jsonl
            - /data/out/shard-15.jsonl
            - --output=/data/out/all.jsonl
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
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: zonotrace-batch-data
