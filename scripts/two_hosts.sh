#!/usr/bin/env bash
# Several hosts, shown on one machine: two network namespaces joined by a veth pair, each with an
# address of its own (nothing leaves the machine), the ROS master, the learner and the recorder on
# the "learner host", two agents (sim + reward + actor each) on the "agent host", each side with
# ROS_IP set to its own address as docs/ros.md's recipe says. It trains for a few thousand
# iterations, checks from the bag and the learner's TrainStats that both agents' experience reached
# the learner and its weights reached both actors, and that every node listens on its host's
# address or loopback, nowhere else (and on loopback only without ROS_IP). Everything it made is
# removed at the end, also when interrupted. Needs root (ip netns).
#   bash scripts/two_hosts.sh [--iterations 6000] [--out DIR] [--compare]
# --compare also runs the same training with both sides in one namespace on loopback (one host)
# and prints both rates. Last line:
#   two_hosts: agents=2 iterations=N experience_from=2 weights_to=2 ok=yes
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ITERATIONS=6000
OUT=""
COMPARE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --iterations) ITERATIONS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --compare) COMPARE=1; shift ;;
    -h|--help) sed -n '2,/^set -e/{/^#/p}' "$0"; exit 0 ;;
    *) echo "two_hosts.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$ITERATIONS" =~ ^[1-9][0-9]*$ ]] || { echo "two_hosts.sh: --iterations '$ITERATIONS' is not a positive integer" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "two_hosts.sh: needs root (ip netns)" >&2; exit 2; }
command -v ip > /dev/null || { echo "two_hosts.sh: needs iproute2 (ip)" >&2; exit 2; }
[ -f "$ROOT/catkin_ws/devel/setup.bash" ] || bash "$ROOT/scripts/setup.sh"
OUT="${OUT:-$(mktemp -d "${TMPDIR:-/tmp}/uav_dqn_two_hosts.XXXXXX")}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

# Names and addresses of this call's own (the pid keeps two calls apart).
TAG=$(( $$ % 100000 ))
NET=$(( 16 + $$ % 200 ))
LEARNER_NS="uavdqn_l$TAG" AGENT_NS="uavdqn_a$TAG"
LEARNER_IP="10.231.$NET.1" AGENT_IP="10.231.$NET.2"
PORT=11311
cleanup() {
  local ns pid
  for ns in "$LEARNER_NS" "$AGENT_NS"; do
    ip netns list 2>/dev/null | grep -qw "$ns" || continue
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -INT "$pid" 2>/dev/null || true; done
  done
  sleep 2
  for ns in "$LEARNER_NS" "$AGENT_NS"; do
    ip netns list 2>/dev/null | grep -qw "$ns" || continue
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null || true; done
    ip netns del "$ns" 2>/dev/null || true  # its end of the veth pair goes with it
  done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$LEARNER_NS"
ip netns add "$AGENT_NS"
ip link add "vl$TAG" type veth peer name "va$TAG"
ip link set "vl$TAG" netns "$LEARNER_NS"
ip link set "va$TAG" netns "$AGENT_NS"
ip -n "$LEARNER_NS" addr add "$LEARNER_IP/24" dev "vl$TAG"
ip -n "$AGENT_NS" addr add "$AGENT_IP/24" dev "va$TAG"
for ns in "$LEARNER_NS" "$AGENT_NS"; do ip -n "$ns" link set lo up; done
ip -n "$LEARNER_NS" link set "vl$TAG" up
ip -n "$AGENT_NS" link set "va$TAG" up
echo "two_hosts: learner host $LEARNER_IP ($LEARNER_NS), agent host $AGENT_IP ($AGENT_NS)"

# A command on a host: the project's environment with that host's ROS_IP (empty: none). on_exec
# replaces the calling shell (every step execs the next), so that start_on's pid is the command's.
on_exec() {  # NS ROS_IP MASTER_URI COMMAND...
  local ns="$1" rosip="$2" master="$3"; shift 3
  exec ip netns exec "$ns" env -u ROS_HOSTNAME -u LD_PRELOAD -u UAV_DQN_BIND_ADDR ${rosip:+ROS_IP=$rosip} \
    ROS_MASTER_URI="$master" ROS_HOME="$OUT/ros_home" ROOT="$ROOT" \
    bash -c 'source "$ROOT/scripts/ros_env.sh"; exec "$@"' on "$@"
}
on() { ( on_exec "$@" ); }  # in the foreground
start_on() {  # LOG NS ROS_IP MASTER_URI COMMAND...: in the background; STARTED is its pid
  local log="$1"; shift
  ( trap - INT TERM EXIT; exec > "$log" 2>&1; on_exec "$@" ) &
  STARTED=$!
}
COMMON=(world:=long_corridor camera:=small agents:=2 max_iterations:="$ITERATIONS" torch_threads:=1
        algorithm:="$ROOT/test/config/tiny.yaml")

# Listening TCP sockets of a namespace: every local address must be one of the allowed ones.
listening_ok() {  # NS ALLOWED...
  local ns="$1" bad; shift
  bad="$(ip netns exec "$ns" ss -Hltn | awk '{print $4}' | sed 's/:[0-9]*$//; s/^\[//; s/\]$//' | sort -u |
         grep -vxF "$(printf '%s\n' "$@")" || true)"
  [ -z "$bad" ] || { echo "two_hosts: $ns listens on $(echo $bad) beyond $*" >&2; return 1; }
}
# Without ROS_IP a host's nodes listen on loopback only (a master alone, for a moment).
start_on "$OUT/loopback_check.log" "$AGENT_NS" "" "http://localhost:$PORT" roscore -p "$PORT"
for _ in $(seq 100); do  # until roscore is whole (master, its launch server, rosout)
  on "$AGENT_NS" "" "http://localhost:$PORT" rosnode list 2>/dev/null | grep -qx /rosout && break
  sleep 0.2
