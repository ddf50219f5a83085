#!/usr/bin/env bash
# Policies that fly where they were never trained, end to end: trains each algorithm and seed on a
# set of worlds (the generator's families over the suite's training range and the paper's two
# worlds, docs/simulator.md), then flies every trained policy and the reference policies through
# the held-out benchmark's selection range (scripts/benchmark.sh) beside a given corridor-only
# policy, and computes each training's metrics from its bags. The test range is not flown here:
# choose on the selection range, commit the choice (scripts/selection.py record), then fly it with
# benchmark.sh --range test --selection RECORD (docs/evaluation.md).
#   bash scripts/generalize.sh --out DIR [--algorithms "improved"] [--seeds "0"] [--iterations 150000]
#                              [--worlds SET] [--compare NAME=CHECKPOINT]... [--results DIR]
#                              [--torch-threads 1] [--precision float32] [--suite FILE] [--camera pedra]
# An algorithm is a preset's or an ablation's name (config/algorithms, config/algorithms/ablations) or a YAML path (named by its file's stem).
# A stopped training continues from its checkpoint when the same command runs again (resume:=true;
# a bag left .active is reindexed); finished trainings and flights are kept. --results DIR copies
# what is worth committing (commands, timings, metrics CSVs and plots, the benchmark reports and
# flights.csv files; no bags, no checkpoints) into DIR. --camera trains and flies with that camera preset (d435: the
# depth camera model, drawn per episode in training, nominal in the flights).
set -euo pipefail
ROOT="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT=""
ALGORITHMS="improved"
SEEDS="0"
ITERATIONS=150000
WORLDS="rooms:0-899999 corridor:0-899999 hall:0-899999 office:0-899999 long_corridor compact_living_room"
COMPARE=()
RESULTS=""
TORCH_THREADS=1
PRECISION=float32
CAMERA=pedra
SUITE="$ROOT/config/benchmark/suite.yaml"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --algorithms) ALGORITHMS="$2"; shift 2 ;;
    --seeds) SEEDS="$2"; shift 2 ;;
    --iterations) ITERATIONS="$2"; shift 2 ;;
    --worlds) WORLDS="$2"; shift 2 ;;
    --compare) COMPARE+=("$2"); shift 2 ;;
    --test) echo "generalize.sh: --test is gone: the test range is flown once, after the choice is committed" \
                 "(scripts/selection.py record, then benchmark.sh --range test --selection RECORD)" >&2; exit 2 ;;
    --results) RESULTS="$2"; shift 2 ;;
    --torch-threads) TORCH_THREADS="$2"; shift 2 ;;
    --precision) PRECISION="$2"; shift 2 ;;
    --suite) SUITE="$2"; shift 2 ;;
    --camera) CAMERA="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^[^#]/{/^#/p}' "$0"; exit 0 ;;
    *) echo "generalize.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$OUT" ] || { echo "generalize.sh: --out DIR is required" >&2; exit 2; }
for n in "$ITERATIONS" "$TORCH_THREADS"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "generalize.sh: '$n' is not a positive integer" >&2; exit 2; }
done
[ -f "$ROOT/catkin_ws/devel/setup.bash" ] || bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/ros_env.sh"  # PATH, the workspace, loopback only, algorithm_file
for a in $ALGORITHMS; do
  [ -f "$(algorithm_file "$a")" ] || { echo "generalize.sh: no algorithm '$a' ($(algorithm_file "$a"))" >&2; exit 2; }
done
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
echo "$(date -u +%FT%TZ) $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?') bash scripts/generalize.sh" \
     "--algorithms \"$ALGORITHMS\" --seeds \"$SEEDS\" --iterations $ITERATIONS --worlds \"$WORLDS\" --camera $CAMERA" \
     "--out $OUT" >> "$OUT/commands.txt"
MACHINE="$(lscpu | sed -nE 's/^Model name: +//p' | head -n 1) / $(nproc) cores / $(grep -qE 'avx512_bf16|amx_bf16' /proc/cpuinfo && echo 'bfloat16 units' || echo 'no bfloat16 units')"
[ -f "$OUT/timings.csv" ] || echo "phase,algorithm,seed,milliseconds,machine" > "$OUT/timings.csv"

