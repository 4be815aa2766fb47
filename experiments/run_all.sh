#!/usr/bin/env bash
# Regenerate every table/figure under experiments/results from the shipped checkpoints.
# EPISODES=100 matches the paper; smaller values give a quick (noisier) run.
set -euo pipefail
cd "$(dirname "$0")/.."
E=${EPISODES:-100}
PY=.venv/bin/python
$PY experiments/buffer_generalization.py --episodes "$E"
$PY experiments/main_table.py --episodes "$E"
$PY experiments/pareto_fronts.py --episodes "$E"
$PY experiments/mcts_gopt_table.py --episodes "$E" --mcts-episodes "${MCTS_EPISODES:-20}"
$PY experiments/variability.py --episodes "${VAR_EPISODES:-50}"
$PY experiments/learning_curves.py
$PY experiments/ablation.py --episodes "$E"
$PY experiments/search_fronts.py --episodes "$E"
