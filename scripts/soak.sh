#!/usr/bin/env bash
# Soak test (not a CI test): train.launch for MINUTES of wall time, every node's resident memory
# sampled every 30 s into OUT/rss.csv; at the end, per node, the RSS growth after the replay has
# filled (capacity frames received): the median of the last ten minutes against that of the first ten
# (goal: under 5 %), and the bag's size per hour and per 150,000 iterations.
#   bash scripts/soak.sh [--minutes 60] [--algorithm tuned] [--out DIR] [train.launch args ...]
# Or watch a train.launch that is already running (an experiment.py reproduce training, say) instead of
# starting one: its log is the roslaunch's stdout, its algorithm and run_dir its arguments; it is
# left running at the end.
#   bash scripts/soak.sh --attach ROSLAUNCH_PID [--minutes 60] [--out DIR]
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn
MINUTES=60
ALGORITHM=tuned
OUT=""
ATTACH=""
ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MINUTES="$2"; shift 2 ;;
    --algorithm) ALGORITHM="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --attach) ATTACH="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) ARGS+=("$1"); shift ;;
  esac
done
[[ "$MINUTES" =~ ^[0-9]+$ ]] || { echo "soak.sh: --minutes takes an integer" >&2; exit 2; }
OUT="${OUT:-$(mktemp -d /tmp/uav_dqn_soak_XXXXXX)}"
mkdir -p "$OUT"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"
if [ -n "$ATTACH" ]; then
  [[ "$ATTACH" =~ ^[0-9]+$ ]] && tr '\0' ' ' < "/proc/$ATTACH/cmdline" 2>/dev/null | grep -q "roslaunch.*train.launch" \
    || { echo "soak.sh: --attach $ATTACH is not a running roslaunch of train.launch" >&2; exit 2; }
  launch_arg() { tr '\0' '\n' < "/proc/$ATTACH/cmdline" | grep -oE "^$1:=.*" | tail -n 1 | cut -d= -f2-; }
  ALGORITHM="$(launch_arg algorithm)"; ALGORITHM="${ALGORITHM:-tuned}"
  LOG="$(readlink "/proc/$ATTACH/fd/1")"
  RUN="$(launch_arg run_dir)"
  [ -f "$LOG" ] && [ -d "$RUN" ] || { echo "soak.sh: pid $ATTACH has no log file on stdout or no run_dir:= directory" >&2; exit 2; }
  launch=$ATTACH
else
  LOG="$OUT/launch.log"
  RUN="$OUT/run"
fi
case "$ALGORITHM" in */*) ;; *) ALGORITHM="$ROOT/config/algorithms/$ALGORITHM.yaml" ;; esac
[ -f "$ALGORITHM" ] || { echo "soak.sh: no algorithm file $ALGORITHM" >&2; exit 2; }
CAPACITY=$(grep -oE "capacity: *[0-9]+" "$ALGORITHM" | grep -oE "[0-9]+" | head -n 1)
CAPACITY=${CAPACITY:-10000}
if [ -z "$ATTACH" ]; then
  port="$(free_port)"
  ROS_MASTER_URI="http://localhost:$port" setsid roslaunch -p "$port" uav_dqn train.launch algorithm:="$ALGORITHM" \
    max_iterations:=0 run_dir:="$RUN" "${ARGS[@]}" > "$LOG" 2>&1 &
  launch=$!
  trap 'kill -INT $launch 2>/dev/null' EXIT
fi
bag_bytes() { cat "$RUN"/*.bag "$RUN"/*.bag.active 2>/dev/null | wc -c; }
start=$(date +%s)
it0=$(last_iteration "$LOG") bytes0=$(bag_bytes)
echo "seconds,iteration,node,rss_kb" > "$OUT/rss.csv"
while [ $(( $(date +%s) - start )) -lt $(( MINUTES * 60 )) ] && kill -0 "$launch" 2>/dev/null; do
  sleep 30
  it=$(last_iteration "$LOG")
  for p in $(descendants "$launch"); do
    name=$(tr '\0' '\n' < /proc/$p/cmdline 2>/dev/null | grep -oE "^__name:=.*" | cut -d= -f2)
    [ -z "$name" ] && name=$(cat /proc/$p/comm 2>/dev/null)
    rss=$(awk '/^VmRSS/ {print $2}' /proc/$p/status 2>/dev/null)
    [ -n "$rss" ] && echo "$(( $(date +%s) - start )),${it:-0},$name,$rss" >> "$OUT/rss.csv"
  done
done
elapsed=$(( $(date +%s) - start ))
iterations=$(( $(last_iteration "$LOG") - it0 )) bytes=$(( $(bag_bytes) - bytes0 ))  # while it watched
if [ -z "$ATTACH" ]; then
  kill -INT "$launch" 2>/dev/null
  wait "$launch" 2>/dev/null
  trap - EXIT
fi
/usr/bin/python3 - "$OUT/rss.csv" "$CAPACITY" "$elapsed" "$iterations" "$bytes" <<'EOF'
import csv, statistics, sys
path, capacity, elapsed, iterations, bag_bytes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
rows = list(csv.DictReader(open(path)))
# Growth: the median of the first ten minutes after the replay filled against that of the last ten
# (a third of the samples each when there are fewer): a checkpoint's buffers, freed again within a
# sample or two, are no growth; the peak is printed beside it.
worst = 0.0
for node in sorted({r["node"] for r in rows}):
    after = [r for r in rows if r["node"] == node and int(r["iteration"]) >= capacity]
    if len(after) < 3:
        print(f"{node}: fewer than three samples after the replay filled ({capacity} frames)")
        continue
    w = min(20, len(after) // 3)
    rss = [int(r["rss_kb"]) for r in after]
    first, last = statistics.median(rss[:w]), statistics.median(rss[-w:])
    growth = (last - first) / first * 100
    worst = max(worst, growth)
    print(f"{node}: median {first / 1024:.1f} MiB -> {last / 1024:.1f} MiB ({w} samples each) over "
          f"{int(after[-1]['seconds']) - int(after[0]['seconds'])} s after the replay filled: {growth:+.2f} %, "
          f"peak {max(rss) / 1024:.1f} MiB")
hours = elapsed / 3600
print(f"bag: {bag_bytes / 1e9:.2f} GB in {elapsed / 60:.1f} min and {iterations} iterations: "
      f"{bag_bytes / 1e9 / hours if hours else 0:.2f} GB per hour, "
      f"{bag_bytes / iterations * 150000 / 1e9 if iterations else 0:.2f} GB per 150k iterations")
print(f"soak: minutes={elapsed / 60:.0f} rss_growth_max_percent={worst:.2f} (goal < 5)")
EOF
