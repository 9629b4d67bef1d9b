#!/usr/bin/env bash
# demos (part-frame DGT) + BC alone for one family: runs/mpo_chain.sh FAMILY
set -euo pipefail
cd /work/main
f=$1
cfg=configs/dart_bootstrap_mpo/$f.yaml
py=.venv/bin/python
export OMP_NUM_THREADS=1
echo "[$(date +%T)] demos"
$py scripts/collect_demos.py --config $cfg --seed 0 --out runs/demos_mpo/$f --workers ${WORKERS:-1} --no-progress
echo "[$(date +%T)] planner fit"
$py scripts/diagnostics/planner_fit.py --config $cfg --demos runs/demos_mpo/$f --report 10 25 > runs/mpo_chain_$f/planner_fit.jsonl
echo "[$(date +%T)] BC alone"
[ -f runs/mpo_chain_$f/bc0/checkpoints/bc_policy.pt ] || $py scripts/train.py --config $cfg --out runs/mpo_chain_$f/bc0 --steps 0 --no-progress
echo "[$(date +%T)] done"