STATUS=0
POLICIES=()
for algo_arg in $ALGORITHMS; do for seed in $SEEDS; do
  algo="$(basename "$algo_arg" .yaml)"
  run="$OUT/$algo/seed$seed"
  mkdir -p "$run"
  last_log="$(ls -t "$run"/train_*.log 2>/dev/null | head -n 1 || true)"
  [ -n "$last_log" ] && training_done "$last_log" && touch "$run/done"  # finished, but not marked (a run stopped after its end)
  if [ ! -f "$run/done" ]; then
    resume=false
    if [ -f "$run/checkpoint.pt" ]; then resume=true; bash "$ROOT/scripts/reindex_bags.sh" "$run" || true; fi
    log="$run/train_$(ls "$run" | grep -cE '^train_[0-9]+\.log$' || true).log"
    echo "== train $algo seed $seed on the set ($([ $resume = true ] && echo resumed || echo from zero)), log $log"
    port="$(free_port)"
    t0=$(date +%s%N)
    ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_dqn train.launch world:="$WORLDS" \
      algorithm:="$(algorithm_file "$algo_arg")" seed:="$seed" max_iterations:="$ITERATIONS" run_dir:="$run" resume:="$resume" \
      camera:="$CAMERA" appearance:=randomized torch_threads:="$TORCH_THREADS" precision:="$PRECISION" > "$log" 2>&1 || true
    echo "train,$algo,$seed,$(( ($(date +%s%N) - t0) / 1000000 )),$MACHINE" >> "$OUT/timings.csv"
    if ! training_done "$log"; then
      echo "generalize.sh: $algo seed $seed stopped at iteration $(last_iteration "$log") of $ITERATIONS (see $log); the same command resumes it" >&2
      STATUS=1
      continue
    fi
    touch "$run/done"
  fi
  [ -d "$run/metrics" ] || rosrun uav_dqn bag_eval "$run" --out "$run/metrics" --labels "${algo}_seed$seed" > "$run/bag_eval.log" 2>&1 ||
    { echo "generalize.sh: bag_eval failed for $run (see $run/bag_eval.log)" >&2; STATUS=1; }
  POLICIES+=(--policy "${algo}_seed$seed=$run/checkpoint.pt")
done; done
for c in ${COMPARE[@]+"${COMPARE[@]}"}; do POLICIES+=(--policy "$c"); done
[ "$STATUS" = 0 ] || { echo "generalize.sh: not every training is done: no benchmark flights yet" >&2; exit 1; }

for range in selection; do
  t0=$(date +%s%N)
  bash "$ROOT/scripts/benchmark.sh" --out "$OUT/benchmark" --range "$range" --suite "$SUITE" --camera "$CAMERA" "${POLICIES[@]}" || STATUS=1
  echo "benchmark_$range,-,-,$(( ($(date +%s%N) - t0) / 1000000 )),$MACHINE" >> "$OUT/timings.csv"
done

if [ -n "$RESULTS" ]; then
  mkdir -p "$RESULTS"
  cp "$OUT/commands.txt" "$OUT/timings.csv" "$RESULTS/"
  cp "$OUT"/benchmark/benchmark_*.md "$RESULTS/" 2>/dev/null || true
  (cd "$OUT" && find . \( -path ./benchmark -prune -o -path '*/metrics/*' \) -type f \( -name '*.csv' -o -name '*.png' -o -name '*.md' \) -print) |
    while read -r f; do mkdir -p "$RESULTS/$(dirname "$f")" && cp "$OUT/$f" "$RESULTS/$f"; done
  (cd "$OUT/benchmark" && find . -name flights.csv) | while read -r f; do
    mkdir -p "$RESULTS/benchmark/$(dirname "$f")" && cp "$OUT/benchmark/$f" "$RESULTS/benchmark/$f"; done
  echo "generalize: results copied into $RESULTS"
fi
exit $STATUS
