# An example Ray cluster on AWS for cilia_gym studies (docs/ray.md). CPU-only: the
# simulator is CPU-bound and PPO's small networks do not need GPUs.
#
#   ray up configs/ray/aws_cluster.yaml              # from the repository root
#   ray attach configs/ray/aws_cluster.yaml          # a shell on the head node
#   ray down configs/ray/aws_cluster.yaml
#
# Every node runs the same container (Python 3.11 and Ray 2.60.0, the extra's pin) and
# installs this repository, synced to ~/cilia_gym, with its Ray extra. Checked here only
# against Ray's cluster-config schema (ray.autoscaler._private.util.validate_config); it
# has not been launched from this repository's machine, which has no cloud access.
cluster_name: cilia-gym
max_workers: 4
idle_timeout_minutes: 10

docker:
  image: rayproject/ray:2.60.0-py311-cpu
  container_name: ray_cilia_gym
  pull_before_run: true

provider:
  type: aws
  region: us-west-2
  availability_zone: us-west-2a,us-west-2b
  cache_stopped_nodes: true

auth:
  ssh_user: ubuntu

available_node_types:
  ray.head.default:
    resources: {}
    node_config:
      InstanceType: c6i.2xlarge   # 8 vCPUs: the driver, Tune and a few env runners
      BlockDeviceMappings:
        - DeviceName: /dev/sda1
          Ebs:
            VolumeSize: 100
  ray.worker.default:
    min_workers: 0
    max_workers: 4
    resources: {}
    node_config:
      InstanceType: c6i.8xlarge   # 32 vCPUs of env runners or Tune trials per node
      InstanceMarketOptions:
        MarketType: spot

head_node_type: ray.head.default

file_mounts:
  "~/cilia_gym": "."
rsync_exclude:
  - ".venv"
  - ".venv-ray"
  - "runs"
  - "**/__pycache__"

setup_commands:
  # torch's CPU wheel, as pinned in pyproject.toml; then the package with its Ray extra
  - pip install --quiet torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
  - pip install --quiet -e "$HOME/cilia_gym[ray]"

head_start_ray_commands:
  - ray stop
  - ulimit -n 65536; ray start --head --port=6379 --autoscaling-config=~/ray_bootstrap_config.yaml --dashboard-host=0.0.0.0

worker_start_ray_commands:
  - ray stop
  - ulimit -n 65536; ray start --address=$RAY_HEAD_IP:6379
