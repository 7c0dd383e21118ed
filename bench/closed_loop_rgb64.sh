#!/usr/bin/env bash
# Closed loop with the `rgb` modality at 64x64 (the policy issue's check that does not fit in the
# test suite): a policy trained on 20 scripted demos of one task, evaluated on the task's 20 fixed
# initial states, which no demo started from. Runs `lotus run` with a single base task (TASK,
# default turn_on_the_stove of tabletop-goal, the task of the state-modality closed-loop test),
# slim image encoders, 1 LibTorch thread.
#
#   bench/closed_loop_rgb64.sh [ALGO ...]        # default: er (flat policy) and lotus (hierarchical)
#
# Env: LOTUS (binary, default build/apps/lotus), OUT (default runs/closed-loop-rgb64), TASK, MODALITY (default rgb),
# EPOCHS (default 20, x 1024 windows), PARALLEL (default 2). Prints each run's success rate.
# Resumable: run it again and finished runs are kept, interrupted ones continue.
set -euo pipefail
cd "$(dirname "$0")/.."
LOTUS=${LOTUS:-build/apps/lotus}
OUT=${OUT:-runs/closed-loop-rgb64}
EPOCHS=${EPOCHS:-20}
TASK=${TASK:-turn_on_the_stove}
MODALITY=${MODALITY:-rgb}
PARALLEL=${PARALLEL:-2}
algos=("$@")
[ ${#algos[@]} -gt 0 ] || algos=(er lotus)
[ -x "$LOTUS" ] || { echo "closed_loop_rgb64: $LOTUS is not built (make build)" >&2; exit 2; }

run_one() {
  local algo=$1 dir="$OUT/$1"
  local resume=()
  [ -f "$dir/state.json" ] && resume=(--resume)
  [ -f "$dir/results.json" ] && return 0
  "$LOTUS" run --preset demo --suite tabletop-goal --algo "$algo" --seed 1 --out "$dir" "${resume[@]}" \
    --threads 1 -q --no-report \
    --set "lifelong.tasks=[\"$TASK\"]" --set lifelong.base_tasks=1 --set lifelong.base_demos=20 \
    --set data.dir="$OUT/datasets" \
    --set sim.image_size=64 --set policy.modality="$MODALITY" --set policy.encoder=slim \
    --set train.skill_epochs="$EPOCHS" --set train.meta_epochs="$EPOCHS" --set train.flat_epochs="$EPOCHS" \
    --set eval.episodes=20 --set eval.record=0 > "$OUT/$algo.log" 2>&1
}

mkdir -p "$OUT"
# The first run generates the datasets; the others start once they exist.
run_one "${algos[0]}" &
first=$!
if [ ${#algos[@]} -gt 1 ]; then
  until grep -qs '"datagen"' "$OUT/${algos[0]}/state.json" || ! kill -0 $first 2>/dev/null; do sleep 5; done
fi
pids=()
for a in "${algos[@]:1}"; do
  run_one "$a" &
  pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$PARALLEL" ]; do sleep 5; done
done
status=0
wait $first || status=1
for p in "${pids[@]}"; do wait "$p" || status=1; done
for a in "${algos[@]}"; do
  if [ -f "$OUT/$a/results.json" ]; then
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('%-8s success %.0f%% (20 held-out initial states)' % (sys.argv[2], 100*d['success_matrix'][0][0]))" \
      "$OUT/$a/results.json" "$a"
  else
    echo "$a: no results (see $OUT/$a.log)"
  fi
done
exit $status
