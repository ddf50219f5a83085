# Sets up whatever is missing (scripts/setup.sh) and runs the main job: a short training of the
# improved Double DQN on the embedded long corridor (5000 random steps, then 1000 of training),
# recorded, ending by itself in a few minutes; then says where the bag, the checkpoint and the logs
# are. Extra arguments go to roslaunch, e.g.
#   bash scripts/run_main.sh algorithm:=traditional world:=compact_living_room max_iterations:=20000
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
export PATH="/usr/bin:$PATH"
# Nothing open to the network: the master and every node listen on loopback unless ROS_IP or
# ROS_HOSTNAME says otherwise (agents on other hosts: README, "Several hosts").
[ -n "${ROS_IP:-}${ROS_HOSTNAME:-}" ] || export ROS_IP=127.0.0.1
set +u  # ROS setup scripts read unset variables
# shellcheck disable=SC1091
source "$ROOT/catkin_ws/devel/setup.bash"
set -u
RUNS="$ROOT/runs"
mkdir -p "$RUNS"
before="$(ls -1 "$RUNS" | sort | tail -n 1)"
roslaunch uav_dqn train.launch world:=long_corridor max_iterations:=6000 runs_root:="$RUNS" "$@"
run="$(ls -1 "$RUNS" | sort | tail -n 1)"
if [ -z "$run" ] || [ "$run" = "$before" ]; then echo "no new run under $RUNS" >&2; exit 1; fi
echo
echo "=== training finished: $RUNS/$run"
ls -lh "$RUNS/$run"
for bag in "$RUNS/$run"/*.bag; do rosbag info "$bag" | grep -E "^(path|duration|size|messages)|^ *(topics:)? */" ; done
echo "checkpoint: $RUNS/$run/checkpoint.pt   configuration: $RUNS/$run/algorithm.yaml"
echo "logs: $(readlink -f "${ROS_HOME:-$HOME/.ros}/log/latest")"
