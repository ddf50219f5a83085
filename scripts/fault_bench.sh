#!/usr/bin/env bash
# Fault benchmark: TRIALS short training runs, each with one node killed by SIGKILL at a random
# moment (learner, actor, sim, reward, recorder in turn), then continued the way the README says:
# the recorder respawns; any other node ends the launch (they are required), and the run is
# started again with resume:=true after its bags are reindexed (scripts/reindex_bags.sh). Each
# trial checks that the run completes to max_iterations, that the resumed learner starts from the
# last checkpoint written before the kill (nothing before it is lost), that every bag it wrote is
# readable by rosbag info, and that no process of the run is left. Last line:
#   fault_bench: trials=N survived=N lost_updates_max=N unreadable_bags=N orphans=N
#   bash scripts/fault_bench.sh [--trials 20] [--iterations 2500] [--nodes "learner actor sim reward run_recorder"]
#                               [--algorithm FILE] [--seed S] [--out DIR]
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn
TRIALS=20
nodes=(learner actor sim reward run_recorder)
ITERATIONS=2500
ALGORITHM="$ROOT/test/config/tiny.yaml"
SEED=1
OUT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --trials) TRIALS="$2"; shift 2 ;;
    --iterations) ITERATIONS="$2"; shift 2 ;;
    --algorithm) ALGORITHM="$2"; shift 2 ;;
    --nodes) read -r -a nodes <<< "$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "fault_bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$TRIALS" =~ ^[0-9]+$ && "$ITERATIONS" =~ ^[0-9]+$ ]] || { echo "fault_bench.sh: --trials and --iterations take integers" >&2; exit 2; }
[ -f "$ALGORITHM" ] || { echo "fault_bench.sh: no algorithm file $ALGORITHM" >&2; exit 2; }
OUT="${OUT:-$(mktemp -d /tmp/uav_dqn_fault_bench_XXXXXX)}"
mkdir -p "$OUT"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"
RANDOM=$SEED

survived=0 lost_max=0 unreadable=0 orphans=0
for ((t = 0; t < TRIALS; t++)); do
  node="${nodes[$((t % ${#nodes[@]}))]}"
  run="$OUT/trial$t"
  rm -rf "$run"
  port=$((20000 + RANDOM % 20000))
  # A kill moment: a random iteration in the training phase (after the random steps).
  target=$(( ITERATIONS / 4 + RANDOM % (ITERATIONS / 2) ))
  ROS_MASTER_URI="http://localhost:$port" setsid roslaunch -p "$port" uav_dqn train.launch algorithm:="$ALGORITHM" \
    max_iterations:="$ITERATIONS" max_episode_steps:=200 run_dir:="$run" seed:="$t" bag_split_mb:=4 \
    checkpoint_every_updates:=200 > "$OUT/trial${t}_0.log" 2>&1 &
  launch=$!
  ports="$port"
  killed=""
  for ((w = 0; w < 1200; w++)); do  # up to 10 minutes
    sleep 0.5
    kill -0 "$launch" 2>/dev/null || break
    if [ -z "$killed" ] && [ "$(last_iteration "$OUT/trial${t}_0.log")" -ge "$target" ]; then
      pid="$(for p in $(descendants "$launch"); do tr '\0' ' ' < /proc/$p/cmdline 2>/dev/null | grep -q "__name:=$node " && echo "$p"; done | head -n 1)"
      [ -n "$pid" ] && kill -KILL "$pid" && killed="$pid"
    fi
  done
  kill -0 "$launch" 2>/dev/null && { kill -INT "$launch"; sleep 20; kill -KILL $(descendants "$launch") 2>/dev/null; }
  wait "$launch" 2>/dev/null
  saved=$(grep -oE "saved .* at [0-9]+ updates" "$OUT/trial${t}_0.log" | tail -n 1 | grep -oE "[0-9]+ updates" | grep -oE "[0-9]+" || echo 0)
  # Continued the README's way: reindex what the killed recorder left, resume until done.
  resumed_at=""
  for ((r = 1; r <= 3; r++)); do
    bash "$ROOT/scripts/reindex_bags.sh" "$run" > /dev/null
    training_done "$OUT/trial${t}_$((r - 1)).log" && break
    port=$((20000 + RANDOM % 20000))
    ports="$ports $port"
    resume=true  # killed before its first checkpoint: nothing to resume, start again
    [ -f "$run/checkpoint.pt" ] || resume=false
    ROS_MASTER_URI="http://localhost:$port" timeout 600 roslaunch -p "$port" uav_dqn train.launch \
      algorithm:="$ALGORITHM" max_iterations:="$ITERATIONS" max_episode_steps:=200 run_dir:="$run" seed:="$t" \
      resume:="$resume" bag_split_mb:=4 checkpoint_every_updates:=200 > "$OUT/trial${t}_$r.log" 2>&1
    [ -z "$resumed_at" ] && resumed_at=$(grep -oE "resumed .* at [0-9]+ updates" "$OUT/trial${t}_$r.log" | grep -oE "[0-9]+ updates" | grep -oE "[0-9]+")
  done
  done_log=""
  for f in "$OUT"/trial${t}_*.log; do training_done "$f" && { done_log=$f; break; }; done
  lost=0
  [ -n "$resumed_at" ] && [ "$resumed_at" -lt "$saved" ] && lost=$((saved - resumed_at))
  [ "$lost" -gt "$lost_max" ] && lost_max=$lost
  bad=0
  for b in "$run"/*.bag; do
    [ -e "$b" ] || continue
    rosbag info "$b" > /dev/null 2>&1 || bad=$((bad + 1))
  done
  [ -n "$(ls "$run"/*.bag.active 2>/dev/null)" ] && bad=$((bad + $(ls "$run"/*.bag.active | wc -l)))
  unreadable=$((unreadable + bad))
  left=0  # processes still on one of the trial's masters
  for p in $ports; do left=$((left + $(grep -lsa "ROS_MASTER_URI=http://localhost:$p" /proc/[0-9]*/environ 2>/dev/null | wc -l))); done
  orphans=$((orphans + left))
  ok=no
  if [ -n "$done_log" ] && [ -n "$killed" ] && [ "$lost" -eq 0 ] && [ "$bad" -eq 0 ] && [ "$left" -eq 0 ]; then
    ok=yes; survived=$((survived + 1))
  fi
  echo "trial $t: killed $node (pid ${killed:-none}) near iteration $target; last checkpoint before the kill at $saved updates, resumed at ${resumed_at:-(not needed)}; done: $([ -n "$done_log" ] && echo yes || echo no); unreadable bags $bad; processes left $left; survived: $ok"
done
echo "logs and runs: $OUT"
echo "fault_bench: trials=$TRIALS survived=$survived lost_updates_max=$lost_max unreadable_bags=$unreadable orphans=$orphans"
[ "$survived" -eq "$TRIALS" ]
