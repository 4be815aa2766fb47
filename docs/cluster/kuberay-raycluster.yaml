# KubeRay RayCluster for step-sim: one head and a scalable group of CPU-only workers.
# `kubectl apply -f docs/cluster/kuberay-raycluster.yaml` (KubeRay operator installed).
# IMAGE: an image with this repository at the driver's commit installed by
# `make setup-dist` (for example built FROM python:3.11-slim with libegl1 libgl1
# libosmesa6), its .venv on PATH.
apiVersion: ray.io/v1
kind: RayCluster
metadata:
  name: step-sim
spec:
  rayVersion: "2.61.0"
  headGroupSpec:
    rayStartParams:
      num-cpus: "0"            # the head schedules; the learner / driver runs here
      dashboard-host: "127.0.0.1"
    template:
      spec:
        containers:
          - name: ray-head
            image: IMAGE
            env:
              - {name: MUJOCO_GL, value: egl}
              - {name: OMP_NUM_THREADS, value: "1"}
            resources:
              requests: {cpu: "2", memory: 8Gi}
              limits: {cpu: "2", memory: 8Gi}
            ports:
              - {containerPort: 6379, name: gcs}
              - {containerPort: 10001, name: client}
  workerGroupSpecs:
    - groupName: cpu
      replicas: 8
      minReplicas: 1
      maxReplicas: 64
      rayStartParams:
        num-cpus: "2"
      template:
        spec:
          containers:
            - name: ray-worker
              image: IMAGE
              env:
                - {name: MUJOCO_GL, value: egl}
                - {name: OMP_NUM_THREADS, value: "1"}
              resources:
                requests: {cpu: "2", memory: 6Gi}
                limits: {cpu: "2", memory: 6Gi}
