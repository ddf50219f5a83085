#!/usr/bin/env bash
# The held-out benchmark: flies trained policies and the reference policies (random, reactive,
# gap) through the suite's worlds (config/benchmark/suite.yaml): 50 flights in the worlds FIRST..
# FIRST+49 of each generator family, from seed ranges no training draws, and 50 in each of the
# paper's worlds; the same starts for every policy. Then OUT/benchmark_RANGE.md: per world and
# overall, each policy's mean flight with its 95 % interval, its successes, and its paired
# difference to the reactive and the gap rule with the verdicts (scripts/benchmark_report.py).
#   bash scripts/benchmark.sh --out DIR [--range selection|test] [--policy NAME=CHECKPOINT]...
#                             [--references "random reactive gap"] [--suite FILE] [--camera PRESET]
#                             [--selection RECORD.yaml [--force-reason TEXT]] [--clean-depth]
#   bash scripts/benchmark.sh --out bench --camera d435 --policy shipped=results/policy/policy.pt
# --range selection (default) is for choosing checkpoints and settings, as often as needed; test is
# for the claims, flown once at the end: it needs --selection, a committed selection record of the
# choice it tests (scripts/selection.py record), flies only the record's policies, marks the record
# flown, and refuses a second test flight of it unless --force-reason says why (the report prints it). --camera flies every policy, the reference rules too, with
# another camera preset than the suite's (d435: the depth camera model, for policies trained with
# it); the same worlds and starts; --clean-depth flies it with its true depth (the depth camera
# model off). Use its own --out: flights of two cameras do not mix. Flights already in OUT (a flights.csv with every flight)
# are kept: a new policy costs only its own flights, and a stopped call continues where it was.
# The suite's generated worlds are checked against its digests first: a generator that changed
# stops the benchmark (exit 2) rather than change what its figures mean.
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT=""
RANGE=selection
REFERENCES="random reactive gap"
SUITE="$ROOT/config/benchmark/suite.yaml"
CAMERA_OVERRIDE=""
SELECTION=""
FORCE_REASON=""
CLEAN_DEPTH=false
POLICIES=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --range) RANGE="$2"; shift 2 ;;
    --policy) POLICIES+=("$2"); shift 2 ;;
    --references) REFERENCES="$2"; shift 2 ;;
    --suite) SUITE="$2"; shift 2 ;;
    --camera) CAMERA_OVERRIDE="$2"; shift 2 ;;
    --selection) SELECTION="$2"; shift 2 ;;
    --force-reason) FORCE_REASON="$2"; shift 2 ;;
    --clean-depth) CLEAN_DEPTH=true; shift ;;
    -h|--help) sed -n '2,/^[^#]/{/^#/p}' "$0"; exit 0 ;;
    *) echo "benchmark.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$OUT" ] || { echo "benchmark.sh: --out DIR is required" >&2; exit 2; }
case "$RANGE" in selection|test) ;; *) echo "benchmark.sh: --range '$RANGE' is not selection or test" >&2; exit 2 ;; esac
[ -f "$SUITE" ] || { echo "benchmark.sh: no suite file $SUITE" >&2; exit 2; }
for r in $REFERENCES; do
  case "$r" in random|reactive|gap) ;; *) echo "benchmark.sh: reference '$r' is not random, reactive or gap" >&2; exit 2 ;; esac
done
for p in ${POLICIES[@]+"${POLICIES[@]}"}; do
  name="${p%%=*}" path="${p#*=}"
  [[ "$p" == *=* && "$name" =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "benchmark.sh: --policy '$p' is not NAME=CHECKPOINT" >&2; exit 2; }
  case "$name" in random|reactive|gap) echo "benchmark.sh: --policy name '$name' is a reference's" >&2; exit 2 ;; esac
  [ -f "$path" ] || { echo "benchmark.sh: --policy $name: no checkpoint $path" >&2; exit 2; }
done
SELECTION_POLICIES=()
for p in ${POLICIES[@]+"${POLICIES[@]}"}; do SELECTION_POLICIES+=(--policy "$p"); done
if [ "$RANGE" = test ]; then
  [ -n "$SELECTION" ] || { echo "benchmark.sh: --range test needs --selection RECORD.yaml: the committed choice it tests (scripts/selection.py record)" >&2; exit 2; }
  /usr/bin/python3 "$ROOT/scripts/selection.py" check --record "$SELECTION" --force-reason "$FORCE_REASON" \
    ${SELECTION_POLICIES[@]+"${SELECTION_POLICIES[@]}"} || exit 2
elif [ -n "$SELECTION" ]; then
  echo "benchmark.sh: --selection is for --range test" >&2; exit 2
fi
[ -f "$ROOT/catkin_ws/devel/setup.bash" ] || bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

