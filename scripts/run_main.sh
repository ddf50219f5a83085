#!/bin/bash
# Sets up whatever is missing (scripts/setup.sh) and runs the main job. Until the training pipeline
# lands, that is a scripted flight through the embedded long corridor, printing what the drone sees
# (image size, colour) and earns (depth score, reward) at every step. Extra arguments go to
# roslaunch, e.g.  bash scripts/run_main.sh world:=compact_living_room steps:=200
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
export PATH="/usr/bin:$PATH"
set +u  # ROS setup scripts read unset variables
# shellcheck disable=SC1091
source "$ROOT/catkin_ws/devel/setup.bash"
set -u
exec roslaunch uav_dqn fly.launch "$@"
