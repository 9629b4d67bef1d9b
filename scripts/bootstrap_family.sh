#!/usr/bin/env bash
# One family's oracle-bootstrapped DART run (dart_bootstrap; PRIVILEGED demonstrations):
# demos -> training -> curve [-> 20-episode evaluations on seen and unseen of the final
# policy (eval.json) and of BC alone, before the online phase (eval_bc.json)].
# Usage: scripts/bootstrap_family.sh FAMILY [OUT_DIR]    (EVAL=1 also evaluates)
# Every step resumes: finished demo shards are skipped, an existing checkpoint is resumed.
# Demo episodes and noise: the config's bootstrap section.
set -euo pipefail
cd "$(dirname "$0")/.."
fam=${1:?usage: scripts/bootstrap_family.sh FAMILY [OUT_DIR]}
out=${2:-runs/dart_bootstrap_${fam}}
cfg=configs/dart_bootstrap/${fam}.yaml
py=${PYTHON:-.venv/bin/python}
[ -f "$cfg" ] || { echo "no config $cfg" >&2; exit 2; }
demos=$($py -c "from dart_drake.rl.config import load_train_config as l; print(l('$cfg').bootstrap.demos)")
start=$(date +%s)
$py scripts/collect_demos.py --config "$cfg" --seed 0 --out "$demos" --workers 2
resume=()
[ -f "$out/checkpoints/last.pt" ] && resume=(--resume)
$py scripts/train.py --config "$cfg" --out "$out" "${resume[@]}"
$py scripts/plot_training.py --run "$out"
echo "demos + training: $(( $(date +%s) - start )) s wall" | tee "$out/wall_time.txt"
if [ "${EVAL:-0}" = 1 ]; then
    for which in last:eval bc_policy:eval_bc; do
        $py scripts/evaluate.py --checkpoint "$out/checkpoints/${which%%:*}.pt" --split both \
            --episodes-per-instance 20 --workers 2 --no-progress --out "$out/${which#*:}.json"
    done
fi
