#!/usr/bin/env bash
# The paper's comparison, end to end: trains every algorithm on every world for every seed, flies
# the validation flights of each trained policy and of the two reference policies (random,
# reactive) in its world, in its world under looks never drawn in training (config/appearance/
# unseen.yaml) and in a generated world none of them saw, computes the training metrics
# from the bags, and writes OUT/report.md with the Tables 2-5 analogues (mean and 95 % confidence
# interval), the verdicts and the plots.
#   bash scripts/reproduce.sh [--iterations N] [--seeds "0 1 2"] [--worlds "long_corridor compact_living_room"]
#                             [--algorithms "traditional improved tuned"] [--ablations] [--flights N]
#                             [--distance-cap M] [--unseen-world random:SEED|none] [--unseen-looks yes|no]
#                             [--camera pedra|small] [--appearance randomized|fixed] [--agents N] [--out DIR]
#                             [--results DIR] [--from DIR] [--jobs N] [--torch-threads N]
#                             [--precision float32|bfloat16|auto]
# Defaults: the paper's camera (320x180 rendered, 103x103 for the network), a randomised look per
# training episode, and float32 arithmetic for learner and actors on every CPU (the presets' `auto`
# would pick bfloat16 where the CPU has bfloat16 units, and the seeds of one report would then differ
# in more than their seed).
# Finished pieces (a run marked done, a directory with flights.csv) are kept; a training run that
# was stopped continues from its last checkpoint (resume:=true; a bag left .active is reindexed).
# So an interrupted reproduction continues where it stopped when run again with the same --out,
# and a later call with other --seeds, --worlds or --algorithms adds them to the same report.
# --results DIR copies what is worth committing (report, settings, commands, timings, metrics CSVs and
# plots, flights.csv/md, each flight set's steps.csv and trajectories.png; no bags, no checkpoints) into DIR.
# --from DIR starts a new --out from such a folder (a committed results/, on a new machine): its seeds
# are kept as they are (flights and metrics; they are not trained again) and the report aggregates
# them with the seeds this call trains, under the same settings.
# --jobs N runs up to N trainings at once (each takes its learner's threads and about 0.4 of a core
# for the sim, the actor and the recorder); the validation flights always run one at a time, after
# every training, also across calls side by side on one --out. --torch-threads N gives each learner
# N LibTorch threads (2, as train.launch): on a 2-core machine a learner's second thread buys nothing
# beside its sim, and --jobs 2 --torch-threads 1 does about 1.3x the work of one training (README,
# "Reproduction").
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"  # -P: the repository, also when called through catkin_ws/src/uav_dqn

ITERATIONS=150000
SEEDS="0 1 2"
WORLDS="long_corridor compact_living_room"
ALGORITHMS="traditional improved tuned"
UNSEEN="random:7"
UNSEEN_LOOKS=yes
CAMERA=pedra
APPEARANCE=randomized
RESULTS=""
FLIGHTS=10
DISTANCE_CAP=100
AGENTS=1
OUT=""
FROM=""
ABLATIONS=0
JOBS=1
TORCH_THREADS=2
PRECISION=float32
while [ $# -gt 0 ]; do
  case "$1" in
    --iterations) ITERATIONS="$2"; shift 2 ;;
    --seeds) SEEDS="$2"; shift 2 ;;
    --worlds) WORLDS="$2"; shift 2 ;;
    --algorithms) ALGORITHMS="$2"; shift 2 ;;
    --ablations) ABLATIONS=1; shift ;;
    --flights) FLIGHTS="$2"; shift 2 ;;
    --distance-cap) DISTANCE_CAP="$2"; shift 2 ;;
    --agents) AGENTS="$2"; shift 2 ;;
    --jobs) JOBS="$2"; shift 2 ;;
    --torch-threads) TORCH_THREADS="$2"; shift 2 ;;
    --precision) PRECISION="$2"; shift 2 ;;
    --unseen-world) UNSEEN="$2"; shift 2 ;;
    --unseen-looks) UNSEEN_LOOKS="$2"; shift 2 ;;
    --camera) CAMERA="$2"; shift 2 ;;
    --appearance) APPEARANCE="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --results) RESULTS="$2"; shift 2 ;;
    --from) FROM="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^[^#]/{/^#/p}' "$0"; exit 0 ;;  # the comment block at the top
    *) echo "reproduce.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for n in "$ITERATIONS" "$FLIGHTS" "$AGENTS" "$JOBS" "$TORCH_THREADS"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce.sh: '$n' is not a positive integer" >&2; exit 2; }
