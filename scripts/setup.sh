#!/bin/bash
# Installs every Debian package uav_dqn needs (if missing) and builds the catkin workspace.
# Idempotent: when nothing is missing it only runs an incremental build.
# Usage (as root on Debian 12): bash scripts/setup.sh
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn

PACKAGES=(
  build-essential cmake git pkg-config
  ros-core-dev catkin python3-rostest python3-rosbag rosbash python3-roslaunch
  python3-rostopic python3-rosservice python3-rosnode python3-rosmsg python3-tf2-ros tf2-tools
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs python3-visualization-msgs
  python3-tf2-msgs python3-rosgraph-msgs python3-std-srvs python3-scipy python3-matplotlib
  librosbag-dev libtf2-ros-dev libtf2-eigen-dev libcv-bridge-dev libimage-transport-dev
  libnodelet-dev libtopic-tools-dev topic-tools rviz catkin-lint
  libtorch-dev libopenblas0-openmp python3-torch
  liboctomap-dev octomap-tools libbullet-dev libopencv-dev libeigen3-dev libembree-dev
  libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth iproute2
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then echo "[setup] error: run as root to install packages" >&2; exit 1; fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The workspace: catkin_ws/src/uav_dqn mirrors the repository root with one symlink per top-level
# entry (../../../ENTRY), never a link to the root itself: roslaunch and rostest search a package's
# tree following links, and a link back to the root would be an endless loop for them.
PKG="$ROOT/catkin_ws/src/uav_dqn"
[ -L "$PKG" ] && rm -f "$PKG"
mkdir -p "$PKG"
for entry in "$ROOT"/*; do
  name="$(basename "$entry")"
  case "$name" in catkin_ws | runs) continue ;; esac  # the workspace itself; run outputs
  [ -e "$entry" ] && [ ! -e "$PKG/$name" ] && ln -s "../../../$name" "$PKG/$name"
done
for link in "$PKG"/*; do [ -e "$link" ] || rm -f "$link"; done  # entries that are gone

# ROS 1 from Debian runs on /usr/bin/python3 (a pyenv python3 earlier on PATH lacks rospkg).
export PATH="/usr/bin:$PATH"
cd "$ROOT/catkin_ws"
JOBS="${UAV_DQN_JOBS:-$(nproc)}"
catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release -j"$JOBS" "$@" >build.log 2>&1 || {
  tail -n 60 build.log >&2; echo "[setup] error: build failed, see catkin_ws/build.log" >&2; exit 1; }
echo "[setup] workspace built: source $ROOT/catkin_ws/devel/setup.bash"
