# The catalog benchmark split over a Kubernetes cluster: an Indexed Job whose pod k runs shard k of
# SHARDS from the project's image (docker/Dockerfile), then one merge. Each pod writes its shard's
# results under RESULTS_DIR/shard-k; a shared volume (here a PersistentVolumeClaim "milepost-results")
# collects them, and
#   milepost-benchmark merge --out RESULTS_DIR/all RESULTS_DIR/shard-*
# makes the report. Keep `completions` and `parallelism` equal to SHARDS. The whole catalog (48
# scenarios x seeds 1-2 at 1000 m) is 96 clip pairs: 8 shards of 12, about 25 min each on 2 cores.
#   kubectl apply -f docker/benchmark-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: milepost-benchmark
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: benchmark
          image: milepost:latest
          workingDir: /opt/milepost
          env:
            - name: SHARDS
              value: "8"
            - name: SCENARIOS
              value: "*"
            - name: SEEDS
              value: "1-2"
            - name: LENGTH_M
              value: "1000"
            - name: WORK_DIR
              value: /cache
            - name: RESULTS_DIR
              value: /results
          # JOB_COMPLETION_INDEX is set by the Job controller in every pod of an Indexed Job. Exit 1
          # (a clip fails) is a result, not a pod failure; exit 2 (an error) restarts the pod, which
          # resumes: its finished clips are in RESULTS_DIR.
          command:
            - sh
            - -c
            - >-
              milepost-benchmark run --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --scenarios "$SCENARIOS" --seeds "$SEEDS" --length-m "$LENGTH_M" --jobs 1
              --work "$WORK_DIR" --out "$RESULTS_DIR/shard-$JOB_COMPLETION_INDEX";
              test $? -le 1
          resources:
            requests:
              cpu: "2"
              memory: 6Gi
          volumeMounts:
            - name: cache
              mountPath: /cache
            - name: results
              mountPath: /results
      volumes:
        - name: cache
          emptyDir: {}
        - name: results
          persistentVolumeClaim:
            claimName: milepost-results