done
case "$PRECISION" in float32|bfloat16|auto) ;; *) echo "reproduce.sh: --precision '$PRECISION' is not float32, bfloat16 or auto" >&2; exit 2 ;; esac
[[ "$DISTANCE_CAP" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "reproduce.sh: --distance-cap '$DISTANCE_CAP' is not a number" >&2; exit 2; }
for s in $SEEDS; do [[ "$s" =~ ^[0-9]+$ ]] || { echo "reproduce.sh: seed '$s' is not a non-negative integer" >&2; exit 2; }; done
[ "$ABLATIONS" = 1 ] && ALGORITHMS="$ALGORITHMS plus_feature_noise plus_lstm plus_prioritized plus_dynamic_exploration"
OUT="${OUT:-$HOME/uav_dqn_runs/reproduce_$(date +%Y%m%d-%H%M%S)}"
if [ -n "$FROM" ]; then
  [ -f "$FROM/settings.txt" ] || { echo "reproduce.sh: --from $FROM holds no settings.txt: not a results folder" >&2; exit 2; }
  [ ! -f "$OUT/settings.txt" ] || { echo "reproduce.sh: --from starts a new reproduction, but $OUT holds one" >&2; exit 2; }
fi
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"  # absolute, as FROM and RESULTS: copy_results reads them from inside another folder
[ -z "$FROM" ] || FROM="$(cd "$FROM" && pwd)"
[ -z "$RESULTS" ] || { mkdir -p "$RESULTS"; RESULTS="$(cd "$RESULTS" && pwd)"; }

[ -f "$ROOT/catkin_ws/devel/setup.bash" ] || bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"  # PATH, the workspace, loopback only

for a in $ALGORITHMS; do
  [ -f "$(algorithm_file "$a")" ] || { echo "reproduce.sh: no algorithm '$a' ($(algorithm_file "$a"))" >&2; exit 2; }
done

# Each launch on a master of its own, so that nothing is shared with a running ROS graph: a port free
# when drawn, and another if it was taken before the master bound it (then nothing had started).
launch() {  # LOG ARGS...
  local log="$1" port try rc; shift
  for try in 1 2 3; do
    port="$(free_port)" || return 1
    rc=0
    ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_dqn "$@" > "$log" 2>&1 || rc=$?
    master_port_taken "$log" || return $rc
    echo "reproduce.sh: port $port was taken before its master started; another" >&2
  done
  return 1
}
# Validation flights through scripts/evaluate.sh: its status says whether every flight was flown.
evaluate() {  # LOG ARGS...
  local log="$1"; shift
  bash "$ROOT/scripts/evaluate.sh" "$@" > "$log" 2>&1
}
timed() {  # PHASE WORLD POLICY SEED COMMAND... : its status is the command's
  local phase="$1" world="$2" policy="$3" seed="$4" rc=0; shift 4
  local t0; t0=$(date +%s%N)
  "$@" 8>&- || rc=$?  # 8: the flights' lock (below), not held by a ROS process that outlives this call
  # Trainings side by side append to timings.csv, and one that starts over rewrites it: one at a time.
  { flock 9; echo "$phase,$world,$policy,$seed,$(( ($(date +%s%N) - t0) / 1000000 )),$MACHINE" >> "$OUT/timings.csv"; } \
    9> "$OUT/.timings.lock"
  return $rc
}
# A training that starts over from zero replaces the one of that seed: the pieces timed for the old
# one (here, or in a folder copied by --from) are no part of the results and leave timings.csv.
forget_training_time() {  # WORLD ALGO SEED
  { flock 9
    awk -F, -v w="$1" -v a="$2" -v s="$3" '!($1 == "train" && $2 == w && $3 == a && $4 == s)' "$OUT/timings.csv" \
      > "$OUT/timings.csv.tmp" && mv "$OUT/timings.csv.tmp" "$OUT/timings.csv"
  } 9> "$OUT/.timings.lock"
}
# The machine each phase ran on (seeds of one report may come from several): CPU, cores, precision.
MACHINE="$(lscpu | sed -n 's/^Model name: *//p' | head -1 | tr -d ',') / $(nproc) cores / $(
  grep -qE 'amx_bf16|avx512_bf16' /proc/cpuinfo && echo "bfloat16 units" || echo "no bfloat16 units")"
