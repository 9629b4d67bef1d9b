#!/usr/bin/env bash
# One family's oracle-bootstrapped DART run (dart_bootstrap; PRIVILEGED demonstrations):
# oracle demos -> [DAgger rounds: BC alone on what is there so far, then that policy drives
# while the oracle labels] -> training (bootstrap phases on all of it + the online phase)
# -> curve [-> 20-episode evaluations on seen and unseen of the final policy (eval.json)
# and of BC alone, before the online phase (eval_bc.json)].
# Usage: scripts/bootstrap_family.sh FAMILY [OUT_DIR]
#   EVAL=1          also pick between BC alone and the final policy on validation seeds
#                   (scripts/select_policy.py -> selection.json, checkpoints/selected.pt)
#                   and evaluate both (20 episodes per instance, both splits, σ = 0;
#                   existing selection.json / eval.json / eval_bc.json are kept)
#   DAGGER=R        DAgger rounds before training (default 0)
#   DAGGER_EPISODES episodes per instance per round (default 5), seeds 100·r + 0..N-1
#   DAGGER_SHARE    the oracle's share of the executed steps in a round (default 0.3)
#   STEPS=N         online env steps (default: the config's env_steps)
#   BC_EVAL_EPISODES episodes per instance of BC alone's evaluation (default 20; fewer
#                   when the cores are short: a failing episode runs the whole horizon)
# Every step resumes: finished demo shards are skipped, an existing checkpoint is resumed.
# Demo episodes and noise: the config's bootstrap section.
set -euo pipefail
cd "$(dirname "$0")/.."
fam=${1:?usage: scripts/bootstrap_family.sh FAMILY [OUT_DIR]}
out=${2:-runs/dart_bootstrap_${fam}}
cfg=configs/dart_bootstrap/${fam}.yaml
py=${PYTHON:-.venv/bin/python}
rounds=${DAGGER:-0}
[ -f "$cfg" ] || { echo "no config $cfg" >&2; exit 2; }
demos=$($py -c "from dart_drake.rl.config import load_train_config as l; print(l('$cfg').bootstrap.demos)")
start=$(date +%s)
stamp() { echo "[$(date +%T)] $*"; }
stamp "oracle demos -> $demos"
$py scripts/collect_demos.py --config "$cfg" --seed 0 --out "$demos" --workers 2 --no-progress
dagger=()
for r in $(seq 1 "$rounds"); do
    bc="$out/dagger_bc$((r - 1))"
    stamp "DAgger round $r: BC alone on ${#dagger[@]} earlier rounds -> $bc"
    [ -f "$bc/checkpoints/bc_policy.pt" ] || \
        $py scripts/train.py --config "$cfg" --out "$bc" --steps 0 --no-progress \
            ${dagger[@]:+--dagger "${dagger[@]}"}
    dir="${demos}_dagger$r"
    stamp "DAgger round $r: the BC policy drives, the oracle labels -> $dir"
    $py scripts/collect_demos.py --config "$cfg" --seed $((100 * r)) --out "$dir" --workers 2 \
        --episodes-per-instance "${DAGGER_EPISODES:-5}" --policy "$bc/checkpoints/bc_policy.pt" \
        --oracle-share "${DAGGER_SHARE:-0.3}" --no-progress
    dagger+=("$dir")
done
resume=()
[ -f "$out/checkpoints/last.pt" ] && resume=(--resume)
steps=()
[ -n "${STEPS:-}" ] && steps=(--steps "$STEPS")
stamp "training -> $out"
$py scripts/train.py --config "$cfg" --out "$out" --no-progress "${resume[@]}" "${steps[@]}" \
    ${dagger[@]:+--dagger "${dagger[@]}"}
$py scripts/plot_training.py --run "$out"
echo "demos + DAgger rounds + training: $(( $(date +%s) - start )) s wall" | tee "$out/wall_time.txt"
if [ "${EVAL:-0}" = 1 ]; then
    if [ -f "$out/selection.json" ]; then stamp "$out/selection.json exists"; else
        stamp "selecting on validation seeds -> $out/selection.json"
        $py scripts/select_policy.py --run "$out" --workers 2 | tail -3
    fi
    for which in last:eval:20 bc_policy:eval_bc:${BC_EVAL_EPISODES:-20}; do
        IFS=: read -r ckpt name episodes <<< "$which"
        [ -f "$out/$name.json" ] && { stamp "$out/$name.json exists"; continue; }
        stamp "evaluating $ckpt.pt ($episodes episodes per instance) -> $out/$name.json"
        $py scripts/evaluate.py --checkpoint "$out/checkpoints/$ckpt.pt" --split both \
            --episodes-per-instance "$episodes" --workers 2 --no-progress --out "$out/$name.json"
    done
fi
stamp "done: $(( $(date +%s) - start )) s wall in all"
