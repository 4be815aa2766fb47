#!/usr/bin/env bash
# Heuristic baselines vs the share of variable items (paper, "Effect of Variability"):
# dims 1..6, 10x10x10 bin, 100 episodes, seed 0, assigned costs.
set -euo pipefail
OUT=experiments/results/variability
for SHARE in 0.0 0.25 0.5 0.75 1.0; do
  for P in top-face-space reorient-space reorient-time; do
    .venv/bin/step-sim evaluate --policy "$P" --buffer 1 --episodes 100 --seed 0 \
      --variable-share "$SHARE" --json "$OUT/$P-1-v$SHARE.json" --name "$P-1@$SHARE" \
      > /dev/null 2>&1
  done
done
