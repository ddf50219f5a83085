#!/usr/bin/env bash
# Do the tests catch a learner that trains, only worse? Applies each one-line break of
# test/mutants.txt to a scratch copy of the repository, rebuilds the target that must catch it,
# runs its command there and counts the break as killed when the command fails. Each target's
# command first runs once without any break: one that fails or times out by itself would "kill"
# every mutant, so the check stops there. A kill is told by how the command ended: a failing
# assertion (exit 1..123), a timeout (124: the 900 s limit) or a crash (a signal, exit >= 125).
# Prints a line per mutant and then `mutation_check: mutants=N killed=K (assertion A, crash C,
# timeout T) survived=S`, naming the survivors; exits non-zero when one survives or a break no
# longer applies (its text is not in its file exactly once, or it does not build). The repository
# itself is never touched.
#   bash scripts/mutation_check.sh [--list FILE] [--only N] [--scratch DIR]
# The scratch copy keeps its build between calls (the first builds what the targets need: minutes;
# then each mutant rebuilds its target). Run it after changing the learner, the replay, the actor
# or the reward, and when adding a mutant; CI does not (time).
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LIST="$ROOT/test/mutants.txt"
ONLY=""
SCRATCH="${TMPDIR:-/tmp}/uav_dqn_mutation"
while [ $# -gt 0 ]; do
  case "$1" in
    --list) LIST="$2"; shift 2 ;;
    --only) ONLY="$2"; shift 2 ;;
    --scratch) SCRATCH="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -e/{/^#/p}' "$0"; exit 0 ;;
    *) echo "mutation_check.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$LIST" ] || { echo "mutation_check.sh: no list $LIST" >&2; exit 2; }

# The scratch copy: the repository's files (not its workspace, runs or git), its own workspace.
COPY="$SCRATCH/repo"
mkdir -p "$COPY"
# Synced by content: a file that differs from the copy's is written anew (its mtime now, so the
# build takes it: also a file a stopped or earlier call left mutated); an equal one is left as it
# is, so what was built from it stays built.
/usr/bin/python3 - "$ROOT" "$COPY" <<'EOF'
import os, shutil, sys
root, copy = sys.argv[1:]
for d, dirs, files in os.walk(root):
    rel = os.path.relpath(d, root)
    if rel == ".":
        dirs[:] = [x for x in dirs if x not in ("catkin_ws", "runs", ".git")]
    os.makedirs(os.path.join(copy, rel), exist_ok=True)
    for f in files:
        src, dst = os.path.join(d, f), os.path.join(copy, rel, f)
        if os.path.islink(src):
            continue
        with open(src, "rb") as a:
            data = a.read()
        if os.path.exists(dst):
            with open(dst, "rb") as b:
                if b.read() == data:
                    continue
        shutil.copyfile(src, dst)
        shutil.copymode(src, dst)
