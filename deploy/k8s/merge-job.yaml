# Merges the parts of render-job.yaml into /parts/frame.exr and frame.png (run after
# `kubectl wait --for=condition=complete job/pathregen-parts`).
apiVersion: batch/v1
kind: Job
metadata:
  name: pathregen-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: pathregen:latest
          command: ["/bin/sh", "-c", "exec pathregen merge /parts/part-*.exr -o /parts/frame.exr --png"]
          volumeMounts:
            - { name: parts, mountPath: /parts }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: pathregen-parts }
