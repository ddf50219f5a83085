# Sets up whatever is missing (scripts/setup.sh) and runs the main job: a short training of the
# improved Double DQN on the embedded long corridor (5000 random steps, then 1000 of training),
# recorded, ending by itself in a few minutes; then says where the bag, the checkpoint and the logs
# are. Extra arguments go to roslaunch, e.g.
#   bash scripts/run_main.sh algorithm:=traditional world:=compact_living_room max_iterations:=20000
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"  # PATH, the workspace, loopback only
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
