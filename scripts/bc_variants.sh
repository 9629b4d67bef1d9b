#!/usr/bin/env bash
# BC alone (dart_bootstrap; PRIVILEGED demonstrations) on the oracle's own demos only, no
# DAgger: on the config's demos, and on those plus EXTRA more per instance; both evaluated
# (20 episodes per instance, both splits, σ = 0) after a choice on validation seeds among
# them and the policies named in COMPARE (scripts/select_policy.py). No online phase.
# Usage: scripts/bc_variants.sh FAMILY OUT_DIR
#   EXTRA=N         more oracle demos per instance, seeds after the config's (default 20;
#                   0: only BC on the config's demos)
#   COMPARE="NAME=CKPT ..."  more candidates of the validation choice (e.g. the run's
#                   committed BC alone: bc1=results/train/dart_bootstrap_F/bc_policy.pt)
#   EVAL_EPISODES=N evaluation episodes per instance (default 20; 0: none)
# Outputs: OUT/bc_demos/, OUT/bc_more/ (train.py --steps 0 runs), OUT/demos_extra/,
# OUT/eval_bc_demos.json, OUT/eval_bc_more.json, OUT/checkpoints/*.pt and
# OUT/selection.json. Every step resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
fam=${1:?usage: scripts/bc_variants.sh FAMILY OUT_DIR}
out=${2:?usage: scripts/bc_variants.sh FAMILY OUT_DIR}
cfg=configs/dart_bootstrap/${fam}.yaml
py=${PYTHON:-.venv/bin/python}
extra=${EXTRA:-20}
[ -f "$cfg" ] || { echo "no config $cfg" >&2; exit 2; }
[ "$extra" -ge 0 ] || { echo "EXTRA must be >= 0, got $extra" >&2; exit 2; }
read -r -a compare <<< "${COMPARE:-}"
for c in "${compare[@]}"; do
    [ -f "${c#*=}" ] && [ "${c%%=*}" != "$c" ] || { echo "COMPARE: $c is not NAME=CKPT" >&2; exit 2; }
done
read -r demos per < <($py -c "from dart_drake.rl.config import load_train_config as l
b = l('$cfg').bootstrap; print(b.demos, b.demo_episodes_per_instance)")
start=$(date +%s)
stamp() { echo "[$(date +%T)] $*"; }
bc_alone() {  # OUT_DIR [DEMO_DIR ...]: BC alone (train.py --steps 0) on the demos + those
    local dir=$1; shift
    [ -f "$dir/checkpoints/bc_policy.pt" ] && { stamp "$dir exists"; return; }
    if [ $# -gt 0 ]; then
        $py scripts/train.py --config "$cfg" --out "$dir" --steps 0 --no-progress --dagger "$@"
    else
        $py scripts/train.py --config "$cfg" --out "$dir" --steps 0 --no-progress
    fi
}
mkdir -p "$out/checkpoints"
stamp "oracle demos -> $demos"
$py scripts/collect_demos.py --config "$cfg" --seed 0 --out "$demos" --workers 2 --no-progress
variants=(demos)
if [ "$extra" -gt 0 ]; then
    stamp "$extra more oracle demos per instance (seeds $per..) -> $out/demos_extra"
    $py scripts/collect_demos.py --config "$cfg" --seed "$per" --out "$out/demos_extra" \
        --episodes-per-instance "$extra" --workers 2 --no-progress
    variants+=(more)
fi
for v in "${variants[@]}"; do
    stamp "BC alone on $([ "$v" = more ] && echo "the demos + $out/demos_extra" || echo "$demos") -> $out/bc_$v"
    if [ "$v" = more ]; then bc_alone "$out/bc_$v" "$out/demos_extra"; else bc_alone "$out/bc_$v"; fi
    cp "$out/bc_$v/checkpoints/bc_policy.pt" "$out/checkpoints/bc_$v.pt"
done
echo "demos + BC: $(( $(date +%s) - start )) s wall" | tee "$out/wall_time.txt"
names=()
for c in "${compare[@]}"; do cp "${c#*=}" "$out/checkpoints/${c%%=*}.pt"; names+=("${c%%=*}"); done
names+=("${variants[@]/#/bc_}")
if [ "${#names[@]}" -gt 1 ] && [ ! -f "$out/selection.json" ]; then
    stamp "choosing among ${names[*]} on validation seeds -> $out/selection.json"
    $py scripts/select_policy.py --run "$out" --candidates "${names[@]}" --workers 2 | tail -n 4
fi
if [ "${EVAL_EPISODES:-20}" -gt 0 ]; then
    for v in "${variants[@]}"; do
        [ -f "$out/eval_bc_$v.json" ] && { stamp "$out/eval_bc_$v.json exists"; continue; }
        stamp "evaluating bc_$v (${EVAL_EPISODES:-20} episodes per instance) -> $out/eval_bc_$v.json"
        $py scripts/evaluate.py --checkpoint "$out/checkpoints/bc_$v.pt" --split both \
            --episodes-per-instance "${EVAL_EPISODES:-20}" --workers 2 --no-progress \
            --out "$out/eval_bc_$v.json"
    done
fi
stamp "done: $(( $(date +%s) - start )) s wall in all"
