# An animation's frames as a Kubernetes Indexed Job (docs/farm.md): 600
# frames in 60 completions of 10, 12 pods at a time. Needs Kubernetes 1.29
# or later (backoffLimitPerIndex); the frames go to a ReadWriteMany claim.
apiVersion: batch/v1
kind: Job
metadata:
  name: tiger-turn
spec:
  completionMode: Indexed
  completions: 60
  parallelism: 12
  # Each index is retried up to 3 times on its own; a retry skips the
  # frames that its earlier tries finished (--skip-existing).
  backoffLimitPerIndex: 3
  maxFailedIndexes: 6
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: imp4c
          image: registry.example.org/imp4:latest
          env:
            - { name: SCENE, value: /scenes/tiger_turn.imp4 }
            - { name: FRAMES, value: "600" }
            - { name: PER_INDEX, value: "10" }
            - { name: WIDTH, value: "1920" }
            - { name: HEIGHT, value: "1080" }
            - { name: OUTPUT, value: /frames/tiger-%04d.png }
            - { name: RAYON_NUM_THREADS, value: "8" }
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              FIRST=$((JOB_COMPLETION_INDEX * PER_INDEX))
              LAST=$((FIRST + PER_INDEX - 1))
              if [ "$LAST" -ge "$FRAMES" ]; then LAST=$((FRAMES - 1)); fi
              exec imp4c "$SCENE" \
                --animate turn=0..360deg --frames "$FRAMES" --cyclic \
                --width "$WIDTH" --height "$HEIGHT" --backend cpu \
                --frame-range "$FIRST..$LAST" --skip-existing \
                -o "$OUTPUT"
          resources:
            requests: { cpu: "8", memory: 2Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: scenes, mountPath: /scenes, readOnly: true }
            - { name: frames, mountPath: /frames }
      volumes:
        - name: scenes
          configMap: { name: tiger-scenes }
        - name: frames
          # Every pod writes here at once: the claim must be ReadWriteMany
          # (NFS, CephFS, a cloud file store), not ReadWriteOnce.
          persistentVolumeClaim: { claimName: tiger-frames }
---
# The frames' volume, shared by every pod of the Job.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: tiger-frames
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests: { storage: 20Gi }
