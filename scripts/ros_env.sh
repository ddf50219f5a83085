# Sourced by the scripts, or by hand from a shell (`source scripts/ros_env.sh`): ROS 1 from Debian on /usr/bin/python3, the workspace, and
# nothing open to the network beyond ROS_IP. Unless ROS_IP or ROS_HOSTNAME is set (several hosts:
# docs/ros.md, "Several hosts"), the master and every node advertise 127.0.0.1 and, through the
# loopback shim (src/tools/loopback_bind.c, preloaded), listen on loopback only.
ROOT="${ROOT:-$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
export PATH="/usr/bin:$PATH"
# Node logs line by line into the launch's log file (rosconsole and Python buffer a file otherwise).
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1 PYTHONUNBUFFERED=1
# Every node listens on loopback only, or, where ROS_IP is set (several hosts: docs/ros.md), on
# that address only: the loopback shim turns binds to every interface into binds to one address.
# ROS_HOSTNAME alone (a name, not an address) leaves the shim out: the nodes then listen everywhere.
if [ -z "${ROS_IP:-}${ROS_HOSTNAME:-}" ]; then
  export ROS_IP=127.0.0.1
fi
if [ -n "${ROS_IP:-}" ] && [ -f "$ROOT/catkin_ws/devel/lib/libuav_dqn_loopback.so" ]; then
  if [ "$ROS_IP" != 127.0.0.1 ]; then export UAV_DQN_BIND_ADDR="$ROS_IP"; else unset UAV_DQN_BIND_ADDR; fi
  case ":${LD_PRELOAD:-}:" in
    *libuav_dqn_loopback.so*) ;;
    *) export LD_PRELOAD="$ROOT/catkin_ws/devel/lib/libuav_dqn_loopback.so${LD_PRELOAD:+:$LD_PRELOAD}" ;;
  esac
fi
case $- in *u*) nounset=1 ;; *) nounset=0 ;; esac
set +u  # ROS's setup scripts read unset variables
# shellcheck disable=SC1091
source "$ROOT/catkin_ws/devel/setup.bash"
[ "$nounset" = 0 ] || set -u  # as the caller had it (a shell sourcing this by hand keeps its own)
unset nounset

# The processes a launch started: PID and every process below it (fault_bench.sh, soak.sh).
descendants() {  # PID: it and every process below it
  local pids="$1" next
  while :; do
    next="$(ps -eo pid=,ppid= | awk -v set=" $pids " 'index(set, " " $2 " ") && !index(set, " " $1 " ") {print $1}')"
    [ -z "$next" ] && break
    pids="$pids $(echo $next)"
  done
  echo "$pids"
}

# The learner's last progress line's iteration in a launch's LOG (0 before the first), for watching
# a training (soak.sh, fault_bench.sh); whether it finished is its RUN/done (the learner writes it).
last_iteration() {  # LOG
  grep -oE "learner: it [0-9]+" "$1" 2>/dev/null | tail -n 1 | grep -oE "[0-9]+$" || echo 0
}

# A TCP port that nothing holds now, for a master of one's own (roslaunch -p), drawn below the
# kernel's ephemeral range (scripts/free_port.py says why); with a PORT, whether that one is free.
free_port() {  # [PORT]
  /usr/bin/python3 "$ROOT/scripts/free_port.py" "$@"
}
