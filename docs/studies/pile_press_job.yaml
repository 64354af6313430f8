# The pile-press study (docs/studies/pile_press.toml) as a Kubernetes Indexed Job: pod K of
# `completions` gets JOB_COMPLETION_INDEX = K from Kubernetes and runs shard K of
# STUDY_SHARD_COUNT (which must equal `completions`: Kubernetes does not export it), writing
# /results/pile_press.shard-K-of-8.csv on a shared volume. When the Job has completed, merge:
#   kubectl apply -f docs/studies/pile_press_job.yaml
#   kubectl wait --for=condition=complete job/pile-press-study --timeout=30m
#   # then, in any pod with the volume (or a second Job running the same image):
#   pile_press_study --merge 8 --out /results
# The image holds target/release/examples/pile_press_study as /app/pile_press_study and the
# study file as /app/pile_press.toml (e.g. a two-line Dockerfile FROM debian:stable-slim).
apiVersion: batch/v1
kind: Job
metadata:
  name: pile-press-study
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: lagrangian-study:0.1.0
          command: ["/app/pile_press_study", "--study", "/app/pile_press.toml", "--out", "/results", "--quiet"]
          env:
            - name: STUDY_SHARD_COUNT
              value: "8"
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests: { cpu: "2", memory: 256Mi }
            limits: { cpu: "2", memory: 512Mi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: study-results   # ReadWriteMany, shared by the pods and the merge
