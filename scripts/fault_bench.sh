#!/usr/bin/env bash
# Fault benchmark: TRIALS short training runs, each with one node killed by SIGKILL at a random
# moment (learner, actor, sim, reward, recorder in turn), then continued the way the README says:
# the recorder respawns; any other node ends the launch (they are required), and the run is
# started again with resume:=true after its bags are reindexed (scripts/experiment.py reindex). Each
# trial checks that the run completes to max_iterations, that the resumed learner starts from the
# last checkpoint written before the kill (nothing before it is lost), that every bag it wrote is
# readable by rosbag info, and that no process of the run is left. Last line:
#   fault_bench: trials=N survived=N lost_updates_max=N unreadable_bags=N orphans=N
#   bash scripts/fault_bench.sh [--trials 20] [--iterations 2500] [--nodes "learner actor sim reward run_recorder"]
#                               [--algorithm FILE] [--seed S] [--jobs N] [--out DIR]
# --jobs N runs N trials side by side (each on masters of its own); the trials and their report
# are the same whatever N is.
set -uo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn
TRIALS=20
JOBS=1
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
    --jobs) JOBS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "fault_bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$TRIALS" =~ ^[0-9]+$ && "$ITERATIONS" =~ ^[0-9]+$ && "$JOBS" =~ ^[1-9][0-9]*$ ]] || { echo "fault_bench.sh: --trials and --iterations take integers, --jobs a positive one" >&2; exit 2; }
[ -f "$ALGORITHM" ] || { echo "fault_bench.sh: no algorithm file $ALGORITHM" >&2; exit 2; }
OUT="${OUT:-$(mktemp -d /tmp/uav_dqn_fault_bench_XXXXXX)}"
mkdir -p "$OUT"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"
RANDOM=$SEED

# One trial: T NODE TARGET PORT0 PORT1 PORT2 PORT3 (a launch, up to three resumes, a port each).
# Writes its report line to trialT.line and its figures to trialT.result:
#   survived(0/1) lost_updates unreadable_bags processes_left
trial() {
  local t="$1" node="$2" target="$3"
  shift 3
  local ports_left=("$@")
  local run="$OUT/trial$t"
  rm -rf "$run"
  local port="${ports_left[0]}" ports="${ports_left[0]}"
  ROS_MASTER_URI="http://localhost:$port" setsid roslaunch -p "$port" uav_dqn train.launch algorithm:="$ALGORITHM" \
    max_iterations:="$ITERATIONS" max_episode_steps:=200 run_dir:="$run" seed:="$t" bag_split_mb:=4 \
    checkpoint_every_updates:=200 > "$OUT/trial${t}_0.log" 2>&1 &
  local launch=$! killed="" pid w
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
  local saved
  saved=$(grep -oE "saved .* at [0-9]+ updates" "$OUT/trial${t}_0.log" | tail -n 1 | grep -oE "[0-9]+ updates" | grep -oE "[0-9]+" || echo 0)
  # Continued the README's way: reindex what the killed recorder left, resume until done.
  local resumed_at="" r resume
  for ((r = 1; r <= 3; r++)); do
    /usr/bin/python3 "$ROOT/scripts/experiment.py" reindex "$run" > /dev/null
    [ -f "$run/done" ] && break  # the learner's own sign of a finished training
    port="${ports_left[$r]}"
    ports="$ports $port"
    resume=true  # killed before its first checkpoint: nothing to resume, start again
    [ -f "$run/checkpoint.pt" ] || resume=false
    ROS_MASTER_URI="http://localhost:$port" timeout 600 roslaunch -p "$port" uav_dqn train.launch \
      algorithm:="$ALGORITHM" max_iterations:="$ITERATIONS" max_episode_steps:=200 run_dir:="$run" seed:="$t" \
      resume:="$resume" bag_split_mb:=4 checkpoint_every_updates:=200 > "$OUT/trial${t}_$r.log" 2>&1
    [ -z "$resumed_at" ] && resumed_at=$(grep -oE "resumed .* at [0-9]+ updates" "$OUT/trial${t}_$r.log" | grep -oE "[0-9]+ updates" | grep -oE "[0-9]+")
  done
  local done_log=""
  [ -f "$run/done" ] && done_log="$run/done"
  local lost=0
  [ -n "$resumed_at" ] && [ "$resumed_at" -lt "$saved" ] && lost=$((saved - resumed_at))
  local bad=0 b
  for b in "$run"/*.bag; do
    [ -e "$b" ] || continue
    rosbag info "$b" > /dev/null 2>&1 || bad=$((bad + 1))
  done
  [ -n "$(ls "$run"/*.bag.active 2>/dev/null)" ] && bad=$((bad + $(ls "$run"/*.bag.active | wc -l)))
  local left=0 p  # processes still on one of the trial's masters
  for p in $ports; do left=$((left + $(grep -lsa "ROS_MASTER_URI=http://localhost:$p" /proc/[0-9]*/environ 2>/dev/null | wc -l))); done
  local ok=0
  [ -n "$done_log" ] && [ -n "$killed" ] && [ "$lost" -eq 0 ] && [ "$bad" -eq 0 ] && [ "$left" -eq 0 ] && ok=1
  echo "trial $t: killed $node (pid ${killed:-none}) near iteration $target; last checkpoint before the kill at $saved updates, resumed at ${resumed_at:-(not needed)}; done: $([ -n "$done_log" ] && echo yes || echo no); unreadable bags $bad; processes left $left; survived: $([ "$ok" -eq 1 ] && echo yes || echo no)" > "$OUT/trial$t.line"
  echo "$ok $lost $bad $left" > "$OUT/trial$t.result"
}

