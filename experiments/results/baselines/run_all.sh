#!/usr/bin/env bash
# Reproduces experiments/results/baselines.md: every baseline at buffers 1, 3, 5,
# seed 0, preference 0.5,0.5 (only MCTS uses it), assigned costs.
# MCTS_EPISODES may lower the MCTS episode count (the heuristics always run 100).
set -euo pipefail
OUT=experiments/results/baselines
EPISODES=${EPISODES:-100}
MCTS_EPISODES=${MCTS_EPISODES:-$EPISODES}
run() {  # policy buffer episodes label [preference [file-suffix [placement]]]
  local pref=${5:-0.5,0.5} stem="$1-$2${6:-}" placement=${7:-heuristic}
  .venv/bin/step-sim evaluate --policy "$1" --buffer "$2" --episodes "$3" --seed 0 \
    --preference "$pref" --placement "$placement" --records "$OUT/records" \
    --json "$OUT/$stem.json" --name "$4" > "$OUT/$stem.txt" 2> "$OUT/$stem.log"
}
for K in 1 3 5; do
  run random "$K" "$EPISODES" "Random-$K"
  run top-face-space "$K" "$EPISODES" "TopFaceSpace-$K"
  run reorient-space "$K" "$EPISODES" "ReorientSpace-$K"
  run reorient-time "$K" "$EPISODES" "ReorientTime-$K"
done
# the same heuristics with the second placement module, "contact"
for K in 1 3 5; do
  for P in random top-face-space reorient-space reorient-time; do
    run "$P" "$K" "$EPISODES" "$P-$K contact" 0.5,0.5 -contact contact
  done
done
for K in 1 3 5; do
  run mcts "$K" "$MCTS_EPISODES" "MCTS-$K"
done
# the paper's MCTS-5 uses STEP's preference, w = (0.95, 0.05)
for K in 1 3 5; do
  run mcts "$K" "$MCTS_EPISODES" "MCTS-$K w=0.95" 0.95,0.05 -w0.95
done