done
LOOPBACK_OK=yes
listening_ok "$AGENT_NS" 127.0.0.1 ::1 || LOOPBACK_OK=no
for pid in $(ip netns pids "$AGENT_NS"); do kill -INT "$pid" 2>/dev/null || true; done
for _ in $(seq 50); do [ -z "$(ip netns pids "$AGENT_NS")" ] && break; sleep 0.2; done

run_pair() {  # LABEL RUN_DIR LEARNER_NS LEARNER_IP AGENT_NS AGENT_IP: the learner, then the agents, until the learner ends
  local label="$1" run="$2" lns="$3" lip="$4" ans="$5" aip="$6" master="http://$4:$PORT" agents_pid
  rm -rf "$run"; mkdir -p "$run"
  start_on "$OUT/$label.learner.log" "$lns" "$lip" "$master" roslaunch -p "$PORT" uav_dqn train.launch \
    with_agents:=false "${COMMON[@]}" run_dir:="$run"
  local learner_pid=$STARTED
  for _ in $(seq 100); do on "$lns" "$lip" "$master" rosparam get /learner/active_run_dir > /dev/null 2>&1 && break; sleep 0.3; done
  start_on "$OUT/$label.agents.log" "$ans" "$aip" "$master" roslaunch uav_dqn train.launch with_learner:=false \
    record:=false "${COMMON[@]}"
  agents_pid=$STARTED
  if [ "$label" = two_hosts ]; then  # while it trains: who listens where, once every node is up
    local nodes="" want="/learner /run_recorder /uav0/actor /uav0/sim /uav0/reward /uav1/actor /uav1/sim /uav1/reward" n
    for _ in $(seq 240); do
      nodes="$(on "$lns" "$lip" "$master" rosnode list 2>/dev/null || true)"
      local missing=0
      for n in $want; do echo "$nodes" | grep -qx "$n" || missing=1; done
      [ "$missing" = 0 ] && break
      sleep 0.25
    done
    SECURE=yes
    for n in $want; do echo "$nodes" | grep -qx "$n" || { echo "two_hosts: node $n never came up" >&2; SECURE=no; }; done
    listening_ok "$lns" "$lip" 127.0.0.1 ::1 || SECURE=no
    listening_ok "$ans" "$aip" 127.0.0.1 ::1 || SECURE=no
    ip netns exec "$lns" ss -Hltn | grep -q "$lip:" || { echo "two_hosts: nothing listens on $lip" >&2; SECURE=no; }
    ip netns exec "$ans" ss -Hltn | grep -q "$aip:" || { echo "two_hosts: nothing listens on $aip" >&2; SECURE=no; }
  fi
  local rc=0
  timeout 1800 tail --pid="$learner_pid" -f /dev/null || rc=$?
  kill -INT "$agents_pid" 2>/dev/null || true
  wait "$agents_pid" 2>/dev/null || true
  wait "$learner_pid" 2>/dev/null || true
  [ "$rc" = 0 ] || { echo "two_hosts: the $label training did not end in 30 minutes" >&2; return 1; }
}