[ -f "$OUT/timings.csv" ] || echo "phase,world,policy,seed,milliseconds,machine" > "$OUT/timings.csv"
if [ "$(head -1 "$OUT/timings.csv")" = "phase,world,policy,seed,milliseconds" ]; then  # before the machine column
  sed -i '1s/$/,machine/; 2,$s/$/,not recorded/' "$OUT/timings.csv"
fi
# One budget per results folder: seeds, worlds and algorithms may be added later, not mixed budgets.
BUDGET="iterations=$ITERATIONS
flights=$FLIGHTS
distance_cap_m=$DISTANCE_CAP
agents=$AGENTS
unseen_world=$UNSEEN
unseen_looks=$UNSEEN_LOOKS
camera=$CAMERA
appearance=$APPEARANCE
precision=$PRECISION"
# What is worth committing (report, settings, commands, timings, metrics and plots, flights; no bags,
# no checkpoints, nothing under a results folder's policy/ or archive/), from SRC into DST.
copy_results() {  # SRC DST (absolute paths); a copy that fails ends the script
  mkdir -p "$2"
  (cd "$1" && find . \( -path ./archive -o -path ./policy \) -prune -o \( -name report.md -o -name settings.txt \
      -o -name commands.txt -o -name timings.csv -o -path './metrics/*' -o -name flights.csv \
      -o -name flights.md -o -name steps.csv -o -name trajectories.png -o -name starts.csv \) -type f \
      -exec cp --parents -t "$2" {} +)
}
if [ -n "$FROM" ]; then
  if [ "$(cat "$FROM/settings.txt")" != "$BUDGET" ]; then
    echo "reproduce.sh: $FROM was made with other settings:" >&2; cat "$FROM/settings.txt" >&2
    echo "(use those to add seeds to it)" >&2; exit 2
  fi
  copy_results "$FROM" "$OUT"
fi
if [ -f "$OUT/settings.txt" ] && [ "$(cat "$OUT/settings.txt")" != "$BUDGET" ]; then
  echo "reproduce.sh: $OUT was made with other settings:" >&2; cat "$OUT/settings.txt" >&2
  echo "(use those, or another --out)" >&2; exit 2
fi
echo "$BUDGET" > "$OUT/settings.txt"
echo "$(date -u +%FT%TZ) $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown) bash scripts/reproduce.sh --iterations $ITERATIONS --seeds \"$SEEDS\" --worlds \"$WORLDS\" --algorithms \"$ALGORITHMS\" --flights $FLIGHTS --distance-cap $DISTANCE_CAP --unseen-world $UNSEEN --unseen-looks $UNSEEN_LOOKS --camera $CAMERA --appearance $APPEARANCE --agents $AGENTS$([ "$ABLATIONS" = 0 ] || echo " --ablations") --jobs $JOBS --torch-threads $TORCH_THREADS --precision $PRECISION${FROM:+ --from $FROM} --out $OUT${RESULTS:+ --results $RESULTS}" >> "$OUT/commands.txt"

# A bag its recorder left .active (the run was stopped) is reindexed: afterwards it reads.
reindex_bags() { bash "$ROOT/scripts/reindex_bags.sh" "$1" || true; }

