"""rl/evaluation.run_episode's record says how far a failed episode got (the failure
modes of results/bootstrap.md): the highest reward stage, the highest progress and
whether the instruction was violated, read from the env's per-step info."""

import numpy as np

from dart_drake.rl.evaluation import run_episode


class ScriptedInfoEnv:
    """Replays a fixed sequence of step infos; the episode ends after the last one."""

    def __init__(self, infos: list[dict]):
        self.infos = infos

    def reset(self, seed=None, options=None):
        self.t = 0
        return {"proprio": np.zeros(3)}, {}

    def step(self, action):
        info = {"instruction": "F a", **self.infos[self.t]}
        self.t += 1
        return {"proprio": np.zeros(3)}, 1.0, False, self.t == len(self.infos), info


def test_record_keeps_the_highest_stage_and_progress_and_the_last_violation():
    infos = [{"stage": 1, "progress": 0.0}, {"stage": 3, "progress": 0.4},
             {"stage": 2, "progress": 0.2, "ltl_violated": True}]
    rec = run_episode(ScriptedInfoEnv(infos), lambda obs, t: np.zeros(26), "x/seen/000", 7)
    assert (rec["max_stage"], rec["max_progress"], rec["ltl_violated"]) == (3, 0.4, True)
    assert (rec["steps"], rec["return"], rec["success"]) == (3, 3.0, False)


def test_a_reach_only_episode_stays_at_stage_one():
    infos = [{"stage": 1, "progress": 0.0}] * 4
    rec = run_episode(ScriptedInfoEnv(infos), lambda obs, t: np.zeros(26), "x/seen/000", 7)
    assert (rec["max_stage"], rec["max_progress"], rec["ltl_violated"]) == (1, 0.0, False)
