"""Every committed training config loads and trains the paper's DART: its reward is r_env
+ r_MPR + the TL-MDP bonus (Sec. III-C) and the affordance contact planner gives the MPO
(Sec. III-D). The env's own default reward (DexArt's dense terms alone) would silently
train something else."""

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from dart_drake.families import family_names
from dart_drake.rl.config import load_train_config

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted((ROOT / "configs").rglob("*.yaml"))


def test_there_are_configs():
    assert (ROOT / "configs" / "dart" / "laptop.yaml") in CONFIGS


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_config_trains_dart_with_its_reward_and_planner(path):
    config = load_train_config(filename=str(path))
    assert config.env.family in family_names()
    assert config.env.reward.mpr_weight > 0, f"{path}: r_MPR is off"
    assert config.env.reward.ltl_reward, f"{path}: the TL-MDP bonus is off"
    assert config.planner == "affordance", f"{path}: no contact planner"
    assert config.env.split == "seen", f"{path}: trains on {config.env.split}"
    assert config.reason.strip(), f"{path}: no reason for its settings"


def _variant_pairs(subdir: str, base_subdir: str):
    """(file name, config, base config) for every ``configs/<subdir>/*.yaml`` and the
    same-named file of ``configs/<base_subdir>/``; the folder must hold some."""
    paths = sorted((ROOT / "configs" / subdir).glob("*.yaml"))
    assert paths, f"no configs under configs/{subdir}"
    for path in paths:
        yield path.name, load_train_config(filename=str(path)), load_train_config(
            filename=str(ROOT / "configs" / base_subdir / path.name))


def test_feedback_configs_differ_from_their_family_config_only_in_the_expert():
    for name, fb, base in _variant_pairs("dart_bootstrap_feedback", "dart_bootstrap"):
        assert fb.bootstrap.demo_expert == "feedback" and base.bootstrap.demo_expert == "oracle"
        assert fb.bootstrap.demos != base.bootstrap.demos  # demos of another expert
        fb.bootstrap.demo_expert, fb.bootstrap.demos, fb.reason = (
            base.bootstrap.demo_expert, base.bootstrap.demos, base.reason)
        assert fb == base, name


def test_mpo_configs_differ_from_their_family_config_only_in_the_dgt_and_candidates():
    for name, mpo, base in _variant_pairs("dart_bootstrap_mpo", "dart_bootstrap"):
        assert mpo.contact_planner.dgt_frame == "part"
        assert mpo.contact_planner.candidates == "object"
        assert mpo.bootstrap.demos != base.bootstrap.demos  # they store the part-frame DGT
        mpo.contact_planner, mpo.bootstrap.demos = base.contact_planner, base.bootstrap.demos
        assert mpo == base, name


def test_part_configs_differ_from_their_mpo_config_only_in_the_part_feature():
    for name, part, mpo in _variant_pairs("dart_bootstrap_part", "dart_bootstrap_mpo"):
        assert part.encoder.part_feature and not mpo.encoder.part_feature
        assert part.bootstrap.demos != mpo.bootstrap.demos  # rows with the feature
        part.encoder.part_feature, part.bootstrap.demos = False, mpo.bootstrap.demos
        assert part == mpo, name


def test_wide_configs_differ_from_their_part_config_in_width_and_bc_updates_only():
    for name, wide, part in _variant_pairs("dart_bootstrap_wide", "dart_bootstrap_part"):
        assert (wide.dart.hidden, wide.dart.layers) == (512, 4), name
        assert wide.bootstrap.bc_updates == 2 * part.bootstrap.bc_updates, name
        wide.dart = replace(wide.dart, hidden=part.dart.hidden, layers=part.dart.layers)
        wide.bootstrap = replace(wide.bootstrap, bc_updates=part.bootstrap.bc_updates)
        assert wide == part, name


#: per chunk config: the config it adds chunks to, and its other changes (the recipe of the
#: run it records: Box's part config at twice the BC updates, Laptop's wide one at seed 1)
CHUNK_BASES = {"box.yaml": ("dart_bootstrap_part", {"bc_updates": 40000}),
               "laptop.yaml": ("dart_bootstrap_wide", {"seed": 1})}


def test_chunk_configs_differ_from_their_base_config_in_chunks_the_recipe_and_no_online():
    names = sorted(p.name for p in (ROOT / "configs" / "dart_bootstrap_chunk").glob("*.yaml"))
    assert names == sorted(CHUNK_BASES), names  # a new chunk config names its base here
    for name, (base_dir, other) in CHUNK_BASES.items():
        chunk = load_train_config(filename=str(ROOT / "configs" / "dart_bootstrap_chunk" / name))
        base = load_train_config(filename=str(ROOT / "configs" / base_dir / name))
        assert chunk.dart.action_horizon > 1 and base.dart.action_horizon == 1, name
        assert 1 <= chunk.dart.action_exec <= chunk.dart.action_horizon, name
        assert chunk.env_steps == 0 and chunk.bootstrap.enabled, name  # BC alone
        assert chunk.bootstrap.bc_updates == other.get("bc_updates",
                                                       base.bootstrap.bc_updates), name
        assert chunk.seed == other.get("seed", base.seed), name
        chunk.dart = replace(chunk.dart, action_horizon=1, action_exec=1)
        chunk.bootstrap = replace(chunk.bootstrap, bc_updates=base.bootstrap.bc_updates)
        chunk.env_steps, chunk.seed = base.env_steps, base.seed
        assert chunk == base, name


def test_wide_dagger_configs_differ_from_their_wide_config_in_the_dagger_expert_only():
    for name, dag, wide in _variant_pairs("dart_bootstrap_wide_dagger", "dart_bootstrap_wide"):
        assert (dag.bootstrap.dagger_expert, wide.bootstrap.dagger_expert) == ("feedback", ""), name
        assert dag.bootstrap.demo_expert == "oracle", name
        dag.bootstrap = replace(dag.bootstrap, dagger_expert="")
        assert dag == wide, name


def test_bootstrap_demo_expert_is_checked():
    from dart_drake.rl.config import BootstrapConfig

    msg = r"demo_expert must be one of \['oracle', 'feedback'\], got 'phase'"
    with pytest.raises(ValueError, match=msg):
        BootstrapConfig(demo_expert="phase")
    with pytest.raises(ValueError, match=r"dagger_expert must be '' or one of .*got 'phase'"):
        BootstrapConfig(dagger_expert="phase")
    assert BootstrapConfig(dagger_expert="feedback").dagger_expert == "feedback"


def test_training_configs_load_without_torch():
    """The training config (and the planner settings inside it) validates without
    importing torch: PlannerConfig lives in rl/planner_config.py, not beside the planner."""
    path = sorted((ROOT / "configs" / "dart").glob("*.yaml"))[0]
    code = ("import sys; from dart_drake.rl.config import load_train_config; "
            f"c = load_train_config({str(path)!r}); assert c.contact_planner.top_k > 0; "
            "sys.exit(int('torch' in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], timeout=120, cwd=ROOT).returncode == 0
