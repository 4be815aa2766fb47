# `ray up docs/cluster/ray-up.yaml`: an N-node CPU cluster for step-sim (Ray cluster
# launcher). Every node installs the project from a checkout of this repository at the
# same commit as the driver (results are identical only for identical code).
# Replace the provider block with your cloud's (aws / gcp / azure) or keep "local" for
# machines you already have (list their addresses under worker_ips).
cluster_name: step-sim

max_workers: 63            # 64 nodes: the head plus 63 workers
upscaling_speed: 1.0
idle_timeout_minutes: 10

provider:
  type: local
  head_ip: HEAD_ADDRESS
  worker_ips: [WORKER_1_ADDRESS, WORKER_2_ADDRESS]   # ... one per worker node

auth:
  ssh_user: ubuntu

# the same files on every node: the repository (rsync'ed from the driver's checkout)
file_mounts:
  /home/ubuntu/step-sim: .

setup_commands:
  - sudo apt-get update -qq && sudo apt-get install -y -qq python3.11 python3.11-venv libegl1 libgl1 libosmesa6
  - cd /home/ubuntu/step-sim && make setup-dist   # venv, CPU torch, mujoco, ray (extra 'dist')

head_start_ray_commands:
  - /home/ubuntu/step-sim/.venv/bin/ray stop
  - >-
    MUJOCO_GL=egl OMP_NUM_THREADS=1 /home/ubuntu/step-sim/.venv/bin/ray start --head
    --port=6379 --num-cpus=$(nproc) --include-dashboard=false

worker_start_ray_commands:
  - /home/ubuntu/step-sim/.venv/bin/ray stop
  - >-
    MUJOCO_GL=egl OMP_NUM_THREADS=1 /home/ubuntu/step-sim/.venv/bin/ray start
    --address=$RAY_HEAD_IP:6379 --num-cpus=$(nproc)