# The suite, as shell variables (python3-yaml comes with ROS).
suite_vars="$(/usr/bin/python3 - "$SUITE" "$RANGE" "$ROOT/config/worlds" <<'EOF'
import shlex, sys, yaml
s = yaml.safe_load(open(sys.argv[1]))
r = sys.argv[2]
first, last = (int(x) for x in str(s["ranges"][r]).split("-"))
assert last - first + 1 >= s["flights"], f"the {r} range holds fewer worlds than flights"
for k, v in {"NAME": s["name"], "SEED": s["seed"], "FLIGHTS": s["flights"], "CAP": s["distance_cap_m"],
             "CAMERA": s["camera"], "APPEARANCE": s["appearance"], "FIRST": first, "LAST": last,
             "FAMILIES": " ".join(s["families"]), "WORLDS": " ".join(s["worlds"]),
             "DIGESTS": " ".join(f"{f}={s['digests'][r][f]}" for f in s["families"])}.items():
    print(f"{k}={shlex.quote(str(v))}")
import hashlib, os
worlds_dir = sys.argv[3]
for w in s["worlds"]:
    got = hashlib.sha256(open(os.path.join(worlds_dir, w + ".yaml"), "rb").read()).hexdigest()[:16]
    want = s.get("world_digests", {}).get(w)
    if got != want:
        sys.exit(f"benchmark.sh: the paper's world {w} is not suite {s['name']}'s (digest {got}, the suite pins {want}): "
                 "the world changed; make a new suite (config/benchmark) instead of comparing across it")
EOF
)" || exit 2
eval "$suite_vars"
if [ -n "$CAMERA_OVERRIDE" ]; then
  [ -f "$ROOT/config/camera/$CAMERA_OVERRIDE.yaml" ] || { echo "benchmark.sh: --camera '$CAMERA_OVERRIDE' is not a preset of config/camera" >&2; exit 2; }
  CAMERA="$CAMERA_OVERRIDE"
fi
for d in $DIGESTS; do
  family="${d%%=*}" want="${d#*=}"
  got="$(rosrun uav_dqn world_tool digest "$family:$FIRST-$LAST")"
  if [ "$got" != "$want" ]; then
    echo "benchmark.sh: the generator's $family:$FIRST-$LAST worlds are not suite $NAME's (digest $got, the suite pins" \
         "$want): the generator changed; make a new suite (config/benchmark) instead of comparing across it" >&2
    exit 2
  fi
done
echo "benchmark: suite $NAME, $RANGE range ($FIRST-$LAST), $FLIGHTS flights per world, camera $CAMERA$([ "$CLEAN_DEPTH" = true ] && echo ' (its true depth)'), into $OUT"

fly() {  # DIR WORLD POLICY-ARGS...: one flight set, kept when complete
  local dir="$1" world="$2"; shift 2
  if [ -f "$dir/flights.csv" ] && [ $(( $(wc -l < "$dir/flights.csv") - 1 )) -eq "$FLIGHTS" ]; then return 0; fi
  rm -rf "$dir" && mkdir -p "$(dirname "$dir")"
  local t0; t0=$(date +%s)
  bash "$ROOT/scripts/evaluate.sh" world:="$world" seed:="$SEED" flights:="$FLIGHTS" distance_cap_m:="$CAP" \
    camera:="$CAMERA" appearance:="$APPEARANCE" clean_depth:="$CLEAN_DEPTH" record_observations:=false run_dir:="$dir" "$@" \
    > "$dir.log" 2>&1 || { echo "benchmark.sh: flights failed, see $dir.log" >&2; tail -n 3 "$dir.log" >&2; return 1; }
  echo "  $(tail -n 1 "$dir.log") [$(( $(date +%s) - t0 )) s]"
}
STATUS=0
for family in $FAMILIES $WORLDS; do
  if [[ " $FAMILIES " == *" $family "* ]]; then world="$family:$FIRST-$((FIRST + FLIGHTS - 1))" key="$RANGE/$family"
  else world="$family" key="worlds/$family"; fi
  echo "== $world"
  for r in $REFERENCES; do
    fly "$OUT/$key/$r" "$world" policy:="$r" label:="$r" || STATUS=1
  done
  for p in ${POLICIES[@]+"${POLICIES[@]}"}; do
    fly "$OUT/$key/${p%%=*}" "$world" checkpoint:="$(cd "$(dirname "${p#*=}")" && pwd)/$(basename "${p#*=}")" \
      label:="${p%%=*}" || STATUS=1
  done
done
if [ "$RANGE" = test ] && [ "$STATUS" = 0 ]; then  # flown: the record is marked (a second flight needs a reason)
  /usr/bin/python3 "$ROOT/scripts/selection.py" mark --record "$SELECTION" --force-reason "$FORCE_REASON" --out "$OUT" || STATUS=1
fi
/usr/bin/python3 "$ROOT/scripts/benchmark_report.py" --suite "$SUITE" --range "$RANGE" --camera "$CAMERA" \
  $([ "$CLEAN_DEPTH" = true ] && echo --clean-depth) --out "$OUT" || STATUS=1
exit $STATUS
