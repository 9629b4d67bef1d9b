"""`make run` (the main job) evaluates the committed DART Laptop checkpoint inside the
diagram: the file it names exists, is a networks-only export of a trained run, loads,
carries its contact planner, and the instances it names exist in both splits."""

import re
from pathlib import Path

import torch

from dart_drake.models.objects.registry import list_instances
from dart_drake.rl.loop import load_agent, load_planner

ROOT = Path(__file__).resolve().parents[2]


def _run_recipe() -> str:
    text = (ROOT / "Makefile").read_text()
    recipe = text[text.index("\nrun:"):].split("\n\n")[0]
    instances = re.search(r"^RUN_INSTANCES := (.*)$", text, re.M).group(1)
    return recipe.replace("$(RUN_INSTANCES)", instances).replace("\\\n", " ")


def test_make_run_names_a_trained_networks_only_checkpoint_that_loads():
    recipe = _run_recipe()
    assert "--in-diagram" in recipe and "--record out/" in recipe
    path = ROOT / re.search(r"--checkpoint (\S+)", recipe).group(1)
    assert path.is_file() and path.stat().st_size < 20 * 2**20
    small = torch.load(path, map_location="cpu", weights_only=False)
    assert set(small["agent"]) == {"modules"} and small["env_steps"] > 10_000
    agent, config = load_agent(path)
    assert config.env.family == "laptop" and load_planner(path) is not None
    ids = re.search(r"--instances (.*?) --", recipe).group(1).split()
    for split in ("seen", "unseen"):
        chosen = [i for i in ids if f"/{split}/" in i]
        assert chosen and set(chosen) <= set(list_instances("laptop", split))