EOF
mkdir -p "$COPY/catkin_ws/src/uav_dqn"
for entry in "$COPY"/*; do
  name="$(basename "$entry")"
  case "$name" in catkin_ws | runs) continue ;; esac
  [ -e "$COPY/catkin_ws/src/uav_dqn/$name" ] || ln -s "../../../$name" "$COPY/catkin_ws/src/uav_dqn/$name"
done
ROOT_SAVED="$ROOT"
export PATH="/usr/bin:$PATH"
cd "$COPY/catkin_ws"
LOG="$SCRATCH/build.log"
# Configured only: each mutant builds its own target (and what that needs) from the sources as they are.
catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
  cmake_check_build_system > "$LOG" 2>&1 || { tail -n 30 "$LOG" >&2; echo "mutation_check: the scratch copy does not configure" >&2; exit 1; }
ROOT="$COPY"
# shellcheck disable=SC1091
source "$COPY/scripts/ros_env.sh"  # the scratch workspace, nothing open to the network

mutants=0 killed=0 survived=0 broken=0 n=0 by_assertion=0 by_crash=0 by_timeout=0
survivors=()
declare -A baseline_ok=()  # "target|command" pairs that passed without a break
cp "$LIST" "$SCRATCH/mutants.txt"  # read from a copy: the list may change while this runs
while IFS= read -r line; do
  case "$line" in '' | '#'*) continue ;; esac
  n=$((n + 1))
  [ -z "$ONLY" ] || [ "$ONLY" = "$n" ] || continue
  if ! fields="$(/usr/bin/python3 -c '
import sys
f = [x.strip() for x in sys.argv[1].split(" ::: ")]
if len(f) != 5: sys.exit("a mutant needs 5 fields separated by \" ::: \", got %d" % len(f))
print("\x1f".join(f))' "$line")"; then
    echo "mutant $n: malformed line: $line" >&2; broken=$((broken + 1)); continue
  fi
  IFS=$'\x1f' read -r file from to target cmd <<< "$fields"
  mutants=$((mutants + 1))
  # The command without the break first (once per target and command).
  if [ -z "${baseline_ok["$target|$cmd"]:-}" ]; then
    status=0
    make -C build "$target" -j"$(nproc)" > "$SCRATCH/baseline_$n.log" 2>&1 || status=$?
    [ "$status" = 0 ] && { timeout 900 bash -c "$cmd" >> "$SCRATCH/baseline_$n.log" 2>&1 || status=$?; }
    if [ "$status" != 0 ]; then
      echo "mutation_check: $target's command fails (exit $status) without any break: $cmd (see $SCRATCH/baseline_$n.log);" \
           "no mutant of it can be judged" >&2
      exit 1
    fi
    baseline_ok["$target|$cmd"]=1
  fi
  # The break, applied exactly once (the text is matched with its leading spaces as written).
  if ! /usr/bin/python3 - "$COPY/$file" "$line" <<'EOF'
import sys
path, line = sys.argv[1], sys.argv[2]
_, frm, to, _, _ = line.split(" ::: ")
frm, to = frm.rstrip(), to.rstrip()
src = open(path).read()
if src.count(frm) != 1:
    sys.exit(f"{src.count(frm)} matches")
open(path, "w").write(src.replace(frm, to))
EOF
  then
    echo "mutant $n ($file): its text is not in the file exactly once: $from" >&2
    broken=$((broken + 1)); cp "$ROOT_SAVED/$file" "$COPY/$file"; continue
  fi
  verdict=""
  status=0
  if ! make -C build "$target" -j"$(nproc)" > "$SCRATCH/mutant_$n.log" 2>&1; then
    verdict="did not build"; broken=$((broken + 1))
  elif timeout 900 bash -c "$cmd" >> "$SCRATCH/mutant_$n.log" 2>&1; then
    verdict="SURVIVED"; survived=$((survived + 1)); survivors+=("$n ($file: $from)")
  else
    status=$?
    killed=$((killed + 1))
    if [ "$status" = 124 ]; then verdict="killed by a timeout"; by_timeout=$((by_timeout + 1))
    elif [ "$status" -ge 125 ]; then verdict="killed by a crash (exit $status)"; by_crash=$((by_crash + 1))
    else verdict="killed by an assertion"; by_assertion=$((by_assertion + 1)); fi
  fi
  echo "mutant $n: $verdict  $file: '$from' -> '$to' ($target)"
  cp "$ROOT_SAVED/$file" "$COPY/$file"  # restored (newer than its objects: the next build of a target takes it back)
done < "$SCRATCH/mutants.txt"
for s in "${survivors[@]}"; do echo "survivor: mutant $s"; done
echo "mutation_check: mutants=$mutants killed=$killed (assertion $by_assertion, crash $by_crash, timeout $by_timeout)" \
     "survived=$survived$([ "$broken" = 0 ] || echo " broken=$broken")"
[ "$survived" = 0 ] && [ "$broken" = 0 ]
