#!/usr/bin/env bash
# Makes every bag a stopped recorder left in RUN_DIR readable again: rosbag reindex each
# *.bag.active, then drop .active (one that cannot be reindexed is moved aside as .broken).
#   bash scripts/reindex_bags.sh RUN_DIR        (the ROS environment: scripts/ros_env.sh)
set -uo pipefail
[ $# -eq 1 ] && [ -d "$1" ] || { echo "usage: reindex_bags.sh RUN_DIR" >&2; exit 2; }
status=0
for b in "$1"/*.bag.active; do
  [ -e "$b" ] || continue
  echo "   reindexing $b (left by a stopped recorder)"
  if rosbag reindex --output-dir="$1" "$b" > /dev/null 2>&1; then
    mv -f "$b" "${b%.active}"
  else
    echo "   cannot reindex $b; moved aside as $b.broken" >&2
    mv -f "$b" "$b.broken"
    status=1
  fi
done
rm -f "$1"/*.orig.active
exit $status
