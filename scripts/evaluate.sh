#!/usr/bin/env bash
# Validation flights with an exit status that says whether they ran: evaluate.launch on a ROS
# master of its own (loopback only), its output as roslaunch prints it (less the line that calls
# the report node's normal end a death), then one last line: where the results are, or why there
# are none. Exits 0 only when every flight was flown and reported (flights.csv holds them all).
#   bash scripts/evaluate.sh [evaluate.launch ARGS...]
#   bash scripts/evaluate.sh checkpoint:=results/policy/policy.pt camera:=d435 flights:=50
#   bash scripts/evaluate.sh policy:=reactive world:=compact_living_room flights:=50 run_dir:=flights/reactive
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[ -f "$ROOT/catkin_ws/devel/setup.bash" ] || bash "$ROOT/scripts/setup.sh" || exit 1
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"  # PATH, the workspace, loopback only
log="$(mktemp "${TMPDIR:-/tmp}/uav_dqn_evaluate.XXXXXX")"
trap 'rm -f "$log"' EXIT
for try in 1 2 3; do
  port="$(free_port)" || { echo "evaluate: no free port for a ROS master" >&2; exit 1; }
  ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_dqn evaluate.launch "$@" 2>&1 | tee "$log" |
    grep --line-buffered -vE 'REQUIRED process \[[^]]*flight_report[^]]*\] has died|^process has (died|finished cleanly)|^log file: .*flight_report'
  master_port_taken "$log" || break
  echo "evaluate: port $port was taken before its master started; another" >&2
done
# The report node names its directory and the number of flights when it starts.
line="$(grep -oE 'flight_report: [0-9]+ validation flights of .* into .*' "$log" | tail -n 1)"
if [ -z "$line" ]; then
  echo "evaluate: failed: no flight was flown (the errors are above)" >&2
  exit 1
fi
wanted="$(echo "$line" | sed -E 's/^flight_report: ([0-9]+) validation flights.*/\1/')"
dir="$(echo "$line" | sed -E 's/^.* into (.*)$/\1/' | sed -E 's/\x1b\[[0-9;]*m//g')"
if [ ! -f "$dir/flights.csv" ]; then
  echo "evaluate: failed: $dir/flights.csv was not written (the errors are above)" >&2
  exit 1
fi
flown=$(( $(wc -l < "$dir/flights.csv") - 1 ))
if [ "$flown" != "$wanted" ]; then
  echo "evaluate: failed: $flown of $wanted flights in $dir/flights.csv" >&2
  exit 1
fi
echo "evaluate: $flown flights; results in $dir (flights.csv, flights.md$([ -f "$dir/flights_0.bag" ] && echo ", flights_0.bag"))"