run_pair two_hosts "$OUT/run" "$LEARNER_NS" "$LEARNER_IP" "$AGENT_NS" "$AGENT_IP"
/usr/bin/python3 "$ROOT/scripts/experiment.py" reindex "$OUT/run" > /dev/null 2>&1 || true

# What crossed: from the learner host's bag (recorded there) and the learner's own TrainStats.
read -r ITER FROM TO RATE < <(/usr/bin/python3 - "$OUT/run" <<'EOF'
import glob, sys
import rosbag
steps, agents_exp, versions, stats = {}, set(), {}, []
for path in sorted(glob.glob(sys.argv[1] + "/train_*.bag")):
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages():
            if topic.endswith("/experience"):
                agents_exp.add(topic.split("/")[1])
            elif topic.endswith("/episode_stats"):
                versions[msg.agent] = max(versions.get(msg.agent, 0), msg.policy_version)
            elif topic == "/learner/train_stats":
                stats.append((msg.header.stamp.to_sec(), msg.env_steps))
weights_to = sum(1 for v in versions.values() if v > 0)  # version 0: the weights before any update
if len(stats) >= 2:
    (ta, sa), (tb, sb) = stats[len(stats) // 5], stats[-1]  # after the start-up
    rate = (sb - sa) / (tb - ta) if tb > ta else 0.0
else:
    rate = 0.0
print(stats[-1][1] if stats else 0, len(agents_exp), weights_to, f"{rate:.2f}")
EOF
)
echo "two_hosts: experience recorded on the learner host from ${FROM} agents; updated weights used by ${TO} actors;" \
     "listening: two hosts ${SECURE:-no}, loopback only without ROS_IP ${LOOPBACK_OK}"
echo "two_hosts: iterations_per_s=$RATE across the veth pair (the learner's TrainStats, after the first fifth)"
if [ "$COMPARE" = 1 ]; then  # the same training on one host: both sides in the learner's namespace, on loopback
  run_pair one_host "$OUT/one_host" "$LEARNER_NS" 127.0.0.1 "$LEARNER_NS" 127.0.0.1
  /usr/bin/python3 "$ROOT/scripts/experiment.py" reindex "$OUT/one_host" > /dev/null 2>&1 || true
  ONE="$(/usr/bin/python3 -c '
import glob, sys, rosbag
s = [(m.header.stamp.to_sec(), m.env_steps) for p in sorted(glob.glob(sys.argv[1] + "/train_*.bag"))
     for _, m, _ in rosbag.Bag(p).read_messages(topics=["/learner/train_stats"])]
(ta, sa), (tb, sb) = s[len(s) // 5], s[-1]
print(f"{(sb - sa) / (tb - ta):.2f}")' "$OUT/one_host")"
  echo "two_hosts: one_host_iterations_per_s=$ONE (the same launches in one namespace on loopback)"
fi
OK=no
[ "$FROM" = 2 ] && [ "$TO" = 2 ] && [ "${SECURE:-no}" = yes ] && [ "$LOOPBACK_OK" = yes ] && [ "$ITER" -ge "$ITERATIONS" ] && OK=yes
echo "two_hosts: agents=2 iterations=$ITER experience_from=$FROM weights_to=$TO ok=$OK"
[ "$OK" = yes ]
