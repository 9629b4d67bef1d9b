#!/usr/bin/env bash
# More DAgger rounds for one family's BC alone (dart_bootstrap; PRIVILEGED demonstrations):
# each round, the latest BC policy drives (σ = 0) while the oracle labels the states it
# reaches, including the ones after its own misses; then BC alone is trained again on the
# config's oracle demos + the earlier rounds + this one. The last round's BC is evaluated
# (20 episodes per instance, both splits, σ = 0). No online phase.
# Usage: scripts/dagger_chain.sh FAMILY OUT_DIR
#   CONFIG=YAML     the TrainConfig (default configs/dart_bootstrap/FAMILY.yaml); its
#                   bootstrap.demo_expert acts and labels the demos and every round
#                   (configs/dart_bootstrap_feedback/: the state-feedback expert)
#   START=CKPT      the first round's driver (default: BC alone on the demos -> OUT/bc0)
#   FIRST=K         the first round's number (default 1); round r's seeds are
#                   100·r + 0..EPISODES-1 (training seeds, disjoint from validation 2·10⁹ +
#                   and evaluation 10⁹ +)
#   ROUNDS=R        rounds (default 2)
#   EPISODES=N      episodes per instance per round (default 10)
#   SHARE=P         the oracle's share of the executed steps (default 0: the policy drives)
#   KEEP="DIR ..."  earlier DAgger rounds (collect_demos.py --policy outputs) that every
#                   BC here trains on too (default none)
#   EVAL_EPISODES=N evaluation episodes per instance (default 20; 0: none)
# Every step resumes: finished shards are skipped, a round whose bc_policy.pt exists too.
set -euo pipefail
cd "$(dirname "$0")/.."
fam=${1:?usage: scripts/dagger_chain.sh FAMILY OUT_DIR}
out=${2:?usage: scripts/dagger_chain.sh FAMILY OUT_DIR}
cfg=${CONFIG:-configs/dart_bootstrap/${fam}.yaml}
py=${PYTHON:-.venv/bin/python}
first=${FIRST:-1}
rounds=${ROUNDS:-2}
[ -f "$cfg" ] || { echo "no config $cfg" >&2; exit 2; }
[ "$rounds" -ge 1 ] || { echo "ROUNDS must be >= 1, got $rounds" >&2; exit 2; }
read -r -a dagger <<< "${KEEP:-}"
for d in "${dagger[@]}"; do
    [ -f "$d/manifest.json" ] || { echo "KEEP: no DAgger round at $d" >&2; exit 2; }
done
demos=$($py -c "from dart_drake.rl.config import load_train_config as l; print(l('$cfg').bootstrap.demos)")
start=$(date +%s)
stamp() { echo "[$(date +%T)] $*"; }
bc_alone() {  # OUT_DIR: BC alone (train.py --steps 0) on the demos + "${dagger[@]}"
    [ -f "$1/checkpoints/bc_policy.pt" ] && { stamp "$1 exists"; return; }
    $py scripts/train.py --config "$cfg" --out "$1" --steps 0 --no-progress \
        ${dagger[@]:+--dagger "${dagger[@]}"}
}
mkdir -p "$out"
stamp "oracle demos -> $demos"
$py scripts/collect_demos.py --config "$cfg" --seed 0 --out "$demos" --workers 2 --no-progress
driver=${START:-}
if [ -z "$driver" ]; then
    stamp "BC alone on the demos${KEEP:+ and $KEEP} -> $out/bc0"
    bc_alone "$out/bc0"
    driver=$out/bc0/checkpoints/bc_policy.pt
fi
[ -f "$driver" ] || { echo "no policy at $driver (START=${START:-})" >&2; exit 2; }
for r in $(seq "$first" $((first + rounds - 1))); do
    dir=$out/dagger$r
    stamp "DAgger round $r: $driver drives (expert share ${SHARE:-0}), the expert labels -> $dir"
    $py scripts/collect_demos.py --config "$cfg" --seed $((100 * r)) --out "$dir" --workers 2 \
        --episodes-per-instance "${EPISODES:-10}" --policy "$driver" \
        --oracle-share "${SHARE:-0}" --no-progress
    dagger+=("$dir")
    stamp "BC alone on the demos + ${#dagger[@]} DAgger rounds -> $out/bc$r"
    bc_alone "$out/bc$r"
    driver=$out/bc$r/checkpoints/bc_policy.pt
    [ -f "$driver" ] || { echo "round $r: no policy at $driver" >&2; exit 1; }
done
echo "$driver" > "$out/final_bc.txt"
echo "demos + DAgger rounds + BC: $(( $(date +%s) - start )) s wall" | tee "$out/wall_time.txt"
if [ "${EVAL_EPISODES:-20}" -gt 0 ]; then
    if [ -f "$out/eval_bc.json" ]; then stamp "$out/eval_bc.json exists"; else
        stamp "evaluating $driver (${EVAL_EPISODES:-20} episodes per instance) -> $out/eval_bc.json"
        $py scripts/evaluate.py --checkpoint "$driver" --split both \
            --episodes-per-instance "${EVAL_EPISODES:-20}" --workers 2 --no-progress \
            --out "$out/eval_bc.json"
    fi
fi
stamp "done: $(( $(date +%s) - start )) s wall in all"