fly() {  # DIR LOG WORLD LABEL ARGS... : validation flights into DIR unless they are there, and their steps
  local dir="$1" log="$2" world="$3" label="$4"; shift 4
  if [ ! -f "$dir/flights.csv" ]; then
    echo "== fly $label on $world: $FLIGHTS validation flights"
    rm -rf "$dir"; mkdir -p "$(dirname "$dir")"
    timed fly "$world" "$label" - evaluate "$log" world:="$world" label:="$label" seed:="$EVAL_SEED" \
      flights:="$FLIGHTS" distance_cap_m:="$DISTANCE_CAP" record_observations:=false run_dir:="$dir" camera:="$CAMERA" "$@" \
      || { echo "validation flights failed; see $log" >&2; exit 1; }
    [ -f "$dir/flights.csv" ] || { echo "no flights.csv; see $log" >&2; exit 1; }
  fi
  # What each flight did (steps.csv, trajectories.png), from its bag; flights copied by --from have none.
  if [ ! -f "$dir/steps.csv" ] && [ -f "$dir/flights_0.bag" ]; then
    rosrun uav_dqn flight_steps "$dir" --label "$label" --world "$world" >> "$log" 2>&1 || { echo "flight_steps failed; see $log" >&2; exit 1; }
  fi
}

# Where the validation flights of a world start and how far the world lets each get (the sim's
# draws of evaluate.launch, from world_tool), for the report's "what the starts allow".
starts_of() {  # CSV WORLD
  [ ! -f "$1" ] || return 0
  mkdir -p "$(dirname "$1")"
  rosrun uav_dqn world_tool starts "$2" "$EVAL_SEED" "$FLIGHTS" $([ "$CAMERA" = small ] && echo --small) > "$1.tmp" \
    && mv "$1.tmp" "$1"
}

# A seed copied by --from: its flights, but neither a training nor a checkpoint here.
imported() { [ -f "$1/flights/flights.csv" ] && [ ! -f "$1/done" ] && [ ! -f "$1/checkpoint.pt" ]; }

EVAL_SEED=1000  # the validation's start draws: the same for every policy of a world

train_seed() {  # WORLD ALGO SEED: trains (or resumes) one seed to the budget; non-zero when it failed or stopped
  local world="$1" algo="$2" seed="$3" run="$OUT/runs/$1/$2/seed$3" resume=false log
  if [ -f "$run/checkpoint.pt" ]; then
    resume=true
    echo "== resume $algo on $world, seed $seed, from its last checkpoint"
    reindex_bags "$run"
  else
    echo "== train $algo on $world, seed $seed, $ITERATIONS iterations"
    rm -rf "$run" && mkdir -p "$run" && forget_training_time "$world" "$algo" "$seed" || return 1
  fi
  # train_N.log for the Nth piece of a training (grep -c exits 1 when it counts none: || true)
  log="$run/train_$(ls "$run" | grep -cE '^train_[0-9]+(_0)?\.bag$' || true).log"
  timed train "$world" "$algo" "$seed" launch "$log" \
    train.launch world:="$world" algorithm:="$(algorithm_file "$algo")" seed:="$seed" agents:="$AGENTS" \
    max_iterations:="$ITERATIONS" run_dir:="$run" resume:="$resume" camera:="$CAMERA" appearance:="$APPEARANCE" \
    torch_threads:="$TORCH_THREADS" precision:="$PRECISION" \
    || { echo "reproduce.sh: the training of $algo on $world, seed $seed, failed; see $log" >&2; return 1; }
  training_done "$log" || {
    echo "reproduce.sh: the training of $algo on $world, seed $seed, stopped before $ITERATIONS iterations" \
         "(see $log); the same command resumes it" >&2; return 1; }
  touch "$run/done"
}

# First every training that is not done, up to --jobs at once (each on a master of its own), then
# the validation flights one at a time, so that nothing else runs beside a flight whose processing
# time per metre is measured.
TRAININGS=()  # "world algo seed" of every training this call asks for
for world in $WORLDS; do for algo in $ALGORITHMS; do for seed in $SEEDS; do
  TRAININGS+=("$world $algo $seed")