# The random draws in this shell, in trial order (a trial's kill moment and its four ports), so a
# seed gives the same trials whatever --jobs is; ports distinct across the whole benchmark, below the
# ephemeral range and free when drawn (scripts/free_port.py says why).
declare -A taken=()
EPHEMERAL_LOW=$(awk '{print $1}' /proc/sys/net/ipv4/ip_local_port_range 2>/dev/null || echo 32768)
draw_port() {
  local p
  while :; do
    p=$((20000 + RANDOM % (EPHEMERAL_LOW > 21000 ? EPHEMERAL_LOW - 20000 : 12000)))
    [ -z "${taken[$p]:-}" ] && free_port "$p" && break
  done
  taken[$p]=1
  port=$p
}
running=0
for ((t = 0; t < TRIALS; t++)); do
  node="${nodes[$((t % ${#nodes[@]}))]}"
  # A kill moment: a random iteration in the training phase (after the random steps).
  target=$(( ITERATIONS / 4 + RANDOM % (ITERATIONS / 2) ))
  trial_ports=()
  for r in 0 1 2 3; do draw_port; trial_ports+=("$port"); done
  rm -f "$OUT/trial$t.line" "$OUT/trial$t.result"
  trial "$t" "$node" "$target" "${trial_ports[@]}" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
done
wait
survived=0 lost_max=0 unreadable=0 orphans=0
for ((t = 0; t < TRIALS; t++)); do
  cat "$OUT/trial$t.line" 2>/dev/null || echo "trial $t: no result (the trial's shell ended early; logs in $OUT)"
  read -r ok lost bad left < "$OUT/trial$t.result" 2>/dev/null || { ok=0 lost=0 bad=0 left=0; }
  survived=$((survived + ok))
  [ "$lost" -gt "$lost_max" ] && lost_max=$lost
  unreadable=$((unreadable + bad))
  orphans=$((orphans + left))
done
echo "logs and runs: $OUT"
echo "fault_bench: trials=$TRIALS survived=$survived lost_updates_max=$lost_max unreadable_bags=$unreadable orphans=$orphans"
[ "$survived" -eq "$TRIALS" ]
