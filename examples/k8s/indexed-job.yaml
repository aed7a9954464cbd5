# A sharded cutsim batch as a Kubernetes Indexed Job: pod i evaluates shard i/4 of the meshes on
# the shared volume and writes /data/results/shard-i; JOB_COMPLETION_INDEX is set by Kubernetes
# for every pod of an Indexed Job (0 .. completions-1). When the Job has succeeded, run the merge
# (the Job below, or `cutsim merge /data/results/shard-* --out /data/results/merged` anywhere the
# volume is mounted). A pod that is retried resumes its shard (--resume).
apiVersion: batch/v1
kind: Job
metadata:
  name: cutsim-eval
spec:
  completionMode: Indexed
  completions: 4          # the number of shards: keep it equal to SHARDS below
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: cutsim
          image: registry.example.org/cutsim:latest   # an image with the cutsim binary
          env:
            - name: SHARDS
              value: "4"
          command: ["/bin/sh", "-c"]
          args:
            - |
              out=/data/results/shard-$JOB_COMPLETION_INDEX
              # --allow-failures: objects that failed are rows that say why; anything else fails the pod.
              cutsim eval /data/meshes --shard "$JOB_COMPLETION_INDEX/$SHARDS" --jobs 1 --resume --quiet \
                --allow-failures --out "$out"
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: cutsim-data }   # ReadWriteMany, shared by all pods
---
# Apply after `kubectl wait --for=condition=complete job/cutsim-eval`.
apiVersion: batch/v1
kind: Job
metadata:
  name: cutsim-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/cutsim:latest
          command: ["/bin/sh", "-c", "cutsim merge /data/results/shard-* --out /data/results/merged"]
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: cutsim-data }
