# One frame as a Kubernetes Indexed Job: completion index I of N renders samples
# [I*SPP/N, (I+1)*SPP/N) (pathregen render --sample-range) into a shared volume; the
# merge Job below runs once the parts are done:
#   kubectl apply -f deploy/k8s/render-job.yaml
#   kubectl wait --for=condition=complete job/pathregen-parts --timeout=24h
#   kubectl apply -f deploy/k8s/merge-job.yaml
# The image must hold the pathregen binary and the NVIDIA Vulkan driver (the NVIDIA
# container toolkit with NVIDIA_DRIVER_CAPABILITIES including graphics).
apiVersion: batch/v1
kind: Job
metadata:
  name: pathregen-parts
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: pathregen:latest
          env:
            - { name: SPP, value: "1024" }
            - { name: TASKS, value: "8" }
            - { name: WIDTH, value: "1920" }
            - { name: HEIGHT, value: "1080" }
            - { name: SCENE, value: /scenes/scene.gltf }
            - { name: NVIDIA_DRIVER_CAPABILITIES, value: "compute,utility,graphics" }
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -e
              I=$JOB_COMPLETION_INDEX
              A=$(( I * SPP / TASKS )); B=$(( (I + 1) * SPP / TASKS ))
              [ "$B" -gt "$A" ] || exit 0
              exec pathregen render "$SCENE" --width "$WIDTH" --height "$HEIGHT" \
                --sample-range "$A..$B" -o "/parts/part-$(printf %05d "$I").exr"
          resources:
            limits: { nvidia.com/gpu: 1 }
          volumeMounts:
            - { name: parts, mountPath: /parts }
            - { name: scenes, mountPath: /scenes, readOnly: true }
      volumes:
        - name: parts
          persistentVolumeClaim: { claimName: pathregen-parts }
        - name: scenes
          persistentVolumeClaim: { claimName: pathregen-scenes }