done; done; done
STOPPED=0  # --jobs N > 1: once a training failed or was stopped, no new one starts (as with --jobs 1)
for t in "${TRAININGS[@]}"; do
  read -r world algo seed <<< "$t"
  run="$OUT/runs/$world/$algo/seed$seed"
  if imported "$run"; then
    echo "== $algo on $world, seed $seed: kept as imported${FROM:+ from $FROM} (not trained again)"
  elif [ ! -f "$run/done" ]; then
    if [ "$JOBS" = 1 ]; then
      train_seed "$world" "$algo" "$seed" || exit 1
    else
      while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || STOPPED=1; done
      [ "$STOPPED" = 0 ] || break
      train_seed "$world" "$algo" "$seed" &
    fi
  fi
done
wait
for t in "${TRAININGS[@]}"; do
  read -r world algo seed <<< "$t"
  run="$OUT/runs/$world/$algo/seed$seed"
  imported "$run" || [ -f "$run/done" ] || {
    echo "reproduce.sh: $algo on $world, seed $seed, is not trained (its message is above); no flights" >&2; exit 1; }
done
# Calls side by side on one --out (other seeds or algorithms of a world): their flights, the
# reference flights of the world they share and the report, one call after the other (held to the end).
exec 8> "$OUT/.flights.lock"
flock -n 8 || { echo "== waiting for another call on $OUT to end its flights and report"; flock 8; }

for world in $WORLDS; do
  for algo in $ALGORITHMS; do
    for seed in $SEEDS; do
      run="$OUT/runs/$world/$algo/seed$seed"
      imported "$run" && continue
      fly "$run/flights" "$run/flights.log" "$world" "$algo" checkpoint:="$run/checkpoint.pt"
      [ "$UNSEEN_LOOKS" = no ] || fly "$run/unseen_looks_flights" "$run/unseen_looks_flights.log" "$world" "$algo" \
        checkpoint:="$run/checkpoint.pt" appearance:=unseen
      [ "$UNSEEN" = none ] || fly "$run/unseen_flights" "$run/unseen_flights.log" "$UNSEEN" "$algo" \
        checkpoint:="$run/checkpoint.pt"
      # The training metrics and the paper's figures (reward, distance, memory per episode) from the
      # run's bags, once per training: seedN.txt, written last, says they are there (read again when
      # one of the files it sums up is missing).
      metrics="$OUT/metrics/$world/$algo"
      made=yes
      for f in episodes.csv metrics.csv reward.png distance.png; do
        [ -f "$metrics/seed${seed}_$f" ] || made=no
      done
      if [ ! "$metrics/seed$seed.txt" -nt "$run/done" ] || [ $made = no ]; then
        mkdir -p "$metrics"
        rosrun uav_dqn bag_eval "$run" --labels "seed$seed" --out "$metrics" > "$metrics/seed$seed.txt.tmp"
        mv "$metrics/seed$seed.txt.tmp" "$metrics/seed$seed.txt"
      fi
    done
  done
  starts_of "$OUT/reference/$world/starts.csv" "$world"
  [ "$UNSEEN" = none ] || starts_of "$OUT/reference/unseen/starts.csv" "$UNSEEN"
  for policy in random reactive; do
    fly "$OUT/reference/$world/$policy" "$OUT/reference/$world/$policy.log" "$world" "$policy" policy:="$policy"
    [ "$UNSEEN_LOOKS" = no ] || fly "$OUT/reference/unseen_looks/$world/$policy" \
      "$OUT/reference/unseen_looks/$world/$policy.log" "$world" "$policy" policy:="$policy" appearance:=unseen
    [ "$UNSEEN" = none ] || fly "$OUT/reference/unseen/$policy" "$OUT/reference/unseen/$policy.log" "$UNSEEN" \
      "$policy" policy:="$policy"
  done
done

/usr/bin/python3 "$ROOT/scripts/report.py" "$OUT"
echo "report: $OUT/report.md"
if [ -n "$RESULTS" ]; then
  copy_results "$OUT" "$RESULTS"
  echo "results: $RESULTS"
fi
